// The controllers' guarantee (seed 4.2.1: the current mode's constraints
// are never violated): joint-target controllers from random valid start
// states to random targets, and grasp controllers from random valid start
// states, on the single arm of scenes/regrasp.yaml and the dual arm of
// scenes/ch4-4.yaml, simulated at the planning rate (40 Hz) and the
// execution rate (200 Hz), with the distance rows' activation distance the
// tests use (control_test_support.hpp). Every sample is checked: joint
// position and velocity limits, every distance row (all pairs nearer than
// the activation distance) against its margin. Infeasible QPs (the
// fallback) are counted and allowed. Counts and seed: FOLIATE_TEST_COUNT,
// FOLIATE_TEST_SEED.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "control_test_support.hpp"
#include "foliate/control/nearest_alternative.hpp"

namespace foliate {
namespace {

using testing::shipped_graph;
using testing::shipped_scene;

using testing::kDistanceTolerance;
using testing::kLimitTolerance;

struct Summary {
  int runs = 0, reached = 0, stuck = 0;
  long fallbacks = 0;
  double worst_limit = 0.0, worst_velocity = 0.0, min_distance = 1e9;
  void add(const SimulationResult& r, const testing::SafetyReport& s) {
    ++runs;
    reached += r.status == ControlStatus::kReached ? 1 : 0;
    stuck += r.status == ControlStatus::kStuck ? 1 : 0;
    fallbacks += r.fallbacks;
    worst_limit = std::max(worst_limit, s.worst_limit);
    worst_velocity = std::max(worst_velocity, s.worst_velocity);
    min_distance = std::min(min_distance, s.min_distance);
  }
  void print(const std::string& what) const {
    std::printf(
        "%s: %d runs, %d reached, %d stuck, %ld fallback cycles, worst limit %.3g, worst velocity %.3g, "
        "min distance %.3g m\n",
        what.c_str(), runs, reached, stuck, fallbacks, worst_limit, worst_velocity, min_distance);
  }
};

// A random configuration within the limits, collision free with the
// task's start attachments.
VecX random_valid(const Scene& scene, const CollisionChecker& checker,
                  const std::vector<Attachment>& attachments, Rng& rng) {
  const VecX lo = scene.model.lower_limits(), hi = scene.model.upper_limits();
  const std::optional<VecX> q = testing::valid_configuration(scene, checker, attachments, [&] {
    VecX r(lo.size());
    for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = rng.uniform(lo[i], hi[i]);
    return r;
  });
  EXPECT_TRUE(q.has_value());
  return q.value_or(VecX(scene.model.neutral_configuration()));
}

void check(const Summary& s) {
  EXPECT_LE(s.worst_limit, kLimitTolerance);
  EXPECT_LE(s.worst_velocity, kLimitTolerance);
  EXPECT_GE(s.min_distance, -kDistanceTolerance);
}

void joint_targets(const std::string& scene_file, double rate_hz, int count, std::uint64_t seed) {
  const Scene& scene = shipped_scene(scene_file);
  const ConstraintGraph& graph = shipped_graph(scene_file);
  const WorldState task_start = scene.tasks.front().start;
  const int mode = graph.find_mode(task_start.attachments);
  ASSERT_GE(mode, 0);
  Rng rng(seed);
  Summary summary;
  for (int run = 0; run < count; ++run) {
    WorldState start = task_start;
    start.q = random_valid(scene, graph.checker(), start.attachments, rng);
    const VecX goal = random_valid(scene, graph.checker(), start.attachments, rng);
    VecX target(static_cast<Eigen::Index>(graph.controllable().size()));
    for (std::size_t j = 0; j < graph.controllable().size(); ++j) {
      target[static_cast<Eigen::Index>(j)] = goal[graph.controllable()[j]];
    }
    const Controller controller(graph, ControllerSpec::joint_target(graph.mode(mode).name, target));
    const SimulationResult r = simulate(controller, start, rate_hz, 10.0, true);
    ASSERT_NE(r.status, ControlStatus::kRunning);
    const testing::SafetyReport s =
        testing::check_trajectory(graph, r.trajectory, mode, start.attachments, r.state.attachments);
    summary.add(r, s);
    EXPECT_LE(s.worst_limit, kLimitTolerance) << "run " << run;
    EXPECT_GE(s.min_distance, -kDistanceTolerance)
        << "run " << run << ": " << s.closest << " fallbacks " << r.fallbacks;
  }
  summary.print(scene_file + " joint targets at " + std::to_string(static_cast<int>(rate_hz)) + " Hz");
  check(summary);
  EXPECT_GT(summary.reached, 0);
}

TEST(Safety, JointTargetsRegrasp40Hz) {
  joint_targets("regrasp.yaml", 40.0, testing::test_count(12), testing::test_seed(1));
}
TEST(Safety, JointTargetsRegrasp200Hz) {
  joint_targets("regrasp.yaml", 200.0, testing::test_count(4), testing::test_seed(2));
}
TEST(Safety, JointTargetsDualArm40Hz) {
  joint_targets("ch4-4.yaml", 40.0, testing::test_count(8), testing::test_seed(3));
}

// Mode changes from anywhere: most get stuck (the grasp needs the gripper
// near its approach axis, see grasp_place_test), none may violate a row.
void grasps(double rate_hz, int count, std::uint64_t seed) {
  const Scene& scene = shipped_scene("regrasp.yaml");
  const ConstraintGraph& graph = shipped_graph("regrasp.yaml");
  const int from = graph.mode_index("cube@lower_table/bottom"), to = graph.mode_index("cube@hand/top");
  Rng rng(seed);
  Summary summary;
  for (int run = 0; run < count; ++run) {
    WorldState start = scene.find_task("ch3-1")->start;
    start.attachments[0].relative = testing::resting_pose(
        scene, 0, 0, rng.uniform(-0.15, 0.15), rng.uniform(-0.28, -0.05), rng.uniform(-3.14, 3.14));
    start.q = random_valid(scene, graph.checker(), start.attachments, rng);
    const Controller grasp(graph, ControllerSpec::mode_change(graph.mode(from).name, graph.mode(to).name,
                                                              nearest_alternative(graph, from, to, start)));
    const SimulationResult r = simulate(grasp, start, rate_hz, 10.0, true);
    const testing::SafetyReport s =
        testing::check_trajectory(graph, r.trajectory, from, start.attachments, r.state.attachments);
    summary.add(r, s);
    EXPECT_LE(s.worst_limit, kLimitTolerance) << "run " << run;
    EXPECT_GE(s.min_distance, -kDistanceTolerance) << "run " << run << ": " << s.closest;
  }
  summary.print("regrasp grasps from random starts at " + std::to_string(static_cast<int>(rate_hz)) + " Hz");
  check(summary);
}

TEST(Safety, GraspsFromRandomStartsRegrasp40Hz) {
  grasps(40.0, testing::test_count(8), testing::test_seed(4));
}
TEST(Safety, GraspsFromRandomStartsRegrasp200Hz) {
  grasps(200.0, testing::test_count(3), testing::test_seed(5));
}

}  // namespace
}  // namespace foliate
