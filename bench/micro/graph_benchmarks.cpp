// The dynamic constraint graph (src/foliate/graph) on scenes/ch4-2.yaml
// (dual arm, two tables, the cube; 24 modes). Figures:
// docs/constraint-graph.md.
//
//   BM_graph_build_ch4_2   build_pick_place_graph: expression graph,
//                          collision checker, shared constraints, 24 modes,
//                          their constraints and neighbours [ms]
//   BM_graph_pick_rows_ch4_2
//                          the rows of a mode change from the start mode
//                          (cube on the right table) to the right hand's
//                          grasp from the top, alternative 0 deg: the shared
//                          constraints (limits, velocity limits, collision
//                          avoidance with margin 0.01 m, activation 0.1 m)
//                          and the grasp's entering rows, one ConstraintSet,
//                          kinematic state included, at random valid states
//                          [us]
//   BM_graph_hold_rows_ch4_2
//                          the same for a controller within the grasped mode
//                          (cube in the right hand): shared + holding rows
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "foliate/core/random.hpp"
#include "foliate/expr/constraint_set.hpp"
#include "foliate/graph/constraint_graph.hpp"
#include "foliate/scene/scene_loader.hpp"

namespace {

using namespace foliate;

constexpr int kPoolSize = 256;

const Scene& ch4_2() {
  static const Scene scene = load_scene(std::string(FOLIATE_SOURCE_DIR) + "/scenes/ch4-2.yaml");
  return scene;
}

PickPlaceGraphSettings settings() {
  PickPlaceGraphSettings s;
  s.collision.margin = 0.01;
  s.collision.activation = 0.1;
  return s;
}

void BM_graph_build_ch4_2(benchmark::State& state) {
  const Scene& scene = ch4_2();
  std::size_t modes = 0, constraints = 0;
  for (auto _ : state) {
    const ConstraintGraph graph = build_pick_place_graph(scene, settings());
    modes = graph.modes().size();
    constraints = graph.constraints().size();
    benchmark::DoNotOptimize(modes);
  }
  state.counters["modes"] = static_cast<double>(modes);
  state.counters["constraints"] = static_cast<double>(constraints);
}
BENCHMARK(BM_graph_build_ch4_2)->Unit(benchmark::kMillisecond);

// A pool of valid states: collision free and within limits, around the
// `home` pose (±0.3 rad), velocities within ±0.5 rad/s, t at 200 Hz.
struct StatePool {
  StatePool(const ConstraintGraph& graph, const std::vector<Attachment>& attachments) {
    const Scene& scene = graph.scene();
    const VecX home = scene.named_configurations.at("home");
    const CollisionWorkspacePtr ws = graph.checker().make_workspace();
    Rng rng(7);
    while (static_cast<int>(qs.size()) < kPoolSize) {
      VecX q = home, dq(home.size());
      for (Eigen::Index k = 0; k < q.size(); ++k) {
        q[k] += rng.uniform(-0.3, 0.3);
        dq[k] = rng.uniform(-0.5, 0.5);
      }
      if (!graph.checker().within_limits(q) || !graph.checker().is_valid(q, attachments, 0.0, *ws)) continue;
      ts.push_back(0.005 * static_cast<double>(qs.size()));
      qs.push_back(q);
      dqs.push_back(dq);
    }
  }
  std::vector<VecX> qs, dqs;
  std::vector<double> ts;
};

void run_rows(benchmark::State& state, const ConstraintGraph& graph, const std::vector<int>& constraints,
              const std::vector<Attachment>& attachments) {
  std::vector<Constraint> list;
  for (int c : graph.shared()) list.push_back(graph.constraint(c));
  for (int c : constraints) list.push_back(graph.constraint(c));
  const ConstraintSet set(graph.expressions(), std::move(list), graph.controllable(), attachments);
  ConstraintData data(set);
  const StatePool pool(graph, attachments);
  std::size_t i = 0;
  long rows = 0;
  for (auto _ : state) {
    evaluate(set, pool.qs[i], pool.dqs[i], pool.ts[i], attachments, data);
    rows += data.rows.count;
    benchmark::DoNotOptimize(data.rows.value.data());
    i = (i + 1) % pool.qs.size();
  }
  state.counters["rows"] = static_cast<double>(rows) / static_cast<double>(state.iterations());
  state.counters["fixed_rows"] = set.fixed_rows();
}

const ConstraintGraph& ch4_2_graph() {
  static const ConstraintGraph graph = build_pick_place_graph(ch4_2(), settings());
  return graph;
}

void BM_graph_pick_rows_ch4_2(benchmark::State& state) {
  const ConstraintGraph& graph = ch4_2_graph();
  const std::vector<Attachment>& start = ch4_2().find_task("ch4-2")->start.attachments;
  const int from = graph.find_mode(start);
  const int to = graph.mode_index("cube@right_hand/top");
  run_rows(state, graph, graph.entering(from, to, 2), start);
}
BENCHMARK(BM_graph_pick_rows_ch4_2)->Unit(benchmark::kMicrosecond);

void BM_graph_hold_rows_ch4_2(benchmark::State& state) {
  const ConstraintGraph& graph = ch4_2_graph();
  const Scene& scene = ch4_2();
  const int mode = graph.mode_index("cube@right_hand/top");
  std::vector<Attachment> held = graph.mode(mode).attachments;
  const GraspFamily& family = scene.objects[0].grasps[static_cast<std::size_t>(held[0].feature)];
  held[0].relative = family.grasp_at(0.0).inverse();  // T_graspframe_object
  run_rows(state, graph, graph.holding(mode), held);
}
BENCHMARK(BM_graph_hold_rows_ch4_2)->Unit(benchmark::kMicrosecond);

}  // namespace
