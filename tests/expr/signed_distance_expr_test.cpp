// The signed-distance node. What docs/constraints.md claims, checked here:
//  - value: scene/signed_distance.hpp on the evaluated frames;
//  - Jacobian, time partial and velocity: exact derivatives of the true
//    signed distance (central differences in q, t and along the motion), for
//    every pair of primitive types, separated and overlapping, with one shape
//    on a robot link (moves with q) and one on a moving, turning frame (moves
//    with t);
//  - bias: exactly the second derivative of the frozen-contact function
//    n₀ · (p_b(s) − p_a(s)), witness points fixed in their bodies and the
//    normal fixed in the world (second differences);
//  - the dropped terms: for two spheres in translation the true d̈ exceeds
//    the bias by |V⊥|² / |c_b − c_a| (the normal's turning), and for convex
//    shapes in translation the true d̈ is never below the bias (conservative).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include "expr_test_support.hpp"
#include "foliate/model/kinematics.hpp"
#include "foliate/scene/signed_distance.hpp"

namespace foliate {
namespace {

using testing::dual_scene;
using testing::Probe;
using testing::random_state;
using testing::rotation_log;

CollisionShape make_shape(ShapeType type, Rng& rng) {
  const Iso3 origin =
      Eigen::Translation3d(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03)) *
      AngleAxis(rng.uniform(0.0, 3.0), Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 1).normalized());
  switch (type) {
    case ShapeType::kSphere:
      return CollisionShape::sphere(rng.uniform(0.02, 0.06), origin);
    case ShapeType::kCapsule:
      return CollisionShape::capsule(rng.uniform(0.02, 0.05), rng.uniform(0.05, 0.2), origin);
    case ShapeType::kBox:
      return CollisionShape::box(
          Vec3(rng.uniform(0.02, 0.06), rng.uniform(0.02, 0.06), rng.uniform(0.02, 0.06)), origin);
    case ShapeType::kCylinder:
      return CollisionShape::cylinder(rng.uniform(0.02, 0.05), rng.uniform(0.05, 0.2), origin);
  }
  return {};
}

// A copy of the dual-arm scene whose "shuttle" frame (translating and
// turning) passes through `target` at time t0.
Scene scene_with_shuttle_at(const Iso3& target, double t0) {
  Scene scene = dual_scene();
  MovingFrame& m = scene.moving_frames[2];
  const double angle = m.angular_velocity.norm() * t0;
  const Mat3 turn = AngleAxis(angle, m.angular_velocity.normalized()).toRotationMatrix();
  m.initial_pose.linear() = turn.transpose() * target.linear();
  m.initial_pose.translation() = target.translation() - m.linear_velocity * t0;
  return scene;
}

struct Case {
  Scene scene;
  testing::TestState state;
  CollisionShape a, b;
};

// Shape a on left_iiwa_link_6, shape b on the shuttle, their centres
// (0.6 .. 1.3) x (sum of bounding radii) apart: overlapping or separated.
Case make_case(ShapeType ta, ShapeType tb, Rng& rng) {
  const Scene& base = dual_scene();
  Case c{base, random_state(base, rng, "resting"), make_shape(ta, rng), make_shape(tb, rng)};
  RobotData data(base.model);
  compute_kinematics(base.model, c.state.q, data);
  const int link = *base.model.find_link("left_iiwa_link_6");
  const Vec3 center_a = (data.link_poses[static_cast<std::size_t>(link)] * c.a.origin).translation();
  const Vec3 dir = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
  const double gap = rng.uniform(0.6, 1.3) * (c.a.bounding_radius() + c.b.bounding_radius());
  Iso3 target = Iso3::Identity();
  target.linear() =
      AngleAxis(rng.uniform(0.0, 3.0), Vec3(rng.uniform(-1, 1), 1, rng.uniform(-1, 1)).normalized())
          .toRotationMatrix();
  // T_world_shuttle * b.origin is the shape: put its centre at center_a + gap * dir.
  target.translation() = center_a + gap * dir - target.linear() * c.b.origin.translation();
  c.scene = scene_with_shuttle_at(target, c.state.t);
  return c;
}

