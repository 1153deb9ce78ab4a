// foliate report RESULTS.jsonl... -o DIR: tables and figures from bench
// results. Checks the records here (a bad line is exit 2 naming file and
// line), resolves the suites the rows name, and hands both to the Python
// generator (bench/report/foliate_report.py).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "foliate/apps/cli_support.hpp"
#include "foliate/apps/commands.hpp"
#include "foliate/bench/report_launcher.hpp"
#include "foliate/bench/run_record.hpp"
#include "foliate/bench/suite.hpp"
#include "foliate/core/error.hpp"
#include "foliate/exec/execute_planner.hpp"

#ifndef FOLIATE_SOURCE_DIR
#define FOLIATE_SOURCE_DIR ""
#endif

namespace foliate::apps {
namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::vector<std::string> results;
  std::string output;
  std::string reference;
};

// Suite paths are recorded as given to `foliate bench`, relative to where it
// ran: try that, the results file's folder and the source tree.
std::string resolve_suite(const std::string& suite_path, const std::string& results_file) {
  std::vector<fs::path> candidates{fs::path(suite_path)};
  if (fs::path(suite_path).is_relative()) {
    candidates.push_back(fs::path(results_file).parent_path() / suite_path);
    if (std::string(FOLIATE_SOURCE_DIR).size() > 0)
      candidates.push_back(fs::path(FOLIATE_SOURCE_DIR) / suite_path);
  }
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return c.string();
  }
  return {};
}

int report(const ReportOptions& o) {
  std::map<std::string, std::string> suite_files;  // suite_path in rows → a results file naming it
  for (const auto& file : o.results) {
    for (const auto& r : bench::read_records(file)) suite_files.emplace(r.suite_path, file);
  }
  nlohmann::json by_path = nlohmann::json::object();
  for (const auto& [suite_path, results_file] : suite_files) {
    const std::string found = resolve_suite(suite_path, results_file);
    if (found.empty()) {
      std::fprintf(stderr, "warning: suite file %s not found; the report shows no published values for it\n",
                   suite_path.c_str());
      continue;
    }
    try {
      by_path[suite_path] = bench::suite_to_json(bench::load_suite(found, execution_planners()));
    } catch (const InputError& e) {
      std::fprintf(stderr, "warning: suite %s not used: %s\n", found.c_str(), e.what());
    }
  }
  std::error_code ec;
  fs::create_directories(o.output, ec);
  if (ec) throw InputError(o.output, "-o", "cannot create the folder: " + ec.message());
  const std::string suites_file = (fs::path(o.output) / "suites.json").string();
  {
    std::ofstream out(suites_file);
    out << nlohmann::json{{"by_path", by_path}}.dump(2) << "\n";
    if (!out) throw InputError(suites_file, "-o", "cannot write");
  }
  std::vector<std::string> argv{bench::find_python(), bench::find_report_script(), "-o", o.output, "--suites",
                                suites_file};
  if (!o.reference.empty()) {
    argv.push_back("--reference");
    argv.push_back(o.reference);
  }
  for (const auto& f : o.results) argv.push_back(f);
  std::fflush(stdout);
  const int status = bench::run_process(argv);
  if (status == 127) {
    throw InputError(
        "foliate report", "python",
        "cannot run " + argv[0] + " (install python3 with python3-matplotlib, or set FOLIATE_PYTHON)");
  }
  if (status == 0 || status == 2) return status;
  std::fprintf(stderr, "error: the report generator %s failed (exit %d)\n", argv[1].c_str(), status);
  return 1;
}

}  // namespace

void add_report_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "report", "Tables (mean [SEM], success, Welch p-values, seed values) and figures from bench results");
  auto o = std::make_shared<ReportOptions>();
  cmd->add_option("results", o->results,
                  "JSONL files written by foliate bench (shards may be given separately)")
      ->required();
  cmd->add_option("-o,--output", o->output, "Output folder: report.md and PNG figures")->required();
  cmd->add_option("--reference", o->reference,
                  "Planner whose mean cost normalizes the box plots (default: the suite's)");
  cmd->footer(
      "Exit codes: 0 written, 1 the generator failed, 2 bad input (a malformed line names its file and "
      "line).");
  cmd->callback([o, &exit_code] { exit_code = run_guarded([&] { return report(*o); }); });
}

}  // namespace foliate::apps
