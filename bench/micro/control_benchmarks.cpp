// Controller synthesis (src/foliate/control): the control cycle of the
// dual-arm robot in scenes/ch4-4.yaml (both walls, 0.2 m opening) and the
// simulation of a joint-target controller. Figures: docs/controllers.md.
//
// The graph is generated with the distance rows' activation distance at
// 0.3 m (the controllers' safety needs it, docs/controllers.md).
// The cycle: the mode-change controller that grasps the cube from its start
// (cube@right_table/bottom → cube@right_hand/top, the quarter turn nearest
// the start), run for 3 s at 200 Hz from the task's start state with the
// arms' velocities; the benchmarks replay those 600 states in order, so the
// QP is warm-started from the previous cycle as in execution.
//   BM_control_cycle_ch4_4             step(): kinematic state, every row of
//                                      the mode (joint position and velocity
//                                      limits of 14 axes, collision avoidance
//                                      with culling, the grasp's 12 rows), QP
//                                      build and warm solve (the issue's
//                                      target: median <= 50 us)
//   BM_control_cycle_ch4_4_activation_0_1  the same with activation 0.1 m
//   BM_control_cycle_ch4_4_kinematics  its split: compute_kinematic_state
//   BM_control_cycle_ch4_4_distances   ... the collision rows (state given)
//   BM_control_cycle_ch4_4_other_rows  ... the limit and grasp rows (state given)
//   BM_control_cycle_ch4_4_qp          ... the QP solve of each cycle's problem, warm
//   BM_controller_build_ch4_4          Controller + ControllerData from the spec
// and
//   BM_simulate_joint_target_10s_40hz  simulate() of a joint target that the
//                                      lower wall blocks (the right arm to
//                                      the mirror image of the left arm's
//                                      home across the wall): the whole 10 s
//                                      at 40 Hz, 400 cycles (target <= 25 ms)
//   BM_simulate_joint_target_reached_40hz  a reachable target (both arms
//                                      0.5 rad from home), until reached
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "foliate/control/nearest_alternative.hpp"
#include "foliate/control/simulation.hpp"
#include "foliate/expr/constraint_set.hpp"
#include "foliate/graph/constraint_graph.hpp"
#include "foliate/scene/scene_loader.hpp"

