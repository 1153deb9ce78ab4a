// The acceptance test of issue 5 (part 4): grasp the cube of
// scenes/regrasp.yaml with a mode-change controller and place it on the
// upper table with another, from random valid start states (a collision-free
// configuration drawn uniformly within the joint limits, the cube anywhere in
// the lower table's start region at any yaw), by the controller sequence of
// seed Fig. 4.8:
//   1. joint target to a pre-grasp configuration (gripper 0.1 m back along
//      the approach of a top grasp, by analytic IK, the collision-free
//      solution nearest to the current configuration);
//   2. mode change cube@lower_table/bottom → cube@hand/top (that quarter turn);
//   3. joint target lifting the gripper 0.15 m;
//   4. joint target to the cube 0.05 m above a random placement in the
//      upper table's goal region;
//   5. mode change cube@hand/top → cube@upper_table/bottom.
// Each controller runs at the planning rate (40 Hz) with the seed's 10 s
// time-out. Controllers may get stuck (seed 4.3: CR-EST handles that); the
// test asserts the measured success rate's floor and that every failure is a
// reported time-out, never a violated limit or distance row (every sample
// of every controller is checked). The direct grasp from the random start
// states is measured for the record (docs/controllers.md); the mode changes
// alone from pre-grasp states are pre_grasp_mode_change_test, the dual-arm
// sequence dual_arm_grasp_place_test. FOLIATE_TEST_COUNT (default 20) and
// FOLIATE_TEST_SEED.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "grasp_place_support.hpp"

namespace foliate {
namespace {

using namespace foliate::testing;

// Success-rate floor of the sequence. Measured over 100 runs
// (docs/controllers.md): 97 % (seed 1), 93 % (seed 7).
constexpr double kSequenceFloor = 0.8;

TEST(GraspPlace, ControllerSequenceFromRandomStarts) {
  const Tally tally = run_sequences({kScene, "ch3-1", 0, 1, 0, kPlaced, kGrasped, kGoal},
                                    testing::test_count(20), testing::test_seed(1));
  EXPECT_GE(tally.reached, kSequenceFloor * tally.runs);
}

TEST(GraspPlace, DirectGraspFromRandomStartsIsMeasured) {
  // The grasp controller alone from the random starts of the first test:
  // its straight approach in the rows' space rarely fits the fingers around
  // the cube (1 mm each side), so these mostly end stuck, never unsafe.
  const Scene& scene = shipped_scene(kScene);
  const ConstraintGraph& graph = shipped_graph(kScene);
  const int from = graph.mode_index(kPlaced), to = graph.mode_index(kGrasped);
  Rng rng(testing::test_seed(1));
  const int count = testing::test_count(12) / 2;
  Tally tally;
  for (int i = 0; i < count; ++i) {
    WorldState s = random_start(scene, graph, rng);
    Attempt run;
    run.reached = run_controller(
        graph, ControllerSpec::mode_change(kPlaced, kGrasped, nearest_alternative(graph, from, to, s)), s,
        run, "grasp");
    tally.add(run);
  }
  tally.print("regrasp direct grasp from random starts");
  tally.check_safety();
  EXPECT_EQ(tally.runs, count);
}

}  // namespace
}  // namespace foliate
