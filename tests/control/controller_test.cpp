// The control cycle on scenes/regrasp.yaml and its generated graph: a grasp
// from straight above switches the mode with the cube where it was; the
// warm-started QP gives the cold solution; u stays within the control
// bounds; a start that no control can keep within a joint limit is handled
// by the counted fallback; time-outs, restarts and misuse.
#include "foliate/control/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "control_test_support.hpp"
#include "foliate/control/nearest_alternative.hpp"
#include "foliate/control/simulation.hpp"
#include "foliate/core/error.hpp"
#include "foliate/scene/scene_kinematics.hpp"

namespace foliate {
namespace {

using testing::shipped_graph;
using testing::shipped_scene;

constexpr const char* kPlaced = "cube@lower_table/bottom";
constexpr const char* kGrasped = "cube@hand/top";

// The task's start with the cube at (x, y, yaw) on the lower table and the
// gripper `height` above a top grasp of it (approach straight down), the
// IK solution nearest to `q0`.
WorldState above_the_cube(double x, double y, double yaw, double height, double grasp_angle) {
  const Scene& scene = shipped_scene("regrasp.yaml");
  WorldState s = scene.find_task("ch3-1")->start;
  s.attachments[0].relative = testing::resting_pose(scene, 0, 0, x, y, yaw);
  RobotData data(scene.model);
  compute_kinematics(scene.model, s.q, data);
  const Iso3 T_world_cube = object_pose(scene, data, s.attachments[0], 0.0);
  const Iso3 T_world_grasp = T_world_cube * scene.objects[0].grasps[1].grasp_at(grasp_angle) *
                             Eigen::Translation3d(0.0, 0.0, -height);
  const testing::ArmIk ik(scene, 0);
  const CollisionWorkspacePtr ws = shipped_graph("regrasp.yaml").checker().make_workspace();
  for (const VecX& q : ik.solutions(scene.named_configurations.at("in_box"), T_world_grasp)) {
    if (shipped_graph("regrasp.yaml").checker().is_valid(q, s.attachments, 0.0, *ws)) {
      s.q = q;
      return s;
    }
  }
  ADD_FAILURE() << "no collision-free IK solution above the cube";
  return s;
}

TEST(Controller, GraspSwitchesWithTheCubeWhereItWas) {
  const ConstraintGraph& graph = shipped_graph("regrasp.yaml");
  const Scene& scene = graph.scene();
  const WorldState start = above_the_cube(0.0, -0.2, 0.3, 0.15, std::numbers::pi / 2);
  const int from = graph.mode_index(kPlaced), to = graph.mode_index(kGrasped);
  const int alternative = nearest_alternative(graph, from, to, start);
  EXPECT_EQ(alternative, 3);  // the 90° grasp the gripper was put over
  const Controller grasp(graph, ControllerSpec::mode_change(kPlaced, kGrasped, alternative));
  const SimulationResult r = simulate(grasp, start, 40.0, 10.0, true);
  ASSERT_EQ(r.status, ControlStatus::kReached);
  EXPECT_EQ(r.mode, to);
  EXPECT_EQ(r.fallbacks, 0);
  EXPECT_EQ(r.trajectory.modes.back(), to);
  ASSERT_EQ(r.state.attachments.size(), 1u);
  const Attachment& held = r.state.attachments[0];
  EXPECT_EQ(held.kind, AttachmentKind::kGrasped);
  EXPECT_EQ(held.parent, 0);
  EXPECT_EQ(held.feature, 1);
  // The cube has not moved: its pose through the new attachment is the old one.
  RobotData data(scene.model);
  compute_kinematics(scene.model, r.state.q, data);
  const Iso3 before = object_pose(scene, data, start.attachments[0], r.state.time);
  const Iso3 after = object_pose(scene, data, held, r.state.time);
  EXPECT_LT((before.translation() - after.translation()).norm(), 1e-12);
  EXPECT_LT((before.linear() - after.linear()).norm(), 1e-12);
  // And it is held within the tolerance of the 90° grasp.
  const Iso3 ideal = scene.objects[0].grasps[1].grasp_at(std::numbers::pi / 2).inverse();
  EXPECT_LT((held.relative.translation() - ideal.translation()).norm(), 2e-3);
  EXPECT_LT((held.relative.linear() - ideal.linear()).norm(), 5e-3);
  // The step that reported the switch named the same attachments.
  ControllerData d(grasp);
  WorldState at_switch = r.state;
  at_switch.attachments = start.attachments;
  const ControlCycle& cycle = step(grasp, at_switch, d);
  EXPECT_EQ(cycle.status, ControlStatus::kReached);
  EXPECT_EQ(cycle.mode, to);
  ASSERT_EQ(cycle.attachments.size(), 1u);
  EXPECT_TRUE(cycle.attachments[0].relative.isApprox(held.relative, 1e-12));
  EXPECT_TRUE(cycle.u.isZero());
}

TEST(Controller, WarmStartGivesTheColdSolutionWithinTheBounds) {
  const ConstraintGraph& graph = shipped_graph("regrasp.yaml");
  const WorldState start = above_the_cube(0.05, -0.15, -0.4, 0.2, 0.0);
  const int from = graph.mode_index(kPlaced), to = graph.mode_index(kGrasped);
  const Controller grasp(
      graph, ControllerSpec::mode_change(kPlaced, kGrasped, nearest_alternative(graph, from, to, start)));
  const VecX k = graph.control_bounds().k;
  ControllerData data(grasp);
  WorldState s = start;
  const double dt = 1.0 / 40.0;
  int compared = 0, changed_rows = 0, previous_rows = -1;
  for (int cycle = 0; cycle < 400; ++cycle) {
    const ControlCycle& c = step(grasp, s, data);
    if (c.status != ControlStatus::kRunning) break;
    ASSERT_FALSE(c.fallback) << "cycle " << cycle;
    for (int j = 0; j < grasp.controls(); ++j) {
      EXPECT_LE(std::abs(c.u[j]), k[j] * (1.0 + 1e-9)) << "cycle " << cycle << " axis " << j;
    }
    // The same QP solved cold.
    DenseQpSolver cold;
    QpResult result;
    ASSERT_EQ(cold.solve(data.qp, result), QpStatus::kOptimal);
    EXPECT_LT((result.x.head(grasp.controls()) - c.u).norm(), 1e-7 * (1.0 + c.u.norm())) << "cycle " << cycle;
    ++compared;
    changed_rows += previous_rows >= 0 && c.safety_rows != previous_rows ? 1 : 0;
    previous_rows = c.safety_rows;
    for (int j = 0; j < grasp.controls(); ++j) {
      const int i = graph.controllable()[static_cast<std::size_t>(j)];
      s.q[i] += s.dq[i] * dt + 0.5 * c.u[j] * dt * dt;
      s.dq[i] += c.u[j] * dt;
    }
    s.time += dt;
  }
  EXPECT_GT(compared, 40);
  EXPECT_GT(changed_rows, 0) << "the distance rows never changed: the row matching was not exercised";
}

TEST(Controller, FallbackWhenNoControlKeepsALimit) {
  // Joint 1 0.05 rad below its upper limit, moving toward it at 1.4 rad/s:
  // the limit row asks for more deceleration than the 8 rad/s² bound gives,
  // so the QP with the safety rows hard is infeasible. The fallback relaxes
  // them (counted), u brakes at the bound, and the cycles after the joint
  // has stopped are feasible again.
  const ConstraintGraph& graph = shipped_graph("regrasp.yaml");
  const Scene& scene = graph.scene();
  WorldState s = scene.find_task("ch3-1")->start;
  s.q[0] = scene.model.upper_limits()[0] - 0.05;
  s.dq[0] = 1.4;
  VecX target = VecX::Zero(7);
  const Controller controller(graph, ControllerSpec::joint_target(kPlaced, target));
  ControllerData data(controller);
  const SimulationResult r = simulate(controller, data, s, {200.0, 10.0, true});
  EXPECT_GT(r.fallbacks, 0);
  EXPECT_EQ(r.failures, 0);
  EXPECT_EQ(r.status, ControlStatus::kReached);  // it recovers and reaches the target
  // The first cycle is a fallback that brakes joint 1 as hard as allowed.
  ControllerData first(controller);
  const ControlCycle& c = step(controller, s, first);
  EXPECT_TRUE(c.fallback);
  EXPECT_EQ(c.qp_status, QpStatus::kInfeasible);
  EXPECT_EQ(first.fallbacks, 1);
  EXPECT_NEAR(c.u[0], -graph.control_bounds().k[0], 1e-6);
  // The overshoot is what braking at the bound from 1.4 rad/s allows, no more.
  double worst = 0.0;
  for (const VecX& q : r.trajectory.q) worst = std::max(worst, q[0] - scene.model.upper_limits()[0]);
  const double braking = 1.4 * 1.4 / (2.0 * graph.control_bounds().k[0]) - 0.05;
  EXPECT_GT(worst, 0.0);
  EXPECT_LT(worst, braking + 0.01);
}

TEST(Controller, StuckAfterTheTimeOutAndRestart) {
  const ConstraintGraph& graph = shipped_graph("regrasp.yaml");
  WorldState s = graph.scene().find_task("ch3-1")->start;
  s.time = 3.0;  // the clock starts at the first cycle, not at 0
  const Controller grasp(graph, ControllerSpec::mode_change(kPlaced, kGrasped, 0));
  ControllerData data(grasp);
  EXPECT_EQ(step(grasp, s, data).status, ControlStatus::kRunning);
  EXPECT_EQ(data.cycle.mode, grasp.mode());
  s.time = 3.0 + 9.99;
  EXPECT_EQ(step(grasp, s, data).status, ControlStatus::kRunning);
  s.time = 3.0 + 10.0;
  const ControlCycle& stuck = step(grasp, s, data);
  EXPECT_EQ(stuck.status, ControlStatus::kStuck);
  EXPECT_TRUE(stuck.u.isZero());
  EXPECT_EQ(data.cycles, 3);
  data.restart(0.5);
  EXPECT_EQ(data.cycles, 0);
  EXPECT_EQ(step(grasp, s, data).status, ControlStatus::kRunning);
  s.time += 0.5;
  EXPECT_EQ(step(grasp, s, data).status, ControlStatus::kStuck);
  // simulate() counts the cycles of a whole time-out: 2 s at 40 Hz.
  const SimulationResult r = simulate(grasp, data, s, {40.0, 2.0, false});
  EXPECT_EQ(r.status, ControlStatus::kStuck);
  EXPECT_EQ(r.cycles, 81);  // 80 control cycles, then the time-out
  EXPECT_NEAR(r.state.time - s.time, 2.0, 1e-12);
}

TEST(Controller, Misuse) {
  const ConstraintGraph& graph = shipped_graph("regrasp.yaml");
  const WorldState start = graph.scene().find_task("ch3-1")->start;
  const Controller grasp(graph, ControllerSpec::mode_change(kPlaced, kGrasped, 0));
  const Controller other(graph, ControllerSpec::mode_change(kPlaced, kGrasped, 1));
  ControllerData data(grasp);
  EXPECT_THROW(step(other, start, data), UsageError);  // data of another controller
  WorldState held = start;
  held.attachments[0].kind = AttachmentKind::kGrasped;
  held.attachments[0].parent = 0;
  held.attachments[0].feature = 1;
  EXPECT_THROW(step(grasp, held, data), UsageError);  // not in the controller's mode
  WorldState short_q = start;
  short_q.q.resize(3);
  EXPECT_THROW(step(grasp, short_q, data), UsageError);
  WorldState no_objects = start;
  no_objects.attachments.clear();
  EXPECT_THROW(step(grasp, no_objects, data), UsageError);
  EXPECT_THROW(simulate(grasp, data, start, {std::numeric_limits<double>::infinity(), 1.0, false}),
               InputError);
}

}  // namespace
}  // namespace foliate
