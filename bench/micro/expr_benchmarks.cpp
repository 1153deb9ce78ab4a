// Constraint expressions (src/foliate/expr): one control cycle's rows of the
// 14-axis dual-arm robot (tests/data/scenes/expr_dual_arm.yaml): joint
// position and velocity limits of both arms (28 rows), collision avoidance
// (self, obstacles, objects: margin 0.01 m, activation 0.1 m, rows for the
// near pairs only) and a grasp of the can by the left hand (5-DOF family:
// 5 position rows and 6 velocity rows). States: a pool of configurations
// around the `home` pose (±0.3 rad), velocities in ±0.5 rad/s, the cube and
// the can resting, t advancing at 200 Hz. Figures: docs/constraints.md.
//
//   BM_expr_dual_arm_cycle        kinematic state + every row (the cycle)
//   BM_expr_dual_arm_kinematics   compute_kinematic_state only
//   BM_expr_dual_arm_distances    the collision rows, state given
//   BM_expr_dual_arm_other_rows   limits and grasp rows, state given
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "foliate/core/random.hpp"
#include "foliate/expr/constraint_set.hpp"
#include "foliate/expr/contact_constraints.hpp"
#include "foliate/expr/distance_constraints.hpp"
#include "foliate/expr/joint_constraints.hpp"
#include "foliate/scene/collision_checker.hpp"
#include "foliate/scene/scene_loader.hpp"

namespace {

using namespace foliate;

constexpr int kPoolSize = 256;

struct DualArmRows {
  DualArmRows()
      : scene(load_scene(std::string(FOLIATE_SOURCE_DIR) + "/tests/data/scenes/expr_dual_arm.yaml")),
        graph(scene),
        checker(scene),
        mode(scene.find_task("resting")->start.attachments),
        coordinates(actuated_coordinates(scene.model)) {
    CollisionAvoidanceSettings settings;
    settings.margin = 0.01;
    settings.activation = 0.1;
    limits = {joint_position_limits(graph, coordinates), joint_velocity_limits(graph, coordinates)};
    collision = collision_avoidance(graph, checker, settings);
    grasp = grasp_constraint(graph, "left_hand", "can", "side");
    const VecX home = scene.named_configurations.at("home");
    Rng rng(42);
    for (int i = 0; i < kPoolSize; ++i) {
      VecX q = home, dq(home.size());
      for (Eigen::Index k = 0; k < q.size(); ++k) {
        q[k] += rng.uniform(-0.3, 0.3);
        dq[k] = rng.uniform(-0.5, 0.5);
      }
      q = q.cwiseMax(scene.model.lower_limits()).cwiseMin(scene.model.upper_limits());
      qs.push_back(q);
      dqs.push_back(dq);
      ts.push_back(0.005 * i);  // 200 Hz
    }
  }
  Scene scene;
  ExpressionGraph graph;
  CollisionChecker checker;
  std::vector<Attachment> mode;
  std::vector<int> coordinates;
  std::vector<Constraint> limits;
  Constraint collision{"collision", graph};
  Constraint grasp{"grasp", graph};
  std::vector<VecX> qs, dqs;
  std::vector<double> ts;
};

DualArmRows& rows() {
  static DualArmRows r;
  return r;
}

void report(benchmark::State& state, long rows_total, long distance_rows, long pairs, long narrow) {
  const double n = static_cast<double>(state.iterations());
  state.counters["rows"] = static_cast<double>(rows_total) / n;
  state.counters["distance_rows"] = static_cast<double>(distance_rows) / n;
  state.counters["pairs"] = static_cast<double>(pairs) / n;
  state.counters["narrow_phase"] = static_cast<double>(narrow) / n;
}

void BM_expr_dual_arm_cycle(benchmark::State& state) {
  DualArmRows& r = rows();
  std::vector<Constraint> all = r.limits;
  all.push_back(r.collision);
  all.push_back(r.grasp);
  const ConstraintSet set(r.graph, all, r.coordinates, r.mode);
  ConstraintData data(set);
  long total = 0, dist = 0, pairs = 0, narrow = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    evaluate(set, r.qs[k], r.dqs[k], r.ts[k], r.mode, data);
    benchmark::DoNotOptimize(data.rows.bias.data());
    total += data.rows.count;
    dist += data.rows.distance_rows;
    pairs += data.rows.distance_pairs;
    narrow += data.rows.distance_narrow;
    k = (k + 1) % r.qs.size();
  }
  report(state, total, dist, pairs, narrow);
  state.counters["max_rows"] = set.max_rows();
}
BENCHMARK(BM_expr_dual_arm_cycle);

void BM_expr_dual_arm_kinematics(benchmark::State& state) {
  DualArmRows& r = rows();
  KinematicState ks(r.scene);
  std::size_t k = 0;
  for (auto _ : state) {
    compute_kinematic_state(r.scene, r.qs[k], r.dqs[k], r.ts[k], r.mode, ks);
    benchmark::DoNotOptimize(ks.link_bias_acceleration.data());
    k = (k + 1) % r.qs.size();
  }
}
BENCHMARK(BM_expr_dual_arm_kinematics);

// Evaluation of one set for precomputed kinematic states.
void run_set(benchmark::State& state, const ConstraintSet& set) {
  DualArmRows& r = rows();
  std::vector<KinematicState> states;
  for (std::size_t i = 0; i < r.qs.size(); ++i) {
    states.emplace_back(r.scene);
    compute_kinematic_state(r.scene, r.qs[i], r.dqs[i], r.ts[i], r.mode, states.back());
  }
  ConstraintData data(set);
  long total = 0, dist = 0, pairs = 0, narrow = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    evaluate(set, states[k], data);
    benchmark::DoNotOptimize(data.rows.bias.data());
    total += data.rows.count;
    dist += data.rows.distance_rows;
    pairs += data.rows.distance_pairs;
    narrow += data.rows.distance_narrow;
    k = (k + 1) % states.size();
  }
  report(state, total, dist, pairs, narrow);
}

void BM_expr_dual_arm_distances(benchmark::State& state) {
  DualArmRows& r = rows();
  run_set(state, ConstraintSet(r.graph, {r.collision}, r.coordinates, r.mode));
}
BENCHMARK(BM_expr_dual_arm_distances);

void BM_expr_dual_arm_other_rows(benchmark::State& state) {
  DualArmRows& r = rows();
  std::vector<Constraint> c = r.limits;
  c.push_back(r.grasp);
  run_set(state, ConstraintSet(r.graph, c, r.coordinates, r.mode));
}
BENCHMARK(BM_expr_dual_arm_other_rows);

}  // namespace
