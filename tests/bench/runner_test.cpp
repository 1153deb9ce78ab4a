#include "foliate/bench/runner.hpp"

#include <gtest/gtest.h>

#include "bench/fake_planner.hpp"
#include "foliate/core/error.hpp"

namespace foliate::bench {
namespace {

const char* kSuite = R"(name: runner-test
scene: scene.yaml
tasks: [a, b]
runs: 5
seed: 7
time_s: 0.5
planners:
  - {name: good, type: fake}
  - {name: sometimes-invalid, type: fake, params: {invalid_every: 2}}
  - {name: slow, type: fake2, params: {behaviour: timeout}, tasks: [b]}
)";

class Runner : public ::testing::Test {
 protected:
  Runner()
      : registry_(testing::fake_registry()),
        env_(testing::fake_environment(registry_)),
        suite_(load_suite_string(kSuite, "runner.yaml", registry_)) {}

  std::vector<RunRecord> run(const BenchOptions& options, int jobs) {
    const auto runs = shard_runs(plan_runs(suite_, options), options.shard);
    return run_benchmark(suite_, runs, env_, jobs);
  }

  static std::vector<std::string> lines(const std::vector<RunRecord>& records) {
    std::vector<std::string> out;
    for (const auto& r : records) out.push_back(record_to_line(strip_timing(r)));
    return out;
  }

