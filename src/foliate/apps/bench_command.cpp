// foliate bench SUITE [...] -o RESULTS.jsonl: run a benchmark suite.
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "foliate/apps/cli_support.hpp"
#include "foliate/apps/commands.hpp"
#include "foliate/bench/ompl_log.hpp"
#include "foliate/bench/progress_bar.hpp"
#include "foliate/bench/runner.hpp"
#include "foliate/bench/summary.hpp"
#include "foliate/core/error.hpp"
#include "foliate/exec/execute_planner.hpp"
#include "foliate/scene/scene_loader.hpp"

namespace foliate::apps {
namespace {

struct BenchCliOptions {
  std::string suite;
  std::string planners;
  std::string tasks;
  int runs = 0;       // 0: the suite's
  double time = 0.0;  // 0: the suite's [s]
  int jobs = 1;
  std::string shard = "1/1";
  std::string ompl_log;
  std::string output;
  std::string progress = "auto";
  bool runs_given = false, time_given = false;
};

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

int bench(const BenchCliOptions& o) {
  const PlannerRegistry& registry = execution_planners();  // the built-in planners and `execute`
  const bench::Suite suite = bench::load_suite(o.suite, registry);
  bench::BenchOptions options;
  options.planners = split_list(o.planners);
  options.tasks = split_list(o.tasks);
  if (o.runs_given) options.runs = o.runs;
  if (o.time_given) options.time_s = o.time;
  options.jobs = o.jobs;
  options.shard = bench::parse_shard(o.shard);
  const auto all_runs = bench::plan_runs(suite, options);
  const auto runs = bench::shard_runs(all_runs, options.shard);

  const Scene scene = load_scene(suite.scene_path);
  const bench::BenchEnvironment env = bench::scene_environment(scene, suite, registry);

  std::ofstream out(o.output);
  if (!out) throw InputError(o.output, "-o", "cannot write the results file");
  std::printf("suite %s: %zu runs (shard %d/%d of %zu), base seed %llu, %d jobs -> %s\n", suite.name.c_str(),
              runs.size(), options.shard.index, options.shard.count, all_runs.size(),
              static_cast<unsigned long long>(suite.seed), options.jobs, o.output.c_str());
  std::fflush(stdout);

  bench::ProgressSettings progress;
  if (o.progress == "bar") progress.mode = bench::ProgressSettings::Mode::kBar;
  if (o.progress == "lines") progress.mode = bench::ProgressSettings::Mode::kLines;
  if (o.progress == "none") progress.mode = bench::ProgressSettings::Mode::kNone;
  bench::ProgressBar bar(static_cast<int>(runs.size()), stderr, progress);
  const auto records = bench::run_benchmark(
      suite, runs, env, options.jobs,
      [&out, &o](const bench::RunRecord& r) {
        // Flushed per line: a sweep that dies keeps every finished run.
        out << bench::record_to_line(r) << "\n" << std::flush;
        if (!out) throw InputError(o.output, "-o", "write failed");
      },
      [&bar](int done, int, int successes) { bar.update(done, successes); });
  bar.finish();

  std::fputs(bench::summary_table(bench::summarize(records)).c_str(), stdout);
  int invalid = 0;
  for (const auto& r : records) invalid += r.valid && !*r.valid;
  if (!o.ompl_log.empty()) {
    for (const auto& file : bench::write_ompl_logs(o.ompl_log, suite, records)) {
      std::printf("OMPL benchmark log: %s\n", file.c_str());
    }
  }
  if (invalid > 0) {
    std::printf("%d invalid plan%s (see \"violation\" in %s)\n", invalid, invalid == 1 ? "" : "s",
                o.output.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app, int& exit_code) {
  auto* cmd =
      app.add_subcommand("bench", "Run a benchmark suite; one JSON line per run, a summary table on stdout");
  auto o = std::make_shared<BenchCliOptions>();
  cmd->add_option("suite", o->suite, "Suite YAML file (bench/suites/*.yaml)")->required();
  cmd->add_option("--planners", o->planners,
                  "Only these planners (names or sweep families), comma-separated");
  cmd->add_option("--tasks", o->tasks, "Only these tasks, comma-separated");
  cmd->add_option_function<int>(
      "--runs", [o](const int& v) { o->runs = v, o->runs_given = true; },
      "Runs per task and planner (overrides the suite)");
  cmd->add_option_function<double>(
      "--time", [o](const double& v) { o->time = v, o->time_given = true; },
      "Budget per run [s] (overrides the suite)");
  cmd->add_option("--jobs,-j", o->jobs, "Runs in parallel on this machine")->capture_default_str();
  cmd->add_option("--shard", o->shard, "Run only slice I of N (run index mod N == I-1), e.g. 2/8")
      ->capture_default_str();
  cmd->add_option(
      "--ompl-log", o->ompl_log,
      "Also write OMPL's benchmark log format (one file per task: FILE.TASK.log, or {task} in FILE)");
  cmd->add_option("--progress", o->progress,
                  "Progress on stderr: auto (bar on a terminal, lines otherwise), bar, lines, none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}))
      ->capture_default_str();
  cmd->add_option("-o,--output", o->output, "Results file (JSON Lines)")->required();
  cmd->footer(
      "Exit codes: 0 all runs recorded, 1 some planner returned an invalid plan (recorded), 2 bad input.");
  cmd->callback([o, &exit_code] { exit_code = run_guarded([&] { return bench(*o); }); });
}

}  // namespace foliate::apps