// `h_overlap` and `tol_overlap` apply to the first derivatives when the
// shapes overlap.
void check_case(const Case& c, const std::string& what, double h, double tol, double h_overlap,
                double tol_overlap) {
  SCOPED_TRACE(what);
  ExpressionGraph g(c.scene);
  const FrameExpr fa = g.link_frame(*c.scene.model.find_link("left_iiwa_link_6"));
  const FrameExpr fb = g.moving_frame(2);
  const ScalarExpr d = g.signed_distance(fa, c.a, fb, c.b);
  const testing::TestState& s = c.state;
  Probe p(g, {d.node, fa.node, fb.node}, s.attachments);
  p.at(s.q, s.dq, s.t);
  const ExprDerivatives der = p.derivatives(d.node);
  const Iso3 ta0 = p.frame(fa.node), tb0 = p.frame(fb.node);
  const DistanceResult r0 = signed_distance(c.a, ta0, c.b, tb0);
  EXPECT_EQ(p.value(d.node)[0], r0.distance);
  if (r0.distance < 0.0) {
    h = h_overlap;
    tol = tol_overlap;
  }
  auto dist = [&](const VecX& q, const VecX& dq, double t) {
    p.at(q, dq, t);
    return p.value(d.node)[0];
  };
  // The derivative along a direction (dq, dt) against the central difference
  // or, where the distance has a kink (two witness features, or two
  // minimal translations, meet: the central difference is meaningless
  // there), against the one-sided difference of the side whose features
  // the query returned.
  const double d0 = r0.distance;
  auto expect_derivative = [&](double analytic, const VecX& dir_q, double dir_t, const std::string& name) {
    const double plus = dist(s.q + h * dir_q, s.dq, s.t + h * dir_t);
    const double minus = dist(s.q - h * dir_q, s.dq, s.t - h * dir_t);
    const double central = (plus - minus) / (2 * h);
    const double forward = (plus - d0) / h, backward = (d0 - minus) / h;
    const double err = std::min({std::abs(analytic - central), 0.5 * std::abs(analytic - forward),
                                 0.5 * std::abs(analytic - backward)});
    EXPECT_LE(err, tol * (1 + std::abs(central)))
        << name << " d=" << d0 << " analytic " << analytic << " central " << central << " forward " << forward
        << " backward " << backward;
  };
  for (int i = 0; i < g.dof(); ++i) {
    expect_derivative(der.jacobian(0, i), VecX::Unit(g.dof(), i), 0.0, "jacobian " + std::to_string(i));
  }
  expect_derivative(der.time_partial[0], VecX::Zero(g.dof()), 1.0, "time partial");
  expect_derivative(der.velocity[0], s.dq, 1.0, "velocity");

  // Bias: the frozen-contact function's second difference.
  const double h2 = 1e-4;
  auto frozen = [&](double sgn) {
    p.at(s.q + sgn * h2 * s.dq, s.dq, s.t + sgn * h2);
    const Vec3 pa = p.frame(fa.node) * (ta0.inverse() * r0.point_a);
    const Vec3 pb = p.frame(fb.node) * (tb0.inverse() * r0.point_b);
    return r0.normal.dot(pb - pa);
  };
  const double f0 = r0.normal.dot(r0.point_b - r0.point_a);
  const double second = (frozen(1.0) - 2 * f0 + frozen(-1.0)) / (h2 * h2);
  EXPECT_NEAR(der.bias[0], second, 5e-5 * (1 + std::abs(second))) << "bias d=" << r0.distance;
}

