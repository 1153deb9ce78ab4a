// Velocity-level expressions v(q, q̇, t): values against differences of the
// position-level expressions along the motion, ∂v/∂q̇ against differences in
// q̇, and the bias v̇ at q̈ = 0 against the first difference of v along
// q(s) = q + s q̇, t(s) = t + s. Relative twists are zero for rigidly
// attached frames.
#include <gtest/gtest.h>

#include "expr_test_support.hpp"
#include "foliate/core/error.hpp"

namespace foliate {
namespace {

using testing::check_rate_node;
using testing::dual_scene;
using testing::Probe;
using testing::random_state;

TEST(VelocityExpressions, DerivativesMatchDifferences) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  const FrameExpr left = g.link_frame(*scene.model.find_link("left_iiwa_link_7"));
  const FrameExpr right = g.gripper_frame(1);
  const FrameExpr shuttle = g.moving_frame(*scene.find_moving_frame("shuttle"));
  const FrameExpr plate = g.surface_frame(*scene.find_surface("plate"));
  const FrameExpr cube = g.object_frame(0);
  const VectorExpr p = g.transform(left, g.constant(Vec3(0.02, 0.1, -0.05)));
  const VectorExpr u = g.axis(shuttle, 0);
  const VectorRateExpr lin = g.linear(g.relative_twist(plate, left));
  const VectorRateExpr ang = g.angular(g.relative_twist(right, cube));
  std::vector<std::pair<std::string, int>> rates = {
      {"joint velocity", g.velocity(g.joint_position(4)).node},
      {"velocity of a scalar", g.velocity(g.dot(p, u)).node},
      {"velocity of a vector", g.velocity(p).node},
      {"twist", g.twist(left).node},
      {"twist of a moving frame", g.twist(shuttle).node},
      {"relative twist", g.relative_twist(shuttle, right).node},
      {"relative twist (object)", g.relative_twist(right, cube).node},
      {"relative twist in a third frame", g.relative_twist(plate, cube, left).node},
      {"rotate twist", g.rotate(shuttle, g.twist(right)).node},
      {"rotate_inverse twist", g.rotate_inverse(left, g.twist(cube)).node},
      {"linear", lin.node},
      {"angular", ang.node},
      {"add", g.add(lin, ang).node},
      {"sub", g.sub(lin, ang).node},
      {"scale", g.scale(lin, -2.0).node},
      {"component", g.component(ang, 1).node},
      {"add scalar", g.add(g.component(lin, 0), g.component(ang, 2)).node},
      {"sub scalar", g.sub(g.component(lin, 0), g.component(ang, 2)).node},
      {"scale scalar", g.scale(g.component(lin, 1), 3.0).node},
      {"rotate", g.rotate(shuttle, lin).node},
      {"rotate_inverse", g.rotate_inverse(left, ang).node},
      {"dot", g.dot(u, lin).node},
      {"cross", g.cross(p, ang).node},
  };
  Rng rng(testing::test_seed());
  for (const char* task : {"holding", "carried"}) {
    for (int k = 0; k < testing::test_count(5); ++k) {
      const testing::TestState s = random_state(scene, rng, task);
      for (const auto& [name, node] : rates) check_rate_node(g, node, s, std::string(task) + ": " + name);
    }
  }
}

TEST(VelocityExpressions, ValuesAreTheVelocitiesOfPositionExpressions) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  const FrameExpr shuttle = g.moving_frame(2);
  const FrameExpr hand = g.gripper_frame(0);
  const FrameExpr rel = g.relative(shuttle, hand);
  const TwistExpr twist = g.relative_twist(shuttle, hand);
  Rng rng(9);
  const testing::TestState s = random_state(scene, rng, "holding");
  Probe p(g, {rel.node, twist.node}, s.attachments);
  const double h = 1e-6;
  p.at(s.q - h * s.dq, s.dq, s.t - h);
  const Iso3 a = p.frame(rel.node);
  p.at(s.q + h * s.dq, s.dq, s.t + h);
  const Iso3 b = p.frame(rel.node);
  p.at(s.q, s.dq, s.t);
  const Vec6 v = p.evaluator().value(p.data(), twist);
  // Twist of T_shuttle^-1 T_hand, in the shuttle frame.
  EXPECT_LT((v.head<3>() - (b.translation() - a.translation()) / (2 * h)).norm(), 1e-7);
  EXPECT_LT((v.tail<3>() - testing::rotation_log(b.linear() * a.linear().transpose()) / (2 * h)).norm(),
            1e-7);
}

TEST(VelocityExpressions, RelativeTwistInAThirdFrame) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  const FrameExpr a = g.moving_frame(2), b = g.gripper_frame(0), c = g.link_frame(5);
  const TwistExpr in_a = g.relative_twist(a, b), in_c = g.relative_twist(a, b, c);
  Rng rng(12);
  const testing::TestState s = random_state(scene, rng, "holding");
  Probe p(g, {in_a.node, in_c.node, a.node, c.node}, s.attachments);
  p.at(s.q, s.dq, s.t);
  const Mat3 r = p.frame(c.node).linear().transpose() * p.frame(a.node).linear();
  const Vec6 va = p.evaluator().value(p.data(), in_a), vc = p.evaluator().value(p.data(), in_c);
  EXPECT_TRUE(vc.head<3>().isApprox(r * va.head<3>(), 1e-12));
  EXPECT_TRUE(vc.tail<3>().isApprox(r * va.tail<3>(), 1e-12));
}

TEST(VelocityExpressions, RigidlyAttachedFramesHaveZeroRelativeTwist) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  // The cube is held by the left hand, the can rides the shuttle ("holding").
  const TwistExpr held = g.relative_twist(g.gripper_frame(0), g.object_frame(0));
  const TwistExpr carried = g.relative_twist(g.moving_frame(2), g.object_frame(1));
  const TwistExpr moving = g.relative_twist(g.gripper_frame(1), g.object_frame(0));
  Rng rng(4);
  const testing::TestState s = random_state(scene, rng, "holding");
  Probe p(g, {held.node, carried.node, moving.node}, s.attachments);
  p.at(s.q, s.dq, s.t);
  EXPECT_LT(p.evaluator().value(p.data(), held).norm(), 1e-12);
  EXPECT_LT(p.evaluator().value(p.data(), carried).norm(), 1e-12);
  EXPECT_LT(p.derivatives(held.node).bias.norm(), 1e-12);
  EXPECT_LT(p.derivatives(held.node).jacobian.norm(), 1e-12);
  EXPECT_GT(p.evaluator().value(p.data(), moving).norm(), 1e-3);
}

TEST(VelocityExpressions, RejectsMixedLevels) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  const VectorRateExpr v = g.linear(g.twist(g.world()));
  EXPECT_THROW(g.component(v, 5), UsageError);
  EXPECT_THROW(g.rotate(FrameExpr{v.node}, v), UsageError);
  Constraint c("c", g);
  EXPECT_THROW(c.add_row("v", v.node, 0, RowLevel::kPosition, Bounds::equal()), UsageError);
  EXPECT_THROW(c.add_row("f", g.world().node, 0, RowLevel::kPosition, Bounds::equal()), UsageError);
}

}  // namespace
}  // namespace foliate
