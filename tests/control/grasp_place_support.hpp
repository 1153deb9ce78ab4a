#pragma once
// Shared by the grasp-and-place tests: the controller sequence of seed
// Fig. 4.8 from random valid start states (grasp_place_test.cpp has the
// description), each controller simulated at 40 Hz with the 10 s time-out
// and every sample checked against the safety rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <optional>
#include <string>

#include "control_test_support.hpp"
#include "foliate/control/nearest_alternative.hpp"
#include "foliate/scene/scene_kinematics.hpp"

namespace foliate::testing {

constexpr const char* kScene = "regrasp.yaml";
constexpr const char* kPlaced = "cube@lower_table/bottom";
constexpr const char* kGrasped = "cube@hand/top";
constexpr const char* kGoal = "cube@upper_table/bottom";
constexpr int kTopFamily = 1;         // cube_faces: bottom, top, ...
constexpr double kPreGrasp = 0.1;     // [m] back along the approach axis
constexpr double kLift = 0.15;        // [m] up after the grasp
constexpr double kAbovePlace = 0.05;  // [m] above the placement before placing

struct Attempt {
  bool reached = false;
  std::string failed_at;  // the controller that got stuck
  long fallbacks = 0;
  double worst_limit = 0.0, worst_velocity = 0.0, min_distance = 1e9;
};

// Simulates one controller from `state` (advanced in place on success) and
// checks every sample.
inline bool run_controller(const ConstraintGraph& graph, const ControllerSpec& spec, WorldState& state,
                           Attempt& run, const std::string& label) {
  const Controller controller(graph, spec);
  const SimulationResult r = simulate(controller, state, 40.0, 10.0, true);
  const SafetyReport s =
      check_trajectory(graph, r.trajectory, controller.mode(), state.attachments, r.state.attachments);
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
inline std::optional<VecX> reach(const ConstraintGraph& graph, const ArmIk& ik, const VecX& q,
                                 const Iso3& T_world_grasp, const std::vector<Attachment>& attachments) {
  const CollisionWorkspacePtr ws = graph.checker().make_workspace();
  for (const VecX& candidate : ik.solutions(q, T_world_grasp)) {
    if (graph.checker().is_valid(candidate, attachments, 0.0, *ws)) return candidate;
  }
  return std::nullopt;
}

inline VecX controllable_part(const ConstraintGraph& graph, const VecX& q) {
  VecX out(static_cast<Eigen::Index>(graph.controllable().size()));
  for (std::size_t j = 0; j < graph.controllable().size(); ++j)
    out[static_cast<Eigen::Index>(j)] = q[graph.controllable()[j]];
  return out;
}

// A random valid start: the cube anywhere in the start region (the first
// region of surface `surface`) at any yaw, the arms collision free anywhere
// within their limits, at rest.
inline WorldState random_start(const Scene& scene, const ConstraintGraph& graph, Rng& rng,
                               const char* task = "ch3-1", int surface = 0) {
  WorldState s = scene.find_task(task)->start;
  const PlacementRegion& region = scene.surfaces[static_cast<std::size_t>(surface)].regions[0];
  s.attachments[0].relative = resting_pose(scene, 0, 0, rng.uniform(region.min.x(), region.max.x()),
                                           rng.uniform(region.min.y(), region.max.y()),
                                           rng.uniform(-std::numbers::pi, std::numbers::pi));
  const VecX lo = scene.model.lower_limits(), hi = scene.model.upper_limits();
  const std::optional<VecX> q = valid_configuration(scene, graph.checker(), s.attachments, [&] {
    VecX r(lo.size());
    for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = rng.uniform(lo[i], hi[i]);
    return r;
  });
  EXPECT_TRUE(q.has_value());
  if (q) s.q = *q;
  return s;
}

// T_world_grasp of the top grasp at quarter turn `alternative` of the cube as it rests.
inline Iso3 top_grasp(const Scene& scene, const WorldState& s, int alternative) {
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

// Where a grasp-and-place sequence runs: the scene, its task, the surfaces
// the cube starts on and goes to, the gripper, the three modes.
struct Sequence {
  const char* scene;
  const char* task;
  int start_surface, goal_surface, gripper;
  const char* placed;
  const char* grasped;
  const char* goal;
};

inline Tally run_sequences(const Sequence& setup, int count, std::uint64_t seed) {
  const Scene& scene = shipped_scene(setup.scene);
  const ConstraintGraph& graph = shipped_graph(setup.scene);
  const int from = graph.mode_index(setup.placed), to = graph.mode_index(setup.grasped);
  const ArmIk ik(scene, setup.gripper);
  Rng rng(seed);
  Tally tally;
  int no_ik = 0;
  // Starts (and goals) the gripper cannot reach by IK are drawn again.
  for (int draw = 0; tally.runs < count && draw < 5 * count; ++draw) {
    WorldState s = random_start(scene, graph, rng, setup.task, setup.start_surface);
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
        run_controller(graph, ControllerSpec::joint_target(setup.placed, controllable_part(graph, *pre)), s,
                       run, "pre-grasp") &&
        run_controller(graph, ControllerSpec::mode_change(setup.placed, setup.grasped, alternative), s, run,
                       "grasp");
    if (run.reached) {
      EXPECT_EQ(nearest_alternative(graph, from, to, s), alternative);
      // 3. Lift.
      RobotData data(scene.model);
      compute_kinematics(scene.model, s.q, data);
      const Iso3 T_world_grasp = gripper_pose(scene, data, setup.gripper);
      const std::optional<VecX> lifted =
          reach(graph, ik, s.q, Eigen::Translation3d(0, 0, kLift) * T_world_grasp, s.attachments);
      // 4. Above a random placement in the goal region (one the gripper
      // reaches), the cube's yaw kept within ±0.5 rad.
      const PlacementRegion& goal = scene.surfaces[static_cast<std::size_t>(setup.goal_surface)].regions[0];
      const Iso3 T_world_cube = object_pose(scene, data, s.attachments[0], s.time);
      std::optional<VecX> above;
      for (int attempt = 0; attempt < 20 && lifted && !above; ++attempt) {
        const Iso3 T_surface_cube =
            resting_pose(scene, 0, 0, rng.uniform(goal.min.x() + 0.02, goal.max.x() - 0.02),
                         rng.uniform(goal.min.y() + 0.02, goal.max.y() - 0.02), 0.0);
        const double yaw =
            std::atan2(T_world_cube.linear()(1, 0), T_world_cube.linear()(0, 0)) + rng.uniform(-0.5, 0.5);
        Iso3 T_world_goal = surface_pose(scene, setup.goal_surface, s.time) * T_surface_cube;
        T_world_goal.linear() = AngleAxis(yaw, Vec3::UnitZ()).toRotationMatrix();
        const Iso3 T_world_above = Eigen::Translation3d(0, 0, kAbovePlace) * T_world_goal;
        above = reach(graph, ik, *lifted, T_world_above * s.attachments[0].relative.inverse(), s.attachments);
      }
      if (!lifted || !above) {
        ++no_ik;
        continue;
      }
      run.reached =
          run_controller(graph,
                         ControllerSpec::joint_target(setup.grasped, controllable_part(graph, *lifted)), s,
                         run, "lift") &&
          run_controller(graph, ControllerSpec::joint_target(setup.grasped, controllable_part(graph, *above)),
                         s, run, "pre-place") &&
          run_controller(graph, ControllerSpec::mode_change(setup.grasped, setup.goal), s, run, "place");
      if (run.reached) {
        EXPECT_EQ(graph.find_mode(s.attachments), graph.mode_index(setup.goal));
        // On the table, in the region.
        const Iso3 T_surface_placed = s.attachments[0].relative;
        EXPECT_NEAR(T_surface_placed.translation().z(), 0.025, 2e-3);
        EXPECT_GE(T_surface_placed.translation().x(), goal.min.x() - 2e-3);
        EXPECT_LE(T_surface_placed.translation().x(), goal.max.x() + 2e-3);
      }
    }
    tally.add(run);
  }
  tally.print((std::string(setup.scene) + " controller sequence from random starts").c_str());
  std::printf("  (%d draws without a collision-free IK solution skipped)\n", no_ik);
  tally.check_safety();
  EXPECT_EQ(tally.runs, count);
  return tally;
}

}  // namespace foliate::testing
