// Every leaf of the expression graph: its value against direct forward
// kinematics (scene_kinematics.hpp, MovingFrame::pose_at), its Jacobian,
// time partial, velocity and bias against finite differences, for every
// kind of attachment (placed on a fixed table, on the conveyor's tray and
// on the turntable's plate; grasped by either hand; fixed to the moving,
// turning shuttle). Also: merged nodes, bad handles and names.
#include <gtest/gtest.h>

#include "expr_test_support.hpp"
#include "foliate/core/error.hpp"
#include "foliate/model/kinematics.hpp"
#include "foliate/scene/scene_kinematics.hpp"

namespace foliate {
namespace {

using testing::check_position_node;
using testing::dual_scene;
using testing::Probe;
using testing::random_state;

TEST(ExpressionLeaves, ValuesMatchForwardKinematics) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  const FrameExpr left = g.link_frame(*scene.model.find_link("left_iiwa_link_5"));
  const FrameExpr hand = g.gripper_frame(1);
  const FrameExpr tray = g.surface_frame(*scene.find_surface("tray"));
  const FrameExpr plate = g.surface_frame(*scene.find_surface("plate"));
  const FrameExpr table = g.surface_frame(*scene.find_surface("table"));
  const FrameExpr post = g.obstacle_frame(*scene.find_obstacle("post"));
  const FrameExpr shuttle = g.moving_frame(*scene.find_moving_frame("shuttle"));
  const FrameExpr cube = g.object_frame(0), can = g.object_frame(1);
  const ScalarExpr q3 = g.joint_position(3), t = g.time();
  const ScalarExpr c = g.constant(2.5);
  const VectorExpr cv = g.constant(Vec3(1, 2, 3));
  const FrameExpr cf = g.constant(Iso3(AngleAxis(0.3, Vec3::UnitY())));
  const FrameExpr world = g.world();
  Rng rng(11);
  RobotData data(scene.model);
  for (const char* task : {"resting", "holding", "carried"}) {
    SCOPED_TRACE(task);
    const testing::TestState s = random_state(scene, rng, task);
    Probe p(g,
            {left.node, hand.node, tray.node, plate.node, table.node, post.node, shuttle.node, cube.node,
             can.node, q3.node, t.node, c.node, cv.node, cf.node, world.node},
            s.attachments);
    p.at(s.q, s.dq, s.t);
    compute_kinematics(scene.model, s.q, data);
    auto same = [](const Iso3& a, const Iso3& b) { return a.isApprox(b, 1e-12); };
    EXPECT_TRUE(same(p.frame(left.node),
                     data.link_poses[static_cast<std::size_t>(*scene.model.find_link("left_iiwa_link_5"))]));
    EXPECT_TRUE(same(p.frame(hand.node), gripper_pose(scene, data, 1)));
    EXPECT_TRUE(same(p.frame(tray.node), surface_pose(scene, 1, s.t)));
    EXPECT_TRUE(same(p.frame(plate.node), surface_pose(scene, 2, s.t)));
    EXPECT_TRUE(same(p.frame(table.node), surface_pose(scene, 0, s.t)));
    EXPECT_TRUE(same(p.frame(post.node), obstacle_pose(scene, *scene.find_obstacle("post"), s.t)));
    EXPECT_TRUE(same(p.frame(shuttle.node), scene.moving_frames[2].pose_at(s.t)));
    EXPECT_TRUE(same(p.frame(cube.node), object_pose(scene, data, s.attachments[0], s.t)));
    EXPECT_TRUE(same(p.frame(can.node), object_pose(scene, data, s.attachments[1], s.t)));
    EXPECT_DOUBLE_EQ(p.value(q3.node)[0], s.q[3]);
    EXPECT_DOUBLE_EQ(p.value(t.node)[0], s.t);
    EXPECT_DOUBLE_EQ(p.value(c.node)[0], 2.5);
    EXPECT_EQ(p.value(cv.node), Vec3(1, 2, 3));
    EXPECT_TRUE(same(p.frame(cf.node), Iso3(AngleAxis(0.3, Vec3::UnitY()))));
    EXPECT_TRUE(same(p.frame(world.node), Iso3::Identity()));
    // Constants have no derivatives.
    EXPECT_EQ(p.derivatives(cf.node).bias.norm() + p.derivatives(cf.node).jacobian.norm(), 0.0);
  }
}

TEST(ExpressionLeaves, DerivativesMatchDifferences) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  std::vector<std::pair<std::string, int>> leaves = {
      {"joint 9", g.joint_position(9).node},
      {"time", g.time().node},
      {"link left_iiwa_link_7", g.link_frame(*scene.model.find_link("left_iiwa_link_7")).node},
      {"link right_gripper_finger_left",
       g.link_frame(*scene.model.find_link("right_gripper_finger_left")).node},
      {"gripper left_hand", g.gripper_frame(0).node},
      {"surface tray (conveyor)", g.surface_frame(1).node},
      {"surface plate (turntable)", g.surface_frame(2).node},
      {"obstacle post (turntable)", g.obstacle_frame(*scene.find_obstacle("post")).node},
      {"obstacle probe (shuttle)", g.obstacle_frame(*scene.find_obstacle("probe")).node},
      {"moving frame shuttle", g.moving_frame(2).node},
      {"cube", g.object_frame(0).node},
      {"can", g.object_frame(1).node},
      {"cube with offset",
       g.compose(g.object_frame(0), g.constant(Iso3(Eigen::Translation3d(0.1, -0.2, 0.05) *
                                                    AngleAxis(0.7, Vec3(1, 1, 0).normalized()))))
           .node},
  };
  Rng rng(testing::test_seed());
  for (const char* task : {"resting", "holding", "carried"}) {
    for (int k = 0; k < testing::test_count(5); ++k) {
      const testing::TestState s = random_state(scene, rng, task);
      for (const auto& [name, node] : leaves)
        check_position_node(g, node, s, std::string(task) + ": " + name);
    }
  }
}