TEST(SignedDistanceExpression, ExactPairsMatchDifferences) {
  Rng rng(testing::test_seed());
  const std::array<ShapeType, 3> exact = {ShapeType::kSphere, ShapeType::kCapsule, ShapeType::kBox};
  for (ShapeType ta : exact) {
    for (ShapeType tb : exact) {
      for (int k = 0; k < testing::test_count(10); ++k) {
        check_case(make_case(ta, tb, rng), std::string(to_string(ta)) + "-" + to_string(tb), 1e-6, 2e-6, 1e-6,
                   2e-6);
      }
    }
  }
  for (int k = 0; k < testing::test_count(10); ++k) {
    check_case(make_case(ShapeType::kSphere, ShapeType::kCylinder, rng), "sphere-cylinder", 1e-6, 2e-6, 1e-6,
               2e-6);
    check_case(make_case(ShapeType::kCylinder, ShapeType::kSphere, rng), "cylinder-sphere", 1e-6, 2e-6, 1e-6,
               2e-6);
  }
}

TEST(SignedDistanceExpression, IterativePairsMatchDifferences) {
  // GJK pairs are accurate to ~1e-9 m in distance when separated, EPA's
  // depth to ~1e-5 m when overlapping (docs/signed-distance.md): a central
  // difference over 2h carries that error divided by 2h, so larger steps
  // and looser tolerances, most for overlaps.
  Rng rng(testing::test_seed() + 1);
  for (ShapeType other : {ShapeType::kCapsule, ShapeType::kBox, ShapeType::kCylinder}) {
    for (int k = 0; k < testing::test_count(8); ++k) {
      check_case(make_case(ShapeType::kCylinder, other, rng), std::string("cylinder-") + to_string(other),
                 1e-4, 2e-3, 1e-4, 1e-2);
    }
  }
}

TEST(SignedDistanceExpression, DroppedTermsInTranslation) {
  // Sphere a rides the conveyor (translation at 0.05 m/s), sphere b and a box
  // are fixed in the world. Frozen-contact bias: 0. True d̈: the normal's
  // turning |V⊥|² / |Δc| for the spheres; >= 0 for the box (convex).
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  const FrameExpr conveyor = g.moving_frame(*scene.find_moving_frame("conveyor"));
  const Vec3 v = scene.moving_frames[0].linear_velocity;
  Rng rng(17);
  for (int k = 0; k < testing::test_count(10); ++k) {
    const double t = rng.uniform(0.0, 3.0);
    const Iso3 tc = scene.moving_frames[0].pose_at(t);
    const CollisionShape a = CollisionShape::sphere(0.04);
    const Vec3 offset =
        Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized() * rng.uniform(0.1, 0.2);
    const CollisionShape sphere =
        CollisionShape::sphere(0.03, Iso3(Eigen::Translation3d(tc.translation() + offset)));
    const CollisionShape box = CollisionShape::box(
        Vec3(0.03, 0.05, 0.04), Eigen::Translation3d(tc.translation() + offset) *
                                    AngleAxis(rng.uniform(0.0, 3.0), Vec3(1, 2, 3).normalized()));
    for (const CollisionShape& b : {sphere, box}) {
      const ScalarExpr d = g.signed_distance(conveyor, a, g.world(), b);
      testing::TestState s = random_state(scene, rng);
      s.dq.setZero();
      s.t = t;
      Probe p(g, {d.node}, s.attachments);
      p.at(s.q, s.dq, s.t);
      const double bias = p.derivatives(d.node).bias[0];
      EXPECT_NEAR(bias, 0.0, 1e-12);
      const double h2 = 1e-3;
      auto at = [&](double dt) {
        p.at(s.q, s.dq, t + dt);
        return p.value(d.node)[0];
      };
      const double second = (at(h2) - 2 * at(0.0) + at(-h2)) / (h2 * h2);
      EXPECT_GE(second, bias - 1e-6);
      if (b.type == ShapeType::kSphere) {
        const Vec3 dc = offset;  // c_b - c_a
        const Vec3 rel = -v;     // velocity of b's centre relative to a's
        const Vec3 perp = rel - rel.dot(dc.normalized()) * dc.normalized();
        EXPECT_NEAR(second - bias, perp.squaredNorm() / dc.norm(), 1e-6);
      }
    }
  }
}

}  // namespace
}  // namespace foliate
