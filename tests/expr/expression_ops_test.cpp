// Every position-level operation of the expression graph: values against
// the same computation on the evaluated inputs, derivatives (Jacobian, time
// partial, velocity, bias) against finite differences. Inputs move with
// both arms, a grasped object and time-varying frames (translating and
// turning), so every term of every operation is exercised.
#include <gtest/gtest.h>

#include <cmath>

#include "expr_test_support.hpp"
#include "foliate/core/error.hpp"

namespace foliate {
namespace {

using testing::check_position_node;
using testing::dual_scene;
using testing::Probe;
using testing::random_state;

struct Fixture {
  explicit Fixture(ExpressionGraph& g) {
    const Scene& scene = g.scene();
    left = g.link_frame(*scene.model.find_link("left_iiwa_link_6"));
    right = g.link_frame(*scene.model.find_link("right_iiwa_link_4"));
    shuttle = g.moving_frame(*scene.find_moving_frame("shuttle"));
    can = g.object_frame(1);  // grasped by the right hand in "carried"
    a = g.position(left);
    b = g.transform(shuttle, g.constant(Vec3(0.1, -0.05, 0.2)));
    u = g.axis(right, 1);
    x = g.component(a, 0);                        // [m]
    y = g.add(g.component(b, 2), g.time());       // moves with t
    z = g.affine(g.joint_position(9), 0.5, 2.0);  // > 0 within limits
  }
  FrameExpr left, right, shuttle, can;
  VectorExpr a, b, u;
  ScalarExpr x, y, z;
};

TEST(ExpressionOps, DerivativesMatchDifferences) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  const Fixture f(g);
  std::vector<std::pair<std::string, int>> ops = {
      {"add scalar", g.add(f.x, f.y).node},
      {"sub scalar", g.sub(f.x, f.y).node},
      {"affine scalar", g.affine(f.y, -1.5, 0.25).node},
      {"mul", g.mul(f.x, f.y).node},
      {"div", g.div(f.x, f.z).node},
      {"sqrt", g.sqrt(f.z).node},
      {"sin", g.sin(g.mul(f.x, f.y)).node},
      {"cos", g.cos(g.mul(f.x, f.y)).node},
      {"atan2", g.atan2(f.x, f.y).node},
      {"add vector", g.add(f.a, f.b).node},
      {"sub vector", g.sub(f.a, f.b).node},
      {"affine vector", g.affine(f.b, 0.5, Vec3(1, 0, -1)).node},
      {"scale", g.scale(f.y, f.a).node},
      {"component", g.component(f.u, 2).node},
      {"dot", g.dot(f.a, f.b).node},
      {"cross", g.cross(f.a, f.b).node},
      {"norm", g.norm(g.sub(f.a, f.b)).node},
      {"normalize", g.normalize(g.sub(f.a, f.b)).node},
      {"angle", g.angle(f.u, g.sub(f.b, f.a)).node},
      {"position", g.position(f.shuttle).node},
      {"axis x", g.axis(f.left, 0).node},
      {"axis z", g.axis(f.shuttle, 2).node},
      {"rotate", g.rotate(f.left, f.b).node},
      {"rotate_inverse", g.rotate_inverse(f.shuttle, f.a).node},
      {"transform", g.transform(f.can, f.a).node},
      {"inverse_transform", g.inverse_transform(f.left, f.b).node},
      {"quaternion_vector", g.quaternion_vector(g.relative(f.left, f.right)).node},
      {"compose", g.compose(f.left, f.shuttle).node},
      {"compose (object)", g.compose(f.can, f.right).node},
      {"inverse", g.inverse(f.left).node},
      {"inverse (moving)", g.inverse(f.shuttle).node},
      {"relative", g.relative(f.shuttle, f.can).node},
      {"relative (arms)", g.relative(f.right, f.left).node},
  };
  Rng rng(testing::test_seed());
  for (int k = 0; k < testing::test_count(8); ++k) {
    const testing::TestState s = random_state(scene, rng, "carried");
    for (const auto& [name, node] : ops) check_position_node(g, node, s, name);
  }
}

TEST(ExpressionOps, ValuesMatchTheOperationOnTheirInputs) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  const Fixture f(g);
  const ScalarExpr div = g.div(f.x, f.z), sq = g.sqrt(f.z), at = g.atan2(f.x, f.y),
                   nrm = g.norm(g.sub(f.a, f.b));
  const ScalarExpr ang = g.angle(f.u, g.sub(f.b, f.a)), dt = g.dot(f.a, f.b);
  const VectorExpr cr = g.cross(f.a, f.b), nz = g.normalize(g.sub(f.a, f.b)),
                   qv = g.quaternion_vector(f.left);
  const VectorExpr ri = g.rotate_inverse(f.shuttle, f.a), it = g.inverse_transform(f.left, f.b);
  const FrameExpr cp = g.compose(f.left, f.shuttle), inv = g.inverse(f.left);
  Rng rng(5);
  const testing::TestState s = random_state(scene, rng, "carried");
  Probe p(g,
          {div.node, sq.node, at.node, nrm.node, ang.node, dt.node, cr.node, nz.node, qv.node, ri.node,
           it.node, cp.node, inv.node},
          s.attachments);
  p.at(s.q, s.dq, s.t);
  const double x = p.evaluator().value(p.data(), f.x), y = p.evaluator().value(p.data(), f.y),
               z = p.evaluator().value(p.data(), f.z);
  const Vec3 a = p.evaluator().value(p.data(), f.a), b = p.evaluator().value(p.data(), f.b),
             u = p.evaluator().value(p.data(), f.u);
  const Iso3 left = p.evaluator().value(p.data(), f.left), shuttle = p.evaluator().value(p.data(), f.shuttle);
  const auto& ev = p.evaluator();
  const auto& d = p.data();
  EXPECT_DOUBLE_EQ(ev.value(d, div), x / z);
  EXPECT_DOUBLE_EQ(ev.value(d, sq), std::sqrt(z));
  EXPECT_DOUBLE_EQ(ev.value(d, at), std::atan2(x, y));
  EXPECT_DOUBLE_EQ(ev.value(d, nrm), (a - b).norm());
  EXPECT_NEAR(ev.value(d, ang), std::acos(u.dot((b - a).normalized())), 1e-12);
  EXPECT_DOUBLE_EQ(ev.value(d, dt), a.dot(b));
  EXPECT_TRUE(ev.value(d, cr).isApprox(a.cross(b)));
  EXPECT_TRUE(ev.value(d, nz).isApprox((a - b).normalized()));
  Quat q(left.linear());
  if (q.w() < 0) q.coeffs() *= -1.0;
  EXPECT_TRUE(ev.value(d, qv).isApprox(q.vec()));
  EXPECT_TRUE(ev.value(d, ri).isApprox(shuttle.linear().transpose() * a));
  EXPECT_TRUE(ev.value(d, it).isApprox(left.inverse() * b));
  EXPECT_TRUE(ev.value(d, cp).isApprox(left * shuttle));
  EXPECT_TRUE(ev.value(d, inv).isApprox(left.inverse()));
}

