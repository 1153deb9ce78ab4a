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
// of every controller is checked). A second test runs the mode changes
// alone from random pre-grasp states, and the direct grasp from the random
// start states is measured for the record (docs/controllers.md).
// FOLIATE_TEST_COUNT (default 20) and FOLIATE_TEST_SEED.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <numbers>
#include <optional>
#include <string>

#include "control_test_support.hpp"
#include "foliate/control/nearest_alternative.hpp"
#include "foliate/scene/scene_kinematics.hpp"

namespace foliate {
namespace {

using testing::shipped_graph;
using testing::shipped_scene;

constexpr const char* kScene = "regrasp.yaml";
constexpr const char* kPlaced = "cube@lower_table/bottom";
constexpr const char* kGrasped = "cube@hand/top";
constexpr const char* kGoal = "cube@upper_table/bottom";
constexpr int kTopFamily = 1;         // cube_faces: bottom, top, ...
constexpr double kPreGrasp = 0.1;     // [m] back along the approach axis
constexpr double kLift = 0.15;        // [m] up after the grasp
constexpr double kAbovePlace = 0.05;  // [m] above the placement before placing
// Success-rate floors. Measured over 100 runs (docs/controllers.md): the
// sequence 97 %, the mode changes alone 82 %.
constexpr double kSequenceFloor = 0.8;
constexpr double kModeChangeFloor = 0.6;
using testing::kDistanceTolerance;
using testing::kLimitTolerance;

struct Attempt {
  bool reached = false;
  std::string failed_at;  // the controller that got stuck
  long fallbacks = 0;
  double worst_limit = 0.0, worst_velocity = 0.0, min_distance = 1e9;
};

// Simulates one controller from `state` (advanced in place on success) and
// checks every sample.
bool run_controller(const ConstraintGraph& graph, const ControllerSpec& spec, WorldState& state, Attempt& run,
                    const std::string& label) {
  const Controller controller(graph, spec);
  const SimulationResult r = simulate(controller, state, 40.0, 10.0, true);
  const testing::SafetyReport s = testing::check_trajectory(graph, r.trajectory, controller.mode(),
                                                            state.attachments, r.state.attachments);
  run.fallbacks += r.fallbacks;
  run.worst_limit = std::max(run.worst_limit, s.worst_limit);
  run.worst_velocity = std::max(run.worst_velocity, s.worst_velocity);
  run.min_distance = std::min(run.min_distance, s.min_distance);
  EXPECT_TRUE(r.status == ControlStatus::kReached || r.status == ControlStatus::kStuck);
  if (s.min_distance < -kDistanceTolerance) std::printf("  %s: %s\n", label.c_str(), s.closest.c_str());
  if (r.status != ControlStatus::kReached) {
    run.failed_at = label;
    return false;
  }
  state = r.state;
  return true;
}

// The collision-free IK configuration nearest to q with the gripper at
// T_world_grasp (attachments as given), if any.
std::optional<VecX> reach(const ConstraintGraph& graph, const testing::ArmIk& ik, const VecX& q,
                          const Iso3& T_world_grasp, const std::vector<Attachment>& attachments) {
  const CollisionWorkspacePtr ws = graph.checker().make_workspace();
  for (const VecX& candidate : ik.solutions(q, T_world_grasp)) {
    if (graph.checker().is_valid(candidate, attachments, 0.0, *ws)) return candidate;
  }
  return std::nullopt;
}

VecX controllable_part(const ConstraintGraph& graph, const VecX& q) {
  VecX out(static_cast<Eigen::Index>(graph.controllable().size()));
  for (std::size_t j = 0; j < graph.controllable().size(); ++j)
    out[static_cast<Eigen::Index>(j)] = q[graph.controllable()[j]];
  return out;
}

// A random valid start: the cube anywhere in the start region at any yaw,
// the arm collision free anywhere within its limits, at rest.
WorldState random_start(const Scene& scene, const ConstraintGraph& graph, Rng& rng) {
  WorldState s = scene.find_task("ch3-1")->start;
  const PlacementRegion& region = scene.surfaces[0].regions[0];
  s.attachments[0].relative = testing::resting_pose(scene, 0, 0, rng.uniform(region.min.x(), region.max.x()),
                                                    rng.uniform(region.min.y(), region.max.y()),
                                                    rng.uniform(-std::numbers::pi, std::numbers::pi));
  const VecX lo = scene.model.lower_limits(), hi = scene.model.upper_limits();
  const std::optional<VecX> q = testing::valid_configuration(scene, graph.checker(), s.attachments, [&] {
    VecX r(lo.size());
    for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = rng.uniform(lo[i], hi[i]);
    return r;
  });
  EXPECT_TRUE(q.has_value());
  if (q) s.q = *q;
  return s;
}

// T_world_grasp of the top grasp at quarter turn `alternative` of the cube as it rests.
Iso3 top_grasp(const Scene& scene, const WorldState& s, int alternative) {
  RobotData data(scene.model);
  compute_kinematics(scene.model, s.q, data);
  const GraspFamily& top = scene.objects[0].grasps[kTopFamily];
  return object_pose(scene, data, s.attachments[0], s.time) *
         top.grasp_at(top.angle_min + alternative * top.angle_step);
}

struct Tally {
  int runs = 0, reached = 0;
  std::map<std::string, int> stuck;  // by controller
  long fallbacks = 0;
  double worst_limit = 0.0, worst_velocity = 0.0, min_distance = 1e9;
  void add(const Attempt& r) {
    ++runs;
    reached += r.reached ? 1 : 0;
    if (!r.reached) ++stuck[r.failed_at];
    fallbacks += r.fallbacks;
    worst_limit = std::max(worst_limit, r.worst_limit);
    worst_velocity = std::max(worst_velocity, r.worst_velocity);
    min_distance = std::min(min_distance, r.min_distance);
  }
  void print(const char* what) const {
    std::printf("%s: %d / %d placed (%.0f %%); stuck:", what, reached, runs,
                100.0 * reached / std::max(runs, 1));
    for (const auto& [label, count] : stuck) std::printf(" %s %d", label.c_str(), count);
    std::printf("; %ld fallback cycles, worst limit %.3g, worst velocity %.3g, min distance %.3g m\n",
                fallbacks, worst_limit, worst_velocity, min_distance);
  }
  void check_safety() const {
    EXPECT_LE(worst_limit, kLimitTolerance);
    EXPECT_LE(worst_velocity, kLimitTolerance);
    EXPECT_GE(min_distance, -kDistanceTolerance);
  }
};

TEST(GraspPlace, ControllerSequenceFromRandomStarts) {
  const Scene& scene = shipped_scene(kScene);
  const ConstraintGraph& graph = shipped_graph(kScene);
  const int from = graph.mode_index(kPlaced), to = graph.mode_index(kGrasped);
  const testing::ArmIk ik(scene, 0);
  Rng rng(testing::test_seed(1));
  const int count = testing::test_count(20);
  Tally tally;
  int no_ik = 0;
  for (int i = 0; i < count; ++i) {
    WorldState s = random_start(scene, graph, rng);
    // 1. Pre-grasp: the quarter turn whose pre-grasp configuration is nearest.
    std::optional<VecX> pre;
    int alternative = -1;
    for (int a = 0; a < 4; ++a) {
      const std::optional<VecX> q = reach(
          graph, ik, s.q, top_grasp(scene, s, a) * Eigen::Translation3d(0, 0, -kPreGrasp), s.attachments);
      if (q && (!pre || (*q - s.q).norm() < (*pre - s.q).norm())) {
        pre = q;
        alternative = a;
      }
    }
    if (!pre) {
      ++no_ik;
      continue;
    }
    Attempt run;
    run.reached =
        run_controller(graph, ControllerSpec::joint_target(kPlaced, controllable_part(graph, *pre)), s, run,
                       "pre-grasp") &&
        run_controller(graph, ControllerSpec::mode_change(kPlaced, kGrasped, alternative), s, run, "grasp");
    if (run.reached) {
      EXPECT_EQ(nearest_alternative(graph, from, to, s), alternative);
      // 3. Lift.
      RobotData data(scene.model);
      compute_kinematics(scene.model, s.q, data);
      const Iso3 T_world_grasp = gripper_pose(scene, data, 0);
      const std::optional<VecX> lifted =
          reach(graph, ik, s.q, Eigen::Translation3d(0, 0, kLift) * T_world_grasp, s.attachments);
      // 4. Above a random placement in the goal region, the cube's yaw kept within ±0.5 rad.
      const PlacementRegion& goal = scene.surfaces[1].regions[0];
      const Iso3 T_surface_cube =
          testing::resting_pose(scene, 0, 0, rng.uniform(goal.min.x() + 0.02, goal.max.x() - 0.02),
                                rng.uniform(goal.min.y() + 0.02, goal.max.y() - 0.02), 0.0);
      const Iso3 T_world_cube = object_pose(scene, data, s.attachments[0], s.time);
      const double yaw =
          std::atan2(T_world_cube.linear()(1, 0), T_world_cube.linear()(0, 0)) + rng.uniform(-0.5, 0.5);
      Iso3 T_world_goal = surface_pose(scene, 1, s.time) * T_surface_cube;
      T_world_goal.linear() = AngleAxis(yaw, Vec3::UnitZ()).toRotationMatrix();
      const Iso3 T_world_above = Eigen::Translation3d(0, 0, kAbovePlace) * T_world_goal;
      const std::optional<VecX> above =
          lifted
              ? reach(graph, ik, *lifted, T_world_above * s.attachments[0].relative.inverse(), s.attachments)
              : std::nullopt;
      if (!lifted || !above) {
        ++no_ik;
        continue;
      }
      run.reached =
          run_controller(graph, ControllerSpec::joint_target(kGrasped, controllable_part(graph, *lifted)), s,
                         run, "lift") &&
          run_controller(graph, ControllerSpec::joint_target(kGrasped, controllable_part(graph, *above)), s,
                         run, "pre-place") &&
          run_controller(graph, ControllerSpec::mode_change(kGrasped, kGoal), s, run, "place");
      if (run.reached) {
        EXPECT_EQ(graph.find_mode(s.attachments), graph.mode_index(kGoal));
        // On the table, in the region.
        const Iso3 T_surface_placed = s.attachments[0].relative;
        EXPECT_NEAR(T_surface_placed.translation().z(), 0.025, 2e-3);
        EXPECT_GE(T_surface_placed.translation().x(), goal.min.x() - 2e-3);
        EXPECT_LE(T_surface_placed.translation().x(), goal.max.x() + 2e-3);
      }
    }
    tally.add(run);
  }
  tally.print("regrasp controller sequence from random starts");
  std::printf("  (%d draws without a collision-free IK solution skipped)\n", no_ik);
  tally.check_safety();
  EXPECT_GE(tally.runs, count * 3 / 4);
  EXPECT_GE(tally.reached, kSequenceFloor * tally.runs);
}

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

TEST(GraspPlace, DirectGraspFromRandomStartsIsMeasured) {
  // The grasp controller alone from the random starts of the first test:
  // its straight approach in the rows' space rarely fits the fingers around
  // the cube (1 mm each side), so these mostly end stuck, never unsafe.
  const Scene& scene = shipped_scene(kScene);
  const ConstraintGraph& graph = shipped_graph(kScene);
  const int from = graph.mode_index(kPlaced), to = graph.mode_index(kGrasped);
  Rng rng(testing::test_seed(1));
  const int count = testing::test_count(20) / 2;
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
