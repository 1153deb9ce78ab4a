#pragma once
// A benchmark suite: the data file (bench/suites/*.yaml) that describes one
// experiment of the seed — scene, tasks, planner configurations (with
// parameter sweeps), runs, budget, cost model, the seed's published values
// and how to report them. The format is docs/benchmarks.md.
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "foliate/plan/planner.hpp"
#include "foliate/plan/problem.hpp"

namespace foliate::bench {

/// One planner configuration after sweep expansion: a sweep entry with
/// values {1, 2, 3} for `n` gives three SuitePlanners of the same family.
struct SuitePlanner {
  std::string name;                          // unique in the suite, e.g. "rmr-star[n=5]"
  std::string family;                        // the entry's name before expansion, e.g. "rmr-star"
  std::string type;                          // registry name of the planner
  PlannerParams params;                      // all parameters, the sweep's included
  std::map<std::string, std::string> sweep;  // swept parameters and their values here (empty: none)
  int runs = 0;                              // runs per task [>= 1]
  double time_s = 0.0;                       // budget per run [s, > 0]
  std::vector<std::string> tasks;  // tasks this planner runs on (a subset of the suite's, in its order)
  int line = 0;                    // line of the entry in the suite file (errors)
};

/// A value the seed published, carried as data so the report shows it
/// beside ours.
struct PublishedValue {
  std::string task;
  std::string planner;  // a SuitePlanner name or family
  std::string metric;   // a record field: "cost", "cost_raw", "planning_time_s", "stats.query_time_s", ...
  std::optional<double> at_time_s;  // metric of the best solution at this planning time [s]
  std::optional<double> mean;
  std::optional<double> sem;           // standard error of the mean
  std::optional<double> success_rate;  // [0, 1]
  std::optional<int> runs;             // the seed's number of runs
  std::string source;                  // e.g. "Table 3.2"
  std::string note;                    // e.g. "with post-processing"
};

/// How `foliate report` presents the suite.
struct ReportSettings {
  std::vector<std::string> metrics{"cost", "planning_time_s", "first_solution_time_s"};  // mean [SEM] tables
  std::string reference_planner;  // box plots normalize cost to its mean (empty: first planner)
  std::string normalize_metric = "cost";
  std::vector<double> at_times_s;  // cost-at-time tables for anytime planners [s]
};

struct Suite {
  std::string name;
  std::string description;
  std::string path;        // the suite file as given
  std::string scene_path;  // resolved against the suite file's folder
  std::vector<std::string> tasks;
  std::map<std::string, int> task_lines;  // line of each task name in the suite file
  std::vector<SuitePlanner> planners;
  int runs = 10;                  // default runs per (task, planner) [>= 1]
  double time_s = 10.0;           // default budget per run [s, > 0]
  std::uint64_t seed = 1;         // base seed: run k of (task, planner) uses derive_seed(...)
  std::optional<CostModel> cost;  // overrides the tasks' cost model when present
  std::vector<PublishedValue> published;
  ReportSettings report;

  const SuitePlanner* find_planner(const std::string& name) const;
};

/// Loads and checks a suite file. Every planner type must be in `registry`
/// and every parameter set must be accepted by its factory. Throws
/// InputError(file, line, field, reason) for malformed YAML, unknown keys,
/// unknown planner types, bad parameters, negative or zero runs or budgets,
/// duplicate names, published values naming unknown tasks or planners.
Suite load_suite(const std::string& path, const PlannerRegistry& registry);

/// The same from YAML text; `source_path` names the text in errors and
/// anchors the scene path.
Suite load_suite_string(const std::string& yaml_text, const std::string& source_path,
                        const PlannerRegistry& registry);

/// The suite as JSON (what `foliate report` hands the report generator).
nlohmann::json suite_to_json(const Suite& suite);

/// The parameters of one run: `{run}` in a value becomes the run's index
/// (the same in every task, so runs of different tasks can share per-run
/// state such as RMR*'s roadmap_seed).
PlannerParams params_for_run(const PlannerParams& params, int run);

/// The seed of run `k` of `planner` on `task`: a fixed function of the base
/// seed and the names, so filtering planners or tasks and sharding never
/// change a run's seed.
std::uint64_t derive_seed(std::uint64_t base_seed, const std::string& suite, const std::string& task,
                          const std::string& planner, int k);

}  // namespace foliate::bench
