// Dense QP solves of control-like problems (seed ch. 4.2, eq. 4.6): n
// variables (3/4 joint accelerations with weight 0.001, 1/4 slack with
// weight 1.0: diagonal H), acceleration bounds on the joints, m two-sided
// rows: a slack-relaxed band per slack variable (the target mode's desired
// dynamics) and hard rows (single-joint limit rows and dense 7-joint
// distance rows), about 10% of them pushed against the soft optimum, so that
// some 10-20 constraints are active at the solution.
//
// A control loop changes the problem a little every cycle: each benchmark
// cycles through a periodic table of 100 problems whose g and bounds (and,
// in *_moving_A, the rows of A) drift along sines.
//   BM_qp_NxM             warm start from the previous cycle, H factor reused (the target:
//                         BM_qp_30x100 median <= 15 us)
//   BM_qp_NxM_moving_A    the same with A drifting too (as Jacobians do)
//   BM_qp_NxM_cold        cold working set, H factor reused
//   BM_qp_NxM_cold_factor cold working set, H factored every solve
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "foliate/control/qp/dense_qp.hpp"
#include "foliate/core/random.hpp"

namespace {

using foliate::DenseQpSolver;
using foliate::MatX;
using foliate::QpProblem;
using foliate::QpResult;
using foliate::QpStatus;
using foliate::Rng;
using foliate::VecX;

constexpr int kSteps = 100;                  // problems per period of the drift
constexpr double kAccelerationLimit = 10.0;  // [rad/s^2]
constexpr double kControlWeight = 1e-3;      // seed ch. 4.2: weights on controls
constexpr double kSlackWeight = 1.0;         // and on slack
constexpr double kPushedFraction = 0.1;      // hard rows the soft optimum violates

enum class Mode { kWarm, kWarmMovingA, kCold, kColdFactor };

// Feasible by construction: every hard row holds at a point u_f(t) (within
// the acceleration limits) that drifts with the table, and the row bounds
// move with a(t) . u_f(t); slack rows hold for any u.
std::vector<QpProblem> control_sequence(int n, int m, bool move_a, std::uint64_t seed) {
  Rng rng(seed);
  const int slack = n / 4;
  const int joints = n - slack;
  QpProblem base(n, m);
  base.H.setZero();
  base.H.diagonal().head(joints).setConstant(kControlWeight);
  base.H.diagonal().tail(slack).setConstant(kSlackWeight);
  // Soft terms: the accelerations u_des the joint-target / zero-velocity rows ask for.
  VecX u_des(joints);
  VecX u_f(joints);
  for (int i = 0; i < joints; ++i) {
    u_des[i] = 4.0 * rng.normal();
    u_f[i] = std::clamp(0.3 * u_des[i] + rng.normal(), -7.0, 7.0);
  }
  base.g.head(joints) = -kControlWeight * u_des;
  base.lb.head(joints).setConstant(-kAccelerationLimit);
  base.ub.head(joints).setConstant(kAccelerationLimit);
  for (int i = 0; i < m; ++i) {
    if (i < slack) {
      // Target-mode row relaxed by slack i, a narrow band that u_des misses.
      for (int j = 0; j < joints; ++j) base.A(i, j) = rng.normal();
      base.A(i, joints + i) = -1.0;
      const double centre = base.A.row(i).head(joints).dot(u_des) + 3.0 * rng.normal();
      base.lbA[i] = centre - 0.05;
      base.ubA[i] = centre + 0.05;
      continue;
    }
    if (rng.uniform() < 0.4) {
      base.A(i, static_cast<int>(rng.below(static_cast<std::uint64_t>(joints)))) = 1.0;  // joint limit row
    } else {
      const int first = static_cast<int>(rng.below(static_cast<std::uint64_t>(std::max(1, joints - 6))));
      for (int j = first; j < std::min(joints, first + 7); ++j) base.A(i, j) = rng.normal();  // distance row
    }
    const double norm = base.A.row(i).norm();
    const double v = base.A.row(i).head(joints).dot(u_des);
    const double w = base.A.row(i).head(joints).dot(u_f);
    if (rng.uniform() < kPushedFraction) {
      // u_des on the wrong side, u_f inside.
      if (v < w) {
        base.lbA[i] = v + rng.uniform(0.3, 0.9) * (w - v);
        base.ubA[i] = w + rng.uniform(1.0, 10.0) * norm;
      } else {
        base.ubA[i] = v - rng.uniform(0.3, 0.9) * (v - w);
        base.lbA[i] = w - rng.uniform(1.0, 10.0) * norm;
      }
    } else {
      base.lbA[i] = std::min(v, w) - rng.uniform(0.5, 10.0) * norm;
      base.ubA[i] = std::max(v, w) + rng.uniform(0.5, 10.0) * norm;
    }
  }
  // Drift amplitudes and phases.
  VecX g_phase(joints), u_phase(joints);
  for (int j = 0; j < joints; ++j) {
    g_phase[j] = rng.uniform(0.0, 2.0 * std::numbers::pi);
    u_phase[j] = rng.uniform(0.0, 2.0 * std::numbers::pi);
  }
  MatX a_phase = MatX::Zero(m, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) a_phase(i, j) = rng.uniform(0.0, 2.0 * std::numbers::pi);
  }
  const VecX w0 = base.A.leftCols(joints) * u_f;
  std::vector<QpProblem> steps;
  for (int k = 0; k < kSteps; ++k) {
    const double theta = 2.0 * std::numbers::pi * k / kSteps;
    QpProblem p = base;
    VecX u_f_now = u_f;
    for (int j = 0; j < joints; ++j) {
      p.g[j] += kControlWeight * std::sin(theta + g_phase[j]);  // u_des drifts by 1 rad/s^2
      u_f_now[j] += 0.5 * std::sin(theta + u_phase[j]);
    }
    if (move_a) {
      for (int j = 0; j < joints; ++j) {
        for (int i = 0; i < m; ++i) {
          if (base.A(i, j) != 0.0) p.A(i, j) += 0.02 * std::sin(theta + a_phase(i, j));
        }
      }
    }
    const VecX w = p.A.leftCols(joints) * u_f_now;
    for (int i = slack; i < m; ++i) {
      p.lbA[i] += w[i] - w0[i];
      p.ubA[i] += w[i] - w0[i];
    }
    steps.push_back(std::move(p));
  }
  return steps;
}

