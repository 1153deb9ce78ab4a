#pragma once
// Shared by the executor tests: the shipped ch4-1 scene (Benchmark 1), the
// suite's pick-and-place controller sequence on it
// (bench/suites/data/ch4-1-pick-place.json), and one undisturbed run of it
// (built once per test executable).
#include <map>
#include <memory>
#include <string>

#include "foliate/exec/controller_sequence.hpp"
#include "foliate/exec/executor.hpp"
#include "foliate/plan/problem.hpp"
#include "foliate/scene/scene_loader.hpp"

namespace foliate::testing {

inline const std::string kSequencePath =
    std::string(FOLIATE_SOURCE_DIR) + "/bench/suites/data/ch4-1-pick-place.json";

inline const Scene& ch4_1() {
  static const Scene scene = load_scene(std::string(FOLIATE_SOURCE_DIR) + "/scenes/ch4-1.yaml");
  return scene;
}

inline const Problem& ch4_1_problem() {
  static const Problem problem = Problem::from_task(ch4_1(), "ch4-1");
  return problem;
}

inline const std::vector<ControllerSpec>& pick_place_sequence() {
  static const std::vector<ControllerSpec> sequence = read_controller_sequence(kSequencePath);
  return sequence;
}

inline ExecutionResult run_ch4_1(const Disturbances& disturbances, const ExecutorSettings& settings = {}) {
  const Executor executor(ch4_1(), pick_place_sequence(), disturbances, settings, kSequencePath);
  return executor.run(ch4_1_problem().start, ch4_1_problem().goal, "ch4-1");
}

/// The undisturbed run (logged every 5th cycle).
inline const ExecutionResult& nominal_run() {
  static const ExecutionResult result = run_ch4_1({});
  return result;
}

/// Index of the first controller of the sequence with this label.
inline int controller_index(const ExecutionStats& stats, const std::string& label) {
  for (const auto& c : stats.controllers) {
    if (c.label == label) return c.index;
  }
  return -1;
}

}  // namespace foliate::testing
