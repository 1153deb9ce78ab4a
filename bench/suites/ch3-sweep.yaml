# Seed ch. 3.4, Figs. 3.13-3.16: RMR* for N_c = 10n, N_i = 100n, N_t = n,
# n in {1, 2, 3, 5, 8, 12, 17, 25}, 30 runs per task and n, without
# post-processing (the figures show raw costs): success rate, mean cost,
# the cost distribution of task 7, roadmap and query times against n.
# Run k of every task uses roadmap k of its n (roadmap_seed: "{run}",
# cached in out/roadmaps/; n = 25 shares the roadmaps of ch3.yaml).
#
#   foliate bench bench/suites/ch3-sweep.yaml -o ch3-sweep.jsonl && foliate report ch3-sweep.jsonl -o docs/results/ch3/sweep/
name: ch3-sweep
description: "Figs. 3.13-3.16: RMR* with N_c = 10n, N_i = 100n, N_t = n on the seven tasks of Table 3.1"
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
    description: "the seed's linear sweep of the three sizes, no shortcutting"
    params: {shortcut: false, roadmap_seed: "{run}", roadmap_cache: out/roadmaps}
    sweep: {n: [1, 2, 3, 5, 8, 12, 17, 25]}
report:
  metrics: [cost, planning_time_s, stats.roadmap_build_time_s, stats.query_time_s]
  normalize_metric: cost