namespace {

using namespace foliate;

constexpr double kRecordRate = 200.0;   // [Hz] execution rate
constexpr double kRecordSeconds = 3.0;  // [s] of the grasp controller replayed

// The graph with the distance rows' activation distance [m].
PickPlaceGraphSettings graph_settings(double activation) {
  PickPlaceGraphSettings settings;
  settings.collision.activation = activation;
  return settings;
}

struct Ch4Cycle {
  explicit Ch4Cycle(double activation)
      : scene(load_scene(std::string(FOLIATE_SOURCE_DIR) + "/scenes/ch4-4.yaml")),
        graph(build_pick_place_graph(scene, graph_settings(activation))),
        start(scene.find_task("ch4-4")->start),
        from(graph.find_mode(start.attachments)),
        to(graph.mode_index("cube@right_hand/top")),
        grasp(graph, ControllerSpec::mode_change(graph.mode(from).name, graph.mode(to).name,
                                                 nearest_alternative(graph, from, to, start))) {
    const SimulationResult run = simulate(grasp, start, kRecordRate, kRecordSeconds, true);
    for (std::size_t k = 0; k < run.trajectory.times.size(); ++k) {
      if (run.trajectory.modes[k] != from) break;
      WorldState s = start;
      s.time = run.trajectory.times[k];
      s.q = run.trajectory.q[k];
      s.dq = run.trajectory.dq[k];
      states.push_back(std::move(s));
    }
    // Row sets of the split, with the controller's constraints.
    std::vector<Constraint> limits, collision;
    for (const Constraint& c : grasp.safety_rows().constraints()) {
      (c.distance_rows() ? collision : limits).push_back(c);
    }
    for (const Constraint& c : grasp.target_rows()->constraints()) limits.push_back(c);
    distance_set = std::make_unique<ConstraintSet>(graph.expressions(), collision, graph.controllable(),
                                                   start.attachments);
    other_set =
        std::make_unique<ConstraintSet>(graph.expressions(), limits, graph.controllable(), start.attachments);
  }
  Scene scene;
  ConstraintGraph graph;
  WorldState start;
  int from, to;
  Controller grasp;
  std::vector<WorldState> states;
  std::unique_ptr<ConstraintSet> distance_set, other_set;
};

// Activation 0.3 m: what the controllers need at the arms' speeds
// (docs/controllers.md, "Distance rows"); 0.1 m, the expression default,
// for comparison.
constexpr double kActivation = 0.3;
constexpr double kDefaultActivation = 0.1;

Ch4Cycle& ch4(double activation = kActivation) {
  static std::map<double, std::unique_ptr<Ch4Cycle>> cache;
  auto& slot = cache[activation];
  if (!slot) slot = std::make_unique<Ch4Cycle>(activation);
  return *slot;
}

void run_cycle(benchmark::State& state, Ch4Cycle& c) {
  ControllerData data(c.grasp);
  long rows = 0, distance_rows = 0, iterations = 0, fallbacks = 0, running = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    data.restart();  // the time-out clock only: the QP stays warm
    const ControlCycle& cycle = step(c.grasp, c.states[k], data);
    benchmark::DoNotOptimize(cycle.u.data());
    rows += cycle.safety_rows + cycle.target_rows;
    distance_rows += data.safety.rows.distance_rows;
    iterations += cycle.qp_iterations;
    fallbacks += cycle.fallback ? 1 : 0;
    running += cycle.status == ControlStatus::kRunning ? 1 : 0;
    k = (k + 1) % c.states.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["rows"] = static_cast<double>(rows) / n;
  state.counters["distance_rows"] = static_cast<double>(distance_rows) / n;
  state.counters["qp_iterations"] = static_cast<double>(iterations) / n;
  state.counters["fallbacks"] = static_cast<double>(fallbacks) / n;
  state.counters["running"] = static_cast<double>(running) / n;
  state.counters["qp_rows"] = data.qp.rows();
  state.counters["qp_variables"] = data.qp.variables();
  state.counters["states"] = static_cast<double>(c.states.size());
}

void BM_control_cycle_ch4_4(benchmark::State& state) { run_cycle(state, ch4()); }
BENCHMARK(BM_control_cycle_ch4_4);

void BM_control_cycle_ch4_4_activation_0_1(benchmark::State& state) {
  run_cycle(state, ch4(kDefaultActivation));
}
BENCHMARK(BM_control_cycle_ch4_4_activation_0_1);

// Building a controller from its spec (rows compiled) and its workspace:
// what a planner pays per controller it tries.
void BM_controller_build_ch4_4(benchmark::State& state) {
  Ch4Cycle& c = ch4();
  const ControllerSpec spec = c.grasp.spec();
  for (auto _ : state) {
    const Controller controller(c.graph, spec);
    ControllerData data(controller);
    benchmark::DoNotOptimize(data.qp.A.data());
  }
}
BENCHMARK(BM_controller_build_ch4_4)->Unit(benchmark::kMicrosecond);

void BM_control_cycle_ch4_4_kinematics(benchmark::State& state) {
  Ch4Cycle& c = ch4();
  KinematicState ks(c.scene);
  std::size_t k = 0;
  for (auto _ : state) {
    const WorldState& s = c.states[k];
    compute_kinematic_state(c.scene, s.q, s.dq, s.time, s.attachments, ks);
    benchmark::DoNotOptimize(ks.link_bias_acceleration.data());
    k = (k + 1) % c.states.size();
  }
}
BENCHMARK(BM_control_cycle_ch4_4_kinematics);

// One row set evaluated for precomputed kinematic states.
void run_set(benchmark::State& state, const ConstraintSet& set) {
  Ch4Cycle& c = ch4();
  std::vector<KinematicState> states;
  for (const WorldState& s : c.states) {
    states.emplace_back(c.scene);
    compute_kinematic_state(c.scene, s.q, s.dq, s.time, s.attachments, states.back());
  }
  ConstraintData data(set);
  long rows = 0, narrow = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    evaluate(set, states[k], data);
    benchmark::DoNotOptimize(data.rows.bias.data());
    rows += data.rows.count;
    narrow += data.rows.distance_narrow;
    k = (k + 1) % states.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["rows"] = static_cast<double>(rows) / n;
  state.counters["narrow_phase"] = static_cast<double>(narrow) / n;
}

void BM_control_cycle_ch4_4_distances(benchmark::State& state) { run_set(state, *ch4().distance_set); }
BENCHMARK(BM_control_cycle_ch4_4_distances);

void BM_control_cycle_ch4_4_other_rows(benchmark::State& state) { run_set(state, *ch4().other_set); }
BENCHMARK(BM_control_cycle_ch4_4_other_rows);

void BM_control_cycle_ch4_4_qp(benchmark::State& state) {
  Ch4Cycle& c = ch4();
  // Each cycle's QP as step() builds it (rows in the same slots).
  ControllerData data(c.grasp);
  std::vector<QpProblem> problems;
  for (const WorldState& s : c.states) {
    data.restart();
    step(c.grasp, s, data);
    problems.push_back(data.qp);
  }
  DenseQpSolver solver;
  QpResult result;
  long iterations = 0;
  std::size_t k = 0;
  bool factored = false;
  for (auto _ : state) {
    solver.solve(problems[k], result, {.warm_start = true, .hessian_unchanged = factored});
    factored = true;
    benchmark::DoNotOptimize(result.x.data());
    iterations += result.iterations;
    k = (k + 1) % problems.size();
  }
  state.counters["qp_iterations"] = static_cast<double>(iterations) / static_cast<double>(state.iterations());
  state.counters["qp_rows"] = problems.front().rows();
  state.counters["qp_variables"] = problems.front().variables();
}
BENCHMARK(BM_control_cycle_ch4_4_qp);

// Joint targets in the start mode of ch4-4.
void run_joint_target(benchmark::State& state, const VecX& target) {
  Ch4Cycle& c = ch4();
  const Controller controller(c.graph, ControllerSpec::joint_target(c.graph.mode(c.from).name, target));
  ControllerData data(controller);
  long cycles = 0, reached = 0, fallbacks = 0;
  for (auto _ : state) {
    const SimulationResult r = simulate(controller, data, c.start, {40.0, 10.0, false});
    benchmark::DoNotOptimize(r.state.q.data());
    cycles += r.cycles;
    fallbacks += r.fallbacks;
    reached += r.status == ControlStatus::kReached ? 1 : 0;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["cycles"] = static_cast<double>(cycles) / n;
  state.counters["reached"] = static_cast<double>(reached) / n;
  state.counters["fallbacks"] = static_cast<double>(fallbacks) / n;
}

void BM_simulate_joint_target_10s_40hz(benchmark::State& state) {
  Ch4Cycle& c = ch4();
  // Right arm (q[7..13]) to the left arm's home turned across the wall:
  // joint 1 by -pi/2 from the left arm's pose (the arms face +x at y = +-0.4).
  VecX target = c.start.q;
  for (int i = 0; i < 7; ++i) target[7 + i] = c.start.q[i];
  target[7] = 1.5;
  run_joint_target(state, target);
}
BENCHMARK(BM_simulate_joint_target_10s_40hz)->Unit(benchmark::kMillisecond);

void BM_simulate_joint_target_reached_40hz(benchmark::State& state) {
  Ch4Cycle& c = ch4();
  VecX target = c.start.q;
  target[0] += 0.5;
  target[3] += 0.5;
  target[7] -= 0.5;
  target[10] += 0.5;
  run_joint_target(state, target);
}
BENCHMARK(BM_simulate_joint_target_reached_40hz)->Unit(benchmark::kMillisecond);

}  // namespace