void run_qp(benchmark::State& state, int n, int m, Mode mode) {
  const std::vector<QpProblem> steps = control_sequence(n, m, mode == Mode::kWarmMovingA, 7);
  const foliate::QpSolveHints hints{.warm_start = mode == Mode::kWarm || mode == Mode::kWarmMovingA,
                                    .hessian_unchanged = mode != Mode::kColdFactor};
  DenseQpSolver solver(n, m);
  QpResult result;
  // One period untimed: every timed warm solve starts from its predecessor.
  for (const QpProblem& p : steps) {
    if (solver.solve(p, result, hints) != QpStatus::kOptimal) {
      state.SkipWithError(("control QP not solved: " + std::string(result.reason())).c_str());
      return;
    }
  }
  std::size_t k = 0;
  std::int64_t changes = 0;
  std::int64_t active = 0;
  for (auto _ : state) {
    solver.solve(steps[k], result, hints);
    benchmark::DoNotOptimize(result.x.data());
    changes += result.iterations;
    active += result.active;
    k = (k + 1) % steps.size();
  }
  const double solves = static_cast<double>(state.iterations());
  state.counters["working_set_changes"] = benchmark::Counter(static_cast<double>(changes) / solves);
  state.counters["active"] = benchmark::Counter(static_cast<double>(active) / solves);
}

[[maybe_unused]] const int kRegistered = [] {
  const std::pair<int, int> sizes[] = {{20, 50}, {30, 100}, {40, 200}};
  const std::pair<Mode, const char*> modes[] = {{Mode::kWarm, ""},
                                                {Mode::kWarmMovingA, "_moving_A"},
                                                {Mode::kCold, "_cold"},
                                                {Mode::kColdFactor, "_cold_factor"}};
  for (const auto& [n, m] : sizes) {
    for (const auto& [mode, suffix] : modes) {
      const std::string name = "BM_qp_" + std::to_string(n) + "x" + std::to_string(m) + suffix;
      benchmark::RegisterBenchmark(name.c_str(), run_qp, n, m, mode)->Unit(benchmark::kMicrosecond);
    }
  }
  return 0;
}();

}  // namespace