TEST(ExpressionOps, DegenerateInputsGiveDefinedResults) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  const VectorExpr zero = g.constant(Vec3::Zero());
  const ScalarExpr n = g.norm(zero);
  const ScalarExpr at = g.atan2(g.constant(0.0), g.constant(0.0));
  Rng rng(2);
  const testing::TestState s = random_state(scene, rng);
  Probe p(g, {n.node, at.node}, s.attachments);
  p.at(s.q, s.dq, s.t);
  EXPECT_EQ(p.value(n.node)[0], 0.0);
  EXPECT_EQ(p.derivatives(n.node).jacobian.norm(), 0.0);
  EXPECT_EQ(p.value(at.node)[0], 0.0);
  EXPECT_EQ(p.derivatives(at.node).bias[0], 0.0);
}

TEST(ExpressionOps, RejectsBadArguments) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  EXPECT_THROW(g.component(g.constant(Vec3::Zero()), 3), UsageError);
  EXPECT_THROW(g.axis(g.world(), -1), UsageError);
  EXPECT_THROW(
      g.signed_distance(g.world(), CollisionShape::sphere(-1.0), g.world(), CollisionShape::sphere(1.0)),
      UsageError);
  EXPECT_THROW(g.add(ScalarExpr{}, g.time()), UsageError);
  // A velocity-level node is no position-level operand.
  const VectorRateExpr v = g.linear(g.twist(g.link_frame(3)));
  EXPECT_THROW(g.dot(VectorExpr{v.node}, VectorExpr{v.node}), UsageError);
}

}  // namespace
}  // namespace foliate
