// The executor (src/foliate/exec, docs/execution.md) on ch4-1 with the
// suite's pick-and-place sequence (bench/suites/data/ch4-1-pick-place.json)
// and the example sphere of bench/suites/data/ch4-sphere-disturbances.yaml
// (across the cube while the left arm comes down to grasp it).
//   BM_executor_cycle_ch4_1_sphere  one 200 Hz cycle of the approach (the
//                                   joint target above the cube) while the
//                                   sphere passes (t = 1 ... 5 s): the
//                                   sphere's frame set from its path,
//                                   step() (kinematic state, every safety
//                                   row with the sphere's distance rows, the
//                                   target rows, QP) and the integration;
//                                   the recorded states of that run replayed
//                                   in order, so the QP is warm-started as
//                                   in execution
//   BM_executor_run_ch4_1_sphere    the whole run (about 5300 cycles, logged
//                                   and measured every 5th cycle): counter
//                                   us_per_cycle
// The joint-target simulation at 40 Hz (BM_simulate_joint_target_10s_40hz)
// is in control_benchmarks.cpp.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "foliate/exec/controller_sequence.hpp"
#include "foliate/exec/executor.hpp"
#include "foliate/scene/scene_loader.hpp"

namespace {

using namespace foliate;

const std::string kSource = FOLIATE_SOURCE_DIR;

struct SphereRun {
  SphereRun()
      : scene(load_scene(kSource + "/scenes/ch4-1.yaml")),
        problem(Problem::from_task(scene, "ch4-1")),
        sequence(read_controller_sequence(kSource + "/bench/suites/data/ch4-1-pick-place.json")),
        disturbances(load_disturbances(kSource + "/bench/suites/data/ch4-sphere-disturbances.yaml", scene)) {}
  Scene scene;
  Problem problem;
  std::vector<ControllerSpec> sequence;
  Disturbances disturbances;
};

const SphereRun& sphere_run() {
  static const SphereRun run;
  return run;
}

void BM_executor_cycle_ch4_1_sphere(benchmark::State& state) {
  const SphereRun& r = sphere_run();
  ExecutorSettings every_cycle;
  every_cycle.log_every = 1;
  const Executor executor(r.scene, r.sequence, r.disturbances, every_cycle);
  const ExecutionResult run = executor.run(r.problem.start, r.problem.goal, "ch4-1");
  // The approach, its segment and controller the first (the sphere holds
  // it up until it has passed).
  const Segment& approach = run.log.segments.at(0);
  std::vector<WorldState> states;
  for (const PlanSample& s : approach.samples) {
    if (s.t >= 1.0 && s.t < 5.0) states.push_back({s.t, s.q, s.dq, approach.attachments});
  }
  if (states.empty()) {
    state.SkipWithError("the approach does not overlap the sphere's pass");
    return;
  }
  const Controller& controller = executor.controllers().at(0);
  const MovingSphere& sphere = executor.disturbances().spheres.at(0);
  const int frame = executor.sphere_frames().at(0);
  const std::vector<int>& columns = executor.graph().controllable();
  const double dt = 1.0 / every_cycle.rate_hz;
  ControllerData data(controller);
  std::size_t k = 0;
  long rows = 0, cycles = 0;
  for (auto _ : state) {
    WorldState& x = states[k];
    Iso3 pose = Iso3::Identity();
    pose.translation() = sphere.position_at(x.time);
    set_moving_frame_motion(data.kinematics, frame, pose, sphere.velocity_at(x.time), Vec3::Zero(),
                            sphere.acceleration_at(x.time));
    const ControlCycle& cycle = step(controller, x, data);
    VecX q = x.q, dq = x.dq;
    for (std::size_t j = 0; j < columns.size(); ++j) {
      const double u = cycle.u[static_cast<Eigen::Index>(j)];
      q[columns[j]] += dq[columns[j]] * dt + 0.5 * u * dt * dt;
      dq[columns[j]] += u * dt;
    }
    benchmark::DoNotOptimize(q.data());
    rows += cycle.safety_rows;
    ++cycles;
    k = k + 1 == states.size() ? 0 : k + 1;
  }
  state.counters["states"] = static_cast<double>(states.size());
  state.counters["safety_rows"] = static_cast<double>(rows) / static_cast<double>(cycles);
}
BENCHMARK(BM_executor_cycle_ch4_1_sphere)->Unit(benchmark::kMicrosecond);

void BM_executor_run_ch4_1_sphere(benchmark::State& state) {
  const SphereRun& r = sphere_run();
  const Executor executor(r.scene, r.sequence, r.disturbances);
  long cycles = 0;
  for (auto _ : state) {
    const ExecutionResult run = executor.run(r.problem.start, r.problem.goal, "ch4-1");
    cycles += run.stats.cycles;
    benchmark::DoNotOptimize(run.stats.duration);
  }
  state.counters["us_per_cycle"] = benchmark::Counter(
      static_cast<double>(cycles) * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_executor_run_ch4_1_sphere)->Unit(benchmark::kMillisecond);

}  // namespace
