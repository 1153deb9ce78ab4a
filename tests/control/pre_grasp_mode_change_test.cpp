// The two mode changes of grasp_place_test.cpp without the joint targets
// that bring the gripper to its approach: grasp from random valid
// pre-grasp states of scenes/regrasp.yaml, lift, place onto the upper table.
// FOLIATE_TEST_COUNT (default 20) and FOLIATE_TEST_SEED.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "grasp_place_support.hpp"

namespace foliate {
namespace {

using namespace foliate::testing;

// Measured over 100 runs (docs/controllers.md): 82 % (seed 2), 88 % (seed 7).
constexpr double kModeChangeFloor = 0.6;

TEST(GraspPlace, ModeChangesFromRandomPreGraspStates) {
  // The two mode changes alone: from a random valid pre-grasp state (the
  // cube anywhere in the start region at any yaw, the gripper 0.05-0.15 m
  // back along the approach of a random top grasp, any arm angle and IK
  // branch that is collision free), grasp; lift 0.2-0.3 m with one joint
  // target (from the lower table, the place controller's straight approach
  // would sweep the cube through the upper table's edge); place on the
  // upper table in its goal region directly (its height and region rows
  // converge together: the cube descends onto the table).
  const Scene& scene = shipped_scene(kScene);
  const ConstraintGraph& graph = shipped_graph(kScene);
  const testing::ArmIk ik(scene, 0);
  Rng rng(testing::test_seed(2));
  const int count = testing::test_count(20);
  Tally tally;
  for (int i = 0; i < count; ++i) {
    WorldState s = random_start(scene, graph, rng);
    const int alternative = static_cast<int>(rng.below(4));
    const std::vector<VecX> solutions = ik.solutions(
        s.q, top_grasp(scene, s, alternative) * Eigen::Translation3d(0, 0, -rng.uniform(0.05, 0.15)));
    const CollisionWorkspacePtr ws = graph.checker().make_workspace();
    std::vector<VecX> valid;
    for (const VecX& q : solutions) {
      if (graph.checker().is_valid(q, s.attachments, 0.0, *ws)) valid.push_back(q);
    }
    if (valid.empty()) continue;
    s.q = valid[rng.below(valid.size())];
    Attempt run;
    run.reached =
        run_controller(graph, ControllerSpec::mode_change(kPlaced, kGrasped, alternative), s, run, "grasp");
    if (run.reached) {
      RobotData data(scene.model);
      compute_kinematics(scene.model, s.q, data);
      std::optional<VecX> lifted;
      for (double h = 0.3; h > 0.19 && !lifted; h -= 0.05) {
        lifted = reach(graph, ik, s.q, Eigen::Translation3d(0, 0, h) * gripper_pose(scene, data, 0),
                       s.attachments);
      }
      run.reached =
          lifted.has_value() &&
          run_controller(graph, ControllerSpec::joint_target(kGrasped, controllable_part(graph, *lifted)), s,
                         run, "lift") &&
          run_controller(graph, ControllerSpec::mode_change(kGrasped, kGoal), s, run, "place");
      if (!lifted) run.failed_at = "lift (no IK)";
    }
    tally.add(run);
  }
  tally.print("regrasp mode changes from random pre-grasp states");
  tally.check_safety();
  EXPECT_GE(tally.reached, kModeChangeFloor * tally.runs);
}

}  // namespace
}  // namespace foliate
