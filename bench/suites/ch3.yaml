# Seed ch. 3.4, Table 3.2 and Fig. 3.17: RMR* at the seed's highest setting
# (N_c = 250, N_i = 2500, N_t = 25) against PTR (first solution, 30 s cap)
# on the seven tasks of Table 3.1, 30 runs each. Every row records the cost
# before (cost_raw) and after (cost) shortcutting, so one run gives both
# columns of the table. RMR* run k uses roadmap k (roadmap_seed: "{run}"),
# built once and shared by the seven tasks through out/roadmaps/ (the
# roadmap does not depend on the task: seed 3.2, "built once, answers many
# queries"); about 200 MB each at this size. Its phase times are
# stats.roadmap_build_time_s (construction, also when loaded) and
# stats.query_time_s. Format: docs/benchmarks.md.
#
#   foliate bench bench/suites/ch3.yaml -o ch3.jsonl && foliate report ch3.jsonl -o docs/results/ch3/
name: ch3
description: "Table 3.2: RMR* (N_c = 250, N_i = 2500, N_t = 25) against PTR on the seven tasks of Table 3.1"
scene: ../../scenes/regrasp.yaml
tasks: [ch3-1, ch3-2, ch3-3, ch3-4, ch3-5, ch3-6, ch3-7]
runs: 30
seed: 1
time_s: 300
cost:
  path_metric: joint_length
  transition_cost: 3.0
planners:
  - name: rmr-star
    type: rmr-star
    description: "seed's highest setting, roadmap k shared by run k of every task, shortcut after the query"
    params: {n_c: 250, n_i: 2500, n_t: 25, shortcut: true, roadmap_seed: "{run}", roadmap_cache: out/roadmaps}
  - name: ptr
    type: ptr
    description: "first solution, shortcut; 30 s cap per run"
    params: {shortcut: true}
    time_s: 30
published:
  - {task: ch3-1, planner: ptr, metric: cost_raw, mean: 15.2, sem: 1.14, runs: 30, source: "Table 3.2"}
  - {task: ch3-1, planner: ptr, metric: cost, mean: 14.6, sem: 1.07, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-1, planner: rmr-star, metric: cost_raw, mean: 9.8, sem: 0.07, runs: 30, source: "Table 3.2"}
  - {task: ch3-1, planner: rmr-star, metric: cost, mean: 8.6, sem: 0.04, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-2, planner: ptr, metric: cost_raw, mean: 64.3, sem: 3.64, runs: 30, source: "Table 3.2"}
  - {task: ch3-2, planner: ptr, metric: cost, mean: 56.6, sem: 3.16, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-2, planner: rmr-star, metric: cost_raw, mean: 23.8, sem: 0.18, runs: 30, source: "Table 3.2"}
  - {task: ch3-2, planner: rmr-star, metric: cost, mean: 20.3, sem: 0.11, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-3, planner: ptr, metric: cost_raw, mean: 19.4, sem: 1.86, runs: 30, source: "Table 3.2"}
  - {task: ch3-3, planner: ptr, metric: cost, mean: 17.4, sem: 1.65, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-3, planner: rmr-star, metric: cost_raw, mean: 12.1, sem: 0.07, runs: 30, source: "Table 3.2"}
  - {task: ch3-3, planner: rmr-star, metric: cost, mean: 10.6, sem: 0.06, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-4, planner: ptr, metric: cost_raw, mean: 78.1, sem: 4.17, runs: 30, source: "Table 3.2"}
  - {task: ch3-4, planner: ptr, metric: cost, mean: 69.7, sem: 3.48, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-4, planner: rmr-star, metric: cost_raw, mean: 25.3, sem: 0.23, runs: 30, source: "Table 3.2"}
  - {task: ch3-4, planner: rmr-star, metric: cost, mean: 21.1, sem: 0.22, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-5, planner: ptr, metric: cost_raw, mean: 15.5, sem: 1.04, runs: 30, source: "Table 3.2"}
  - {task: ch3-5, planner: ptr, metric: cost, mean: 14.9, sem: 1.04, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-5, planner: rmr-star, metric: cost_raw, mean: 10.6, sem: 0.1, runs: 30, source: "Table 3.2"}
  - {task: ch3-5, planner: rmr-star, metric: cost, mean: 9.1, sem: 0.07, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-6, planner: ptr, metric: cost_raw, mean: 53.8, sem: 3.12, runs: 30, source: "Table 3.2"}
  - {task: ch3-6, planner: ptr, metric: cost, mean: 49.3, sem: 3.23, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-6, planner: rmr-star, metric: cost_raw, mean: 24.3, sem: 0.23, runs: 30, source: "Table 3.2"}
  - {task: ch3-6, planner: rmr-star, metric: cost, mean: 20.6, sem: 0.21, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-7, planner: ptr, metric: cost_raw, mean: 70.2, sem: 3.8, runs: 30, source: "Table 3.2"}
  - {task: ch3-7, planner: ptr, metric: cost, mean: 63.6, sem: 3.54, runs: 30, source: "Table 3.2", note: "with post-processing"}
  - {task: ch3-7, planner: rmr-star, metric: cost_raw, mean: 25.8, sem: 0.2, runs: 30, source: "Table 3.2"}
  - {task: ch3-7, planner: rmr-star, metric: cost, mean: 21.5, sem: 0.14, runs: 30, source: "Table 3.2", note: "with post-processing"}
report:
  metrics: [cost_raw, cost, planning_time_s, stats.roadmap_build_time_s, stats.query_time_s]
  reference_planner: rmr-star
  normalize_metric: cost_raw