TEST(ExpressionLeaves, IdenticalNodesAreMerged) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  const FrameExpr a = g.link_frame(5);
  const int size = g.size();
  EXPECT_EQ(g.link_frame(5).node, a.node);
  EXPECT_EQ(g.position(a).node, g.position(a).node);
  EXPECT_EQ(g.frame(FrameKind::kObject, "cube").node, g.object_frame(0).node);
  EXPECT_EQ(g.compose(g.link_frame(0), g.constant(Iso3::Identity())).node, g.world().node);
  EXPECT_NE(g.constant(1.0).node, g.constant(2.0).node);
  EXPECT_GT(g.size(), size);
  // A leaf composed with a constant is a leaf (folded).
  const FrameExpr folded = g.compose(g.gripper_frame(0), g.constant(Iso3(Eigen::Translation3d(0, 0, 0.1))));
  EXPECT_EQ(g.node(folded.node).op, ExprOp::kCarrierFrame);
}

TEST(ExpressionLeaves, RejectsBadHandlesAndNames) {
  const Scene& scene = dual_scene();
  ExpressionGraph g(scene);
  EXPECT_THROW(g.joint_position(-1), UsageError);
  EXPECT_THROW(g.joint_position(scene.model.dof()), UsageError);
  EXPECT_THROW(g.link_frame(1000), UsageError);
  EXPECT_THROW(g.gripper_frame(2), UsageError);
  EXPECT_THROW(g.object_frame(-1), UsageError);
  EXPECT_THROW(g.surface_frame(3), UsageError);
  EXPECT_THROW(g.obstacle_frame(99), UsageError);
  EXPECT_THROW(g.moving_frame(3), UsageError);
  EXPECT_THROW(g.position(FrameExpr{}), UsageError);
  EXPECT_THROW(g.position(FrameExpr{g.size() + 5}), UsageError);
  // A handle naming a node of another type.
  EXPECT_THROW(g.position(FrameExpr{g.time().node}), UsageError);
  EXPECT_THROW(g.axis(g.world(), 3), UsageError);
  try {
    g.frame(FrameKind::kLink, "left_iiwa_link_99", "constraints.c.frame");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), testing::kDualScenePath);
    EXPECT_EQ(e.field(), "constraints.c.frame");
    EXPECT_NE(e.reason().find("unknown link 'left_iiwa_link_99'"), std::string::npos);
  }
  EXPECT_THROW(g.frame(FrameKind::kSurface, "floor"), InputError);  // an obstacle, not a surface
  EXPECT_THROW(g.frame(FrameKind::kGripper, "left"), InputError);
  EXPECT_THROW(g.frame(FrameKind::kObject, "mug"), InputError);
  EXPECT_THROW(g.frame(FrameKind::kObstacle, "tray_x"), InputError);
  EXPECT_THROW(g.frame(FrameKind::kMovingFrame, "belt"), InputError);
  EXPECT_THROW(g.frame(FrameKind::kWorld, "earth"), InputError);
  EXPECT_THROW(g.joint_position("left_iiwa_joint_8"), InputError);
  EXPECT_THROW(g.joint_position("left_arm_mount"), InputError);  // fixed joint
  EXPECT_THROW(g.find_body("nothing"), InputError);
  EXPECT_EQ(g.joint_position("right_iiwa_joint_2").node, g.joint_position(8).node);
  EXPECT_EQ(g.frame(FrameKind::kMovingFrame, "world").node, g.world().node);
  // Evaluating a node the evaluator did not plan.
  ExpressionEvaluator ev(g, {g.time().node});
  ExpressionData data(ev);
  EXPECT_THROW(ev.value(data, g.joint_position(0)), UsageError);
  EXPECT_THROW(ExpressionEvaluator(g, {g.time().node}, {g.time().node}), UsageError);  // lazy non-frame leaf
  KinematicState not_computed(scene);
  EXPECT_THROW(ev.evaluate(not_computed, data), UsageError);
  ExpressionEvaluator other(g, {g.time().node});
  ExpressionData other_data(other);
  KinematicState ks(scene);
  const testing::TestState s = [&] {
    Rng rng(1);
    return random_state(scene, rng);
  }();
  compute_kinematic_state(scene, s.q, s.dq, s.t, s.attachments, ks);
  EXPECT_THROW(ev.evaluate(ks, other_data), UsageError);
}

}  // namespace
}  // namespace foliate