  PlannerRegistry registry_;
  BenchEnvironment env_;
  Suite suite_;
};

// `{run}` in a parameter value is the run's index: the same in every task,
// so per-run state (a cached roadmap) can be shared across tasks.
TEST_F(Runner, RunPlaceholderInParametersIsTheRunIndex) {
  const Suite suite = load_suite_string(
      "name: e\nscene: s.yaml\ntasks: [a, b]\nruns: 3\nplanners:\n  - {type: fake, params: {scale: "
      "\"1{run}\"}}\n",
      "e.yaml", registry_);
  const auto records = run_benchmark(suite, plan_runs(suite, {}), env_, 1);
  ASSERT_EQ(records.size(), 6u);
  for (const RunRecord& r : records) {
    EXPECT_EQ(r.params.at("scale"), "1" + std::to_string(r.run)) << r.task;
    EXPECT_TRUE(r.success);
  }
}

TEST_F(Runner, RecordsEveryRunWithItsFields) {
  const auto records = run({}, 1);
  ASSERT_EQ(records.size(), 5u + 5u + 5u + 5u + 5u);
  const RunRecord& r = records.front();
  EXPECT_EQ(r.suite, "runner-test");
  EXPECT_EQ(r.suite_path, "runner.yaml");
  EXPECT_EQ(r.task, "a");
  EXPECT_EQ(r.planner, "good");
  EXPECT_EQ(r.planner_type, "fake");
  EXPECT_EQ(r.seed, derive_seed(7, "runner-test", "a", "good", 0));
  EXPECT_EQ(r.status, "solved");
  EXPECT_TRUE(r.success);
  ASSERT_TRUE(r.valid);
  EXPECT_TRUE(*r.valid);
  EXPECT_FALSE(r.violation);
  ASSERT_TRUE(r.cost);
  ASSERT_TRUE(r.cost_raw);
  EXPECT_LT(*r.cost, *r.cost_raw);
  EXPECT_EQ(r.transitions, 1);
  EXPECT_DOUBLE_EQ(*r.trajectory_duration_s, 2.5);
  ASSERT_EQ(r.anytime.size(), 2u);
  EXPECT_DOUBLE_EQ(r.anytime.back().second, *r.cost);
  EXPECT_DOUBLE_EQ(*r.first_solution_time_s, 0.01);
  EXPECT_DOUBLE_EQ(r.stats.at("roadmap_time_s").get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(r.stats.at("query_time_s").get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(r.budget_s, 0.5);
  EXPECT_FALSE(r.foliate_version.empty());
  EXPECT_GT(r.machine.cores, 0);
}

TEST_F(Runner, InvalidPlansAreRecordedNotDropped) {
  const auto records = run({}, 1);
  int invalid = 0;
  for (const auto& r : records) {
    if (r.planner != "sometimes-invalid") continue;
    ASSERT_TRUE(r.valid);
    if (!*r.valid) {
      ++invalid;
      EXPECT_TRUE(r.success);  // the planner claimed it; the validator disagrees
      ASSERT_TRUE(r.violation);
      EXPECT_EQ(r.violation->kind, "collision");
      EXPECT_EQ(r.violation->segment, 1);
      EXPECT_NE(r.violation->message.find("link_7"), std::string::npos);
    }
  }
  EXPECT_GT(invalid, 0);
  EXPECT_LT(invalid, 10);
}

TEST_F(Runner, TimeoutsHaveNoPlanFields) {
  const auto records = run({}, 1);
  int timeouts = 0;
  for (const auto& r : records) {
    if (r.planner != "slow") continue;
    ++timeouts;
    EXPECT_EQ(r.task, "b");
    EXPECT_EQ(r.status, "timeout");
    EXPECT_FALSE(r.success);
    EXPECT_FALSE(r.valid);
    EXPECT_FALSE(r.cost);
    EXPECT_FALSE(r.first_solution_time_s);
    EXPECT_EQ(r.message, "no plan in time");
  }
  EXPECT_EQ(timeouts, 5);
}

TEST_F(Runner, ParallelJobsGiveTheSameRowsInTheSameOrder) {
  const auto serial = run({}, 1);
  const auto parallel = run({}, 4);
  EXPECT_EQ(lines(serial), lines(parallel));
  for (std::size_t i = 0; i < parallel.size(); ++i) EXPECT_EQ(parallel[i].index, static_cast<int>(i));
}

TEST_F(Runner, ShardsConcatenateToTheUnshardedRows) {
  const auto all = lines(run({}, 2));
  for (int n : {2, 3}) {
    std::vector<std::string> merged;
    std::vector<RunRecord> records;
    for (int i = 1; i <= n; ++i) {
      BenchOptions o;
      o.shard = ShardSpec{i, n};
      for (auto& r : run(o, 2)) records.push_back(std::move(r));
    }
    std::sort(records.begin(), records.end(),
              [](const RunRecord& a, const RunRecord& b) { return a.index < b.index; });
    EXPECT_EQ(lines(records), all) << n << " shards";
  }
}

TEST_F(Runner, SinkAndProgressSeeRecordsInOrder) {
  const auto runs = plan_runs(suite_, {});
  std::vector<int> seen;
  int last_done = 0, last_ok = 0;
  run_benchmark(
      suite_, runs, env_, 3, [&](const RunRecord& r) { seen.push_back(r.index); },
      [&](int done, int total, int ok) {
        EXPECT_EQ(total, static_cast<int>(runs.size()));
        EXPECT_EQ(done, last_done + 1);
        last_done = done;
        last_ok = ok;
      });
  ASSERT_EQ(seen.size(), runs.size());
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], static_cast<int>(i));
  EXPECT_GT(last_ok, 10);
  EXPECT_LT(last_ok, 20);
}

TEST_F(Runner, PlannerExceptionsAreErrorRows) {
  const Suite s = load_suite_string(
      "name: e\nscene: s.yaml\ntasks: [a]\nruns: 2\nplanners:\n  - {type: fake, params: {behaviour: "
      "throw}}\n",
      "e.yaml", registry_);
  const auto records = run_benchmark(s, plan_runs(s, {}), env_, 2);
  ASSERT_EQ(records.size(), 2u);
  for (const auto& r : records) {
    EXPECT_EQ(r.status, "error");
    EXPECT_FALSE(r.success);
    EXPECT_EQ(r.message, "fake planner exploded");
  }
}

TEST_F(Runner, BadInputStopsTheSweep) {
  const Suite s = load_suite_string(
      "name: e\nscene: s.yaml\ntasks: [a]\nruns: 6\nplanners:\n  - {type: fake, params: {behaviour: "
      "bad_input}}\n",
      "e.yaml", registry_);
  try {
    run_benchmark(s, plan_runs(s, {}), env_, 2);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "grasps");
  }
}

}  // namespace
}  // namespace foliate::bench
