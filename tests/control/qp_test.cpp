#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "control/ipopt_reference.hpp"
#include "control/qp_test_support.hpp"
#include "foliate/control/qp/dense_qp.hpp"
#include "foliate/core/error.hpp"
#include "model/allocation_counter.hpp"

namespace foliate {
namespace {

using testing::kInf;
using testing::satisfies_kkt;

TEST(DenseQp, UnconstrainedIsNewtonStep) {
  Rng rng(3);
  QpProblem p(6, 0);
  p.H = testing::random_hessian(rng, 6, false);
  for (int i = 0; i < 6; ++i) p.g[i] = rng.normal();
  DenseQpSolver solver;
  QpResult r;
  ASSERT_EQ(solver.solve(p, r), QpStatus::kOptimal);
  const VecX expected = -p.H.llt().solve(p.g);
  EXPECT_LT((r.x - expected).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.active, 0);
  EXPECT_TRUE(r.reason().empty());
}

TEST(DenseQp, BoxWithDiagonalHessianIsClampedStep) {
  QpProblem p(5, 0);
  p.H.diagonal() << 1.0, 2.0, 0.5, 4.0, 1e-3;
  p.g << -3.0, 1.0, 0.2, -0.1, 0.01;
  p.lb = VecX::Constant(5, -1.0);
  p.ub = VecX::Constant(5, 1.0);
  DenseQpSolver solver(5, 0);
  QpResult r;
  ASSERT_EQ(solver.solve(p, r), QpStatus::kOptimal);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(r.x[i], std::clamp(-p.g[i] / p.H(i, i), -1.0, 1.0), 1e-14) << i;
  }
  EXPECT_EQ(r.bound_status[0], QpActivity::kUpper);
  EXPECT_EQ(r.bound_status[4], QpActivity::kLower);
  EXPECT_EQ(r.bound_status[2], QpActivity::kInactive);
  EXPECT_GT(r.bound_multipliers[4], 0.0);  // lower side: y > 0
  EXPECT_LT(r.bound_multipliers[0], 0.0);  // upper side: y < 0
  EXPECT_TRUE(satisfies_kkt(p, r));
}

// The reference check of issue 5: >= 1000 random feasible QPs of mixed sizes
// against Ipopt, objective and solution to 1e-6, and our own KKT check.
// Ipopt gets them in batches of kIpoptBatch (one separable QP each, see
// ipopt_reference.hpp).
TEST(DenseQp, MatchesIpoptOnRandomFeasibleQps) {
  constexpr int kIpoptBatch = 20;
  testing::IpoptQpReference ipopt;
  DenseQpSolver solver;
  QpResult r;
  Rng rng(testing::random_test_seed());
  const int count = testing::random_test_count(1000);
  int ipopt_failures = 0;
  int compared = 0;
  int active_total = 0;
  double max_x_error = 0.0;
  double max_objective_error = 0.0;
  for (int first = 0; first < count; first += kIpoptBatch) {
    std::vector<testing::RandomQp> batch;
    std::vector<QpResult> ours;
    for (int k = first; k < std::min(count, first + kIpoptBatch); ++k) {
      Rng stream = rng.stream(static_cast<std::uint64_t>(k));
      // Mostly small (Ipopt's time dominates the test), some at full size.
      const bool large = stream.uniform() < 0.05;
      const int n = large ? 20 + static_cast<int>(stream.below(21)) : 1 + static_cast<int>(stream.below(12));
      const int m =
          large ? n + static_cast<int>(stream.below(201 - n)) : static_cast<int>(stream.below(3 * n + 1));
      batch.push_back(testing::random_feasible_qp(stream, n, m));
      ASSERT_EQ(solver.solve(batch.back().problem, r), QpStatus::kOptimal)
          << "problem " << k << " (" << n << "x" << m << "): " << r.reason();
      ASSERT_TRUE(satisfies_kkt(batch.back().problem, r)) << "problem " << k << " (" << n << "x" << m << ")";
      active_total += r.active;
      ours.push_back(r);
    }
    std::vector<const QpProblem*> problems;
    for (const testing::RandomQp& qp : batch) problems.push_back(&qp.problem);
    const std::vector<testing::IpoptQpSolution> refs = ipopt.solve_batch(problems);
    for (std::size_t b = 0; b < batch.size(); ++b) {
      const int k = first + static_cast<int>(b);
      const testing::IpoptQpSolution& ref = refs[b];
      if (!ref.solved) {
        ++ipopt_failures;
        continue;
      }
      ++compared;
      const QpProblem& p = batch[b].problem;
      const double x_scale = std::max(1.0, ref.x.lpNorm<Eigen::Infinity>());
      const double x_error = (ours[b].x - ref.x).lpNorm<Eigen::Infinity>() / x_scale;
      const double objective_error =
          std::abs(ours[b].objective - ref.objective) / std::max(1.0, std::abs(ref.objective));
      max_x_error = std::max(max_x_error, x_error);
      max_objective_error = std::max(max_objective_error, objective_error);
      EXPECT_LE(x_error, 1e-6) << "problem " << k << " (" << p.variables() << "x" << p.rows() << ")";
      EXPECT_LE(objective_error, 1e-6) << "problem " << k << " (" << p.variables() << "x" << p.rows() << ")";
    }
  }
  std::printf(
      "%d QPs, %d compared with Ipopt (%d Ipopt runs, at most %d iterations): max |x - x_ipopt| %.2e, max |f "
      "- "
      "f_ipopt| %.2e (relative)\n",
      count, compared, ipopt.runs(), ipopt.max_iterations(), max_x_error, max_objective_error);
  // Ipopt is the reference: it has to have solved (nearly) all of them.
  EXPECT_LE(ipopt_failures, count / 100);
  EXPECT_GE(compared, count - count / 100);
  EXPECT_GT(active_total, count);  // the constraints matter: on average more than one is active
}

// A control loop: the same H every cycle, g, A and the bounds drifting a
// little. Warm starts from the previous working set give the cold answer in
// fewer working-set changes.
TEST(DenseQp, WarmStartMatchesColdStartInFewerIterations) {
  Rng rng(testing::random_test_seed() + 100);
  DenseQpSolver cold_solver;
  DenseQpSolver warm_solver;
  QpResult cold;
  QpResult warm;
  long cold_iterations = 0;
  long warm_iterations = 0;
  for (int sequence = 0; sequence < 20; ++sequence) {
    const int n = 10 + static_cast<int>(rng.below(21));
    const int m = 2 * n + static_cast<int>(rng.below(2 * n + 1));
    const testing::RandomQp base = testing::random_feasible_qp(rng, n, m);
    QpProblem p = base.problem;
    for (int step = 0; step < 25; ++step) {
      // Drift around x0 so that every problem stays feasible: g, the bounds
      // of x, A (as Jacobians do) with the row bounds following A x0.
      for (int i = 0; i < n; ++i) {
        p.g[i] += 0.02 * rng.normal() * std::max(0.1, std::abs(base.problem.g[i]));
        if (p.lb[i] != p.ub[i]) {
          p.lb[i] = base.problem.lb[i] + 0.01 * rng.normal() - 0.02;
          p.ub[i] = base.problem.ub[i] + 0.01 * rng.normal() + 0.02;
        }
      }
      p.A = base.problem.A + 0.01 * MatX::NullaryExpr(m, n, [&]() { return rng.normal(); });
      const VecX shift = p.A * base.x0 - base.problem.A * base.x0;
      p.lbA = base.problem.lbA + shift;
      p.ubA = base.problem.ubA + shift;
      ASSERT_EQ(cold_solver.solve(p, cold), QpStatus::kOptimal) << cold.reason();
      const QpSolveHints hints{.warm_start = step > 0, .hessian_unchanged = step > 0};
      ASSERT_EQ(warm_solver.solve(p, warm, hints), QpStatus::kOptimal) << warm.reason();
      ASSERT_TRUE(satisfies_kkt(p, warm));
      const double scale = std::max(1.0, cold.x.lpNorm<Eigen::Infinity>());
      EXPECT_LE((warm.x - cold.x).lpNorm<Eigen::Infinity>(), 1e-9 * scale) << sequence << "/" << step;
      EXPECT_NEAR(warm.objective, cold.objective, 1e-9 * std::max(1.0, std::abs(cold.objective)));
      if (step > 0) {
        cold_iterations += cold.iterations;
        warm_iterations += warm.iterations;
      }
    }
  }
  std::printf("perturbed sequences: %ld working-set changes cold, %ld warm\n", cold_iterations,
              warm_iterations);
  EXPECT_LT(warm_iterations * 3, cold_iterations);
}

TEST(DenseQp, HessianReuseGivesTheSameAnswer) {
  Rng rng(11);
  testing::RandomQp qp = testing::random_feasible_qp(rng, 12, 30);
  DenseQpSolver solver;
  QpResult first;
  QpResult again;
  // Asked to reuse a factor it does not have yet: factors anyway.
  ASSERT_EQ(solver.solve(qp.problem, first, {.hessian_unchanged = true}), QpStatus::kOptimal);
  qp.problem.g *= 1.5;
  ASSERT_EQ(solver.solve(qp.problem, again, {.hessian_unchanged = true}), QpStatus::kOptimal);
  DenseQpSolver fresh;
  QpResult reference;
  ASSERT_EQ(fresh.solve(qp.problem, reference), QpStatus::kOptimal);
  EXPECT_LE((again.x - reference.x).lpNorm<Eigen::Infinity>(), 1e-12 * std::max(1.0, reference.x.norm()));
}

TEST(DenseQp, WrongWarmStartGuessStillSolves) {
  Rng rng(12);
  DenseQpSolver solver;
  for (int k = 0; k < 50; ++k) {
    const testing::RandomQp qp = testing::random_feasible_qp(rng, 15, 40);
    QpResult cold;
    ASSERT_EQ(solver.solve(qp.problem, cold), QpStatus::kOptimal);
    QpResult guess;
    guess.bound_status.resize(15);
    guess.constraint_status.resize(40);
    for (auto& s : guess.bound_status) s = static_cast<QpActivity>(rng.below(4));
    for (auto& s : guess.constraint_status) s = static_cast<QpActivity>(rng.below(4));
    ASSERT_EQ(solver.solve(qp.problem, guess, {.warm_start = true}), QpStatus::kOptimal) << guess.reason();
    EXPECT_TRUE(satisfies_kkt(qp.problem, guess));
    EXPECT_LE((guess.x - cold.x).lpNorm<Eigen::Infinity>(), 1e-9 * std::max(1.0, cold.x.norm()));
  }
}

// Duplicated and scaled copies of rows, and zero rows (satisfied ones,
// including zero equality rows), change neither x nor the objective.
TEST(DenseQp, RedundantDuplicatedAndZeroRows) {
  Rng rng(13);
  DenseQpSolver solver;
  for (int k = 0; k < 40; ++k) {
    const int n = 4 + static_cast<int>(rng.below(12));
    const int m = n + static_cast<int>(rng.below(2 * n));
    const testing::RandomQp qp = testing::random_feasible_qp(rng, n, m);
    QpResult original;
    ASSERT_EQ(solver.solve(qp.problem, original), QpStatus::kOptimal);
    // Every row twice, every row again scaled by 2.5 (bounds too), three zero rows.
    QpProblem p = qp.problem;
    const int extra = 2 * m + 3;
    p.A.conservativeResize(m + extra, n);
    p.lbA.conservativeResize(m + extra);
    p.ubA.conservativeResize(m + extra);
    for (int i = 0; i < m; ++i) {
      p.A.row(m + i) = qp.problem.A.row(i);
      p.lbA[m + i] = qp.problem.lbA[i];
      p.ubA[m + i] = qp.problem.ubA[i];
      p.A.row(2 * m + i) = 2.5 * qp.problem.A.row(i);
      p.lbA[2 * m + i] = 2.5 * qp.problem.lbA[i];
      p.ubA[2 * m + i] = 2.5 * qp.problem.ubA[i];
    }
    p.A.bottomRows(3).setZero();
    p.lbA.tail(3) << -1.0, 0.0, -kInf;
    p.ubA.tail(3) << 1.0, 0.0, 0.0;
    QpResult redundant;
    ASSERT_EQ(solver.solve(p, redundant), QpStatus::kOptimal) << k << ": " << redundant.reason();
    EXPECT_TRUE(satisfies_kkt(p, redundant)) << k;
    const double scale = std::max(1.0, original.x.lpNorm<Eigen::Infinity>());
    EXPECT_LE((redundant.x - original.x).lpNorm<Eigen::Infinity>(), 1e-8 * scale) << k;
    EXPECT_NEAR(redundant.objective, original.objective, 1e-8 * std::max(1.0, std::abs(original.objective)));
    EXPECT_LE(redundant.active, n);
  }
}

// Nearly parallel rows (copies perturbed by 1e-9), variables scaled by
// 10^+-4 (the diagonal of H by up to 10^+-8) and rows by 10^+-6: the steps
// along nearly dependent normals are long and the active rows drift; x is
// recomputed from the working set at the end (without that, this test fails),
// so the KKT conditions still hold to 1e-7.
TEST(DenseQp, NearlyParallelRowsAndBadScaling) {
  Rng rng(testing::random_test_seed() + 200);
  DenseQpSolver solver;
  QpResult r;
  const int count = std::max(1, testing::random_test_count(1000) * 2);
  for (int k = 0; k < count; ++k) {
    Rng s = rng.stream(static_cast<std::uint64_t>(k));
    const int n = 1 + static_cast<int>(s.below(30));
    const int m = 3 + static_cast<int>(s.below(4 * n));
    const testing::RandomQp qp = testing::random_feasible_qp(s, n, m);
    QpProblem p = qp.problem;
    const int copy = static_cast<int>(s.below(static_cast<std::uint64_t>(m)));
    const int from = static_cast<int>(s.below(static_cast<std::uint64_t>(m)));
    p.A.row(copy) = p.A.row(from) + 1e-9 * VecX::NullaryExpr(n, [&]() { return s.normal(); }).transpose();
    const double v = p.A.row(copy).dot(qp.x0);
    p.lbA[copy] = v - 0.1 * s.uniform();
    p.ubA[copy] = v + 0.1 * s.uniform();
    for (int i = 0; i < n; ++i) {
      const double f = std::pow(10.0, s.uniform(-4.0, 4.0));
      p.H.row(i) *= f;
      p.H.col(i) *= f;
    }
    const int scaled = static_cast<int>(s.below(static_cast<std::uint64_t>(m)));
    const double f = std::pow(10.0, s.uniform(-6.0, 6.0));
    p.A.row(scaled) *= f;
    p.lbA[scaled] *= f;
    p.ubA[scaled] *= f;
    ASSERT_EQ(solver.solve(p, r), QpStatus::kOptimal) << k << ": " << r.reason();
    ASSERT_TRUE(satisfies_kkt(p, r)) << k << " (" << n << "x" << m << ")";
  }
}

TEST(DenseQp, MoreEqualitiesThanVariables) {
  Rng rng(14);
  DenseQpSolver solver;
  QpResult r;
  for (int k = 0; k < 20; ++k) {
    const int n = 3 + static_cast<int>(rng.below(10));
    const VecX x0 = VecX::NullaryExpr(n, [&]() { return rng.normal(); });
    // Full rank with 2n rows: the feasible set is the point x0.
    QpProblem full(n, 2 * n);
    full.H = testing::random_hessian(rng, n, false);
    full.g = VecX::NullaryExpr(n, [&]() { return rng.normal(); });
    full.A = MatX::NullaryExpr(2 * n, n, [&]() { return rng.normal(); });
    full.lbA = full.ubA = full.A * x0;
    ASSERT_EQ(solver.solve(full, r), QpStatus::kOptimal) << r.reason();
    EXPECT_LE((r.x - x0).lpNorm<Eigen::Infinity>(), 1e-9 * std::max(1.0, x0.norm()));
    EXPECT_TRUE(satisfies_kkt(full, r));
    // 2n rows of rank n/2 (plus inequalities): the same as its n/2 independent rows.
    const int rank = std::max(1, n / 2);
    const MatX D = MatX::NullaryExpr(rank, n, [&]() { return rng.normal(); });
    const MatX C = MatX::NullaryExpr(2 * n, rank, [&]() { return rng.normal(); });
    QpProblem deficient(n, 2 * n + n);
    deficient.H = full.H;
    deficient.g = full.g;
    deficient.A.topRows(2 * n) = C * D;
    deficient.A.bottomRows(n) = MatX::NullaryExpr(n, n, [&]() { return rng.normal(); });
    deficient.lbA.head(2 * n) = deficient.ubA.head(2 * n) = deficient.A.topRows(2 * n) * x0;
    deficient.lbA.tail(n) = deficient.A.bottomRows(n) * x0 - VecX::Constant(n, 0.1);
    QpProblem independent(n, rank + n);
    independent.H = full.H;
    independent.g = full.g;
    independent.A.topRows(rank) = D;
    independent.A.bottomRows(n) = deficient.A.bottomRows(n);
    independent.lbA.head(rank) = independent.ubA.head(rank) = D * x0;
    independent.lbA.tail(n) = deficient.lbA.tail(n);
    QpResult reference;
    ASSERT_EQ(solver.solve(deficient, r), QpStatus::kOptimal) << r.reason();
    ASSERT_EQ(solver.solve(independent, reference), QpStatus::kOptimal);
    EXPECT_TRUE(satisfies_kkt(deficient, r, 1e-6));
    EXPECT_LE((r.x - reference.x).lpNorm<Eigen::Infinity>(), 1e-7 * std::max(1.0, reference.x.norm())) << k;
  }
}

// The unconstrained minimum lies exactly on bounds and rows: they are active
// at the solution with zero multipliers (weakly active).
TEST(DenseQp, WeaklyActiveConstraintsAtTheSolution) {
  Rng rng(15);
  DenseQpSolver solver;
  QpResult r;
  for (int k = 0; k < 30; ++k) {
    const int n = 3 + static_cast<int>(rng.below(10));
    QpProblem p(n, n);
    p.H = testing::random_hessian(rng, n, k % 2 == 0);
    const VecX x_star = VecX::NullaryExpr(n, [&]() { return rng.normal(); });
    p.g = -p.H * x_star;
    p.A = MatX::NullaryExpr(n, n, [&]() { return rng.normal(); });
    const VecX v = p.A * x_star;
    for (int i = 0; i < n; ++i) {
      // Half the rows and bounds pass through x*, the others are loose.
      p.lbA[i] = i % 2 == 0 ? v[i] : v[i] - 1.0;
      p.ub[i] = i % 3 == 0 ? x_star[i] : x_star[i] + 1.0;
    }
    ASSERT_EQ(solver.solve(p, r), QpStatus::kOptimal) << r.reason();
    EXPECT_LE((r.x - x_star).lpNorm<Eigen::Infinity>(), 1e-9 * std::max(1.0, x_star.norm()));
    EXPECT_LE(r.bound_multipliers.lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_LE(r.constraint_multipliers.lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_TRUE(satisfies_kkt(p, r));
  }
}

// Infinite sides in every spelling: +-inf, beyond settings.infinity, empty
// vectors; rows free on both sides. All give the same answer.
TEST(DenseQp, InfiniteSidesInEverySpelling) {
  Rng rng(16);
  const int n = 6;
  QpProblem p(n, 4);
  p.H = testing::random_hessian(rng, n, false);
  p.g = VecX::NullaryExpr(n, [&]() { return 3.0 * rng.normal(); });
  p.A = MatX::NullaryExpr(4, n, [&]() { return rng.normal(); });
  p.ubA << 0.5, kInf, 0.2, kInf;  // row 1 and 3: free
  p.ub = VecX::Constant(n, 0.3);
  DenseQpSolver solver;
  QpResult reference;
  ASSERT_EQ(solver.solve(p, reference), QpStatus::kOptimal);
  ASSERT_GT(reference.active, 0);

  QpProblem spelled = p;
  spelled.lb = VecX::Constant(n, -1e20);
  spelled.lbA = VecX::Constant(4, -1e30);
  spelled.ubA << 0.5, 1e20, 0.2, 5e25;
  QpResult r;
  ASSERT_EQ(solver.solve(spelled, r), QpStatus::kOptimal);
  EXPECT_LE((r.x - reference.x).lpNorm<Eigen::Infinity>(), 1e-14);

  QpProblem empty = p;
  empty.lb.resize(0);
  empty.lbA.resize(0);
  ASSERT_EQ(solver.solve(empty, r), QpStatus::kOptimal);
  EXPECT_LE((r.x - reference.x).lpNorm<Eigen::Infinity>(), 1e-14);

  DenseQpSolver narrow({.infinity = 1e3});  // 5e3 now counts as absent
  QpProblem big = p;
  big.ub[0] = 5e3;
  QpProblem absent = p;
  absent.ub[0] = kInf;
  QpResult r_big;
  QpResult r_absent;
  ASSERT_EQ(narrow.solve(big, r_big), QpStatus::kOptimal);
  ASSERT_EQ(narrow.solve(absent, r_absent), QpStatus::kOptimal);
  EXPECT_LE((r_big.x - r_absent.x).lpNorm<Eigen::Infinity>(), 1e-14);
}

TEST(DenseQp, NoVariables) {
  QpProblem p(0, 2);
  p.lbA << -1.0, 0.0;
  p.ubA << 1.0, 0.0;
  DenseQpSolver solver;
  QpResult r;
  EXPECT_EQ(solver.solve(p, r), QpStatus::kOptimal);
  p.lbA[0] = 0.5;
  EXPECT_EQ(solver.solve(p, r), QpStatus::kInfeasible);
}

QpProblem small_problem() {
  QpProblem p(3, 2);
  p.H.diagonal() << 1.0, 2.0, 3.0;
  p.g << 1.0, -1.0, 0.5;
  p.A << 1.0, 1.0, 0.0, 0.0, 1.0, -1.0;
  p.lbA << -1.0, -2.0;
  p.ubA << 1.0, 2.0;
  p.lb = VecX::Constant(3, -5.0);
  p.ub = VecX::Constant(3, 5.0);
  return p;
}

TEST(DenseQp, InfeasibleBoundsAndRows) {
  DenseQpSolver solver;
  QpResult r;
  {
    QpProblem p = small_problem();
    p.lb[2] = 6.0;  // lb > ub
    EXPECT_EQ(solver.solve(p, r), QpStatus::kInfeasible);
    EXPECT_NE(std::string(r.reason()).find("lb[2]"), std::string::npos) << r.reason();
  }
  {
    QpProblem p = small_problem();
    p.lbA[1] = 3.0;  // lbA > ubA
    EXPECT_EQ(solver.solve(p, r), QpStatus::kInfeasible);
    EXPECT_NE(std::string(r.reason()).find("lbA[1]"), std::string::npos) << r.reason();
  }
  {
    // x0 + x1 >= 1.5 and x0 + x1 <= 1 as two rows.
    QpProblem p = small_problem();
    p.A.row(1) = p.A.row(0);
    p.lbA << 1.5, -kInf;
    p.ubA << kInf, 1.0;
    EXPECT_EQ(solver.solve(p, r), QpStatus::kInfeasible);
    EXPECT_NE(std::string(r.reason()).find("cannot be satisfied"), std::string::npos) << r.reason();
  }
  {
    // The same equality row with two right-hand sides.
    QpProblem p = small_problem();
    p.A.row(1) = p.A.row(0);
    p.lbA << 0.5, 0.7;
    p.ubA << 0.5, 0.7;
    EXPECT_EQ(solver.solve(p, r), QpStatus::kInfeasible);
  }
  {
    // Bounds x <= 0.1 against x0 + x1 >= 1.
    QpProblem p = small_problem();
    p.ub = VecX::Constant(3, 0.1);
    p.lbA[0] = 1.0;
    EXPECT_EQ(solver.solve(p, r), QpStatus::kInfeasible);
  }
  {
    // A zero row that asks for 0 >= 1.
    QpProblem p = small_problem();
    p.A.row(1).setZero();
    p.lbA[1] = 1.0;
    EXPECT_EQ(solver.solve(p, r), QpStatus::kInfeasible);
  }
}

// Random feasible problems made infeasible by three rows with a certificate:
// a^T x >= 1, b^T x >= 1, (a + b)^T x <= 1.5. After each, a feasible
// problem solved warm from the failed working set is fine.
TEST(DenseQp, RandomInfeasibleProblemsAreReported) {
  Rng rng(17);
  DenseQpSolver solver;
  QpResult r;
  for (int k = 0; k < 100; ++k) {
    const int n = 2 + static_cast<int>(rng.below(20));
    const int m = static_cast<int>(rng.below(3 * n));
    testing::RandomQp qp = testing::random_feasible_qp(rng, n, m);
    QpProblem p = qp.problem;
    p.A.conservativeResize(m + 3, n);
    p.lbA.conservativeResize(m + 3);
    p.ubA.conservativeResize(m + 3);
    const VecX a = VecX::NullaryExpr(n, [&]() { return rng.normal(); });
    const VecX b = VecX::NullaryExpr(n, [&]() { return rng.normal(); });
    p.A.row(m) = a.transpose();
    p.A.row(m + 1) = b.transpose();
    p.A.row(m + 2) = (a + b).transpose();
    p.lbA.tail(3) << 1.0, 1.0, -kInf;
    p.ubA.tail(3) << kInf, kInf, 1.5;
    EXPECT_EQ(solver.solve(p, r), QpStatus::kInfeasible) << k;
    EXPECT_FALSE(r.reason().empty());
    QpResult next = r;
    qp.problem.A.conservativeResize(m, n);
    ASSERT_EQ(solver.solve(qp.problem, next), QpStatus::kOptimal) << k;
  }
}

TEST(DenseQp, NonPositiveDefiniteHessians) {
  DenseQpSolver solver;
  QpResult r;
  QpProblem p = small_problem();
  ASSERT_EQ(solver.solve(p, r), QpStatus::kOptimal);
  p.H.diagonal() << 1.0, -1.0, 1.0;  // indefinite
  EXPECT_EQ(solver.solve(p, r), QpStatus::kNotPositiveDefinite);
  EXPECT_NE(std::string(r.reason()).find("not positive definite"), std::string::npos) << r.reason();
  // The failed factorisation is not reused even when H is said unchanged.
  EXPECT_EQ(solver.solve(p, r, {.hessian_unchanged = true}), QpStatus::kNotPositiveDefinite);
  p.H.setZero();
  EXPECT_EQ(solver.solve(p, r), QpStatus::kNotPositiveDefinite);
  // Positive semidefinite of rank 1.
  const Eigen::Vector3d v(1.0, 2.0, -1.0);
  p.H = v * v.transpose();
  EXPECT_EQ(solver.solve(p, r), QpStatus::kNotPositiveDefinite);
  p.H = -MatX::Identity(3, 3);
  EXPECT_EQ(solver.solve(p, r), QpStatus::kNotPositiveDefinite);
  EXPECT_EQ(r.x, VecX::Zero(3));
  p.H = MatX::Identity(3, 3);
  EXPECT_EQ(solver.solve(p, r), QpStatus::kOptimal);
  // Badly scaled is not singular: the test is relative to each diagonal entry.
  p.H = MatX::Zero(3, 3);
  p.H.diagonal() << 1e-8, 1.0, 1e8;
  EXPECT_EQ(solver.solve(p, r), QpStatus::kOptimal) << r.reason();
  EXPECT_TRUE(satisfies_kkt(p, r));
}

TEST(DenseQp, BadDataIsAStatusWithReason) {
  DenseQpSolver solver;
  QpResult r;
  const auto expect_bad = [&](const QpProblem& p, const std::string& field) {
    EXPECT_EQ(solver.solve(p, r), QpStatus::kBadInput) << field;
    EXPECT_NE(std::string(r.reason()).find(field), std::string::npos) << r.reason();
  };
  QpProblem p = small_problem();
  p.g[1] = std::nan("");
  expect_bad(p, "g[1]");
  p = small_problem();
  p.A(1, 2) = kInf;
  expect_bad(p, "A(1, 2)");
  p = small_problem();
  p.H(0, 0) = std::nan("");
  expect_bad(p, "H(0, 0)");
  p = small_problem();
  p.H(0, 1) = 0.5;  // H(1, 0) stays 0
  expect_bad(p, "not symmetric");
  p = small_problem();
  p.lb[0] = std::nan("");
  expect_bad(p, "lb[0]");
  p = small_problem();
  p.ubA[1] = std::nan("");
  expect_bad(p, "ubA[1]");
  p = small_problem();
  p.lb[2] = kInf;
  expect_bad(p, "lb[2]");
  p = small_problem();
  p.ubA[0] = -kInf;
  expect_bad(p, "ubA[0]");
  EXPECT_EQ(to_string(r.status), std::string("bad_input"));
}

TEST(DenseQp, MismatchedSizesAreUsageErrors) {
  DenseQpSolver solver;
  QpResult r;
  QpProblem p = small_problem();
  p.H = MatX::Identity(4, 4);
  EXPECT_THROW(solver.solve(p, r), UsageError);
  p = small_problem();
  p.A = MatX::Zero(2, 4);
  EXPECT_THROW(solver.solve(p, r), UsageError);
  p = small_problem();
  p.lb = VecX::Zero(2);
  EXPECT_THROW(solver.solve(p, r), UsageError);
  p = small_problem();
  p.ubA = VecX::Zero(3);
  EXPECT_THROW(solver.solve(p, r), UsageError);
  EXPECT_THROW(QpProblem(-1, 2), UsageError);
}

TEST(DenseQp, SettingsOutsideTheirRangesAreInputErrors) {
  EXPECT_THROW(DenseQpSolver({.max_iterations = 0}), InputError);
  EXPECT_THROW(DenseQpSolver({.feasibility_tolerance = 0.0}), InputError);
  EXPECT_THROW(DenseQpSolver({.dependency_tolerance = 1.0}), InputError);
  EXPECT_THROW(DenseQpSolver({.infinity = -1.0}), InputError);
}

TEST(DenseQp, IterationCapIsAStatus) {
  Rng rng(18);
  DenseQpSolver capped({.max_iterations = 1});
  DenseQpSolver solver;
  QpResult r;
  int capped_count = 0;
  for (int k = 0; k < 20; ++k) {
    const testing::RandomQp qp = testing::random_feasible_qp(rng, 10, 30);
    ASSERT_EQ(solver.solve(qp.problem, r), QpStatus::kOptimal);
    if (r.iterations <= 1) continue;
    EXPECT_EQ(capped.solve(qp.problem, r), QpStatus::kMaxIterations);
    EXPECT_EQ(r.iterations, 1);
    EXPECT_NE(std::string(r.reason()).find("iteration cap"), std::string::npos);
    ++capped_count;
  }
  EXPECT_GT(capped_count, 10);
}

// Once the solver and the result have seen the sizes, no solve allocates:
// cold, warm, new H, infeasible, bad data.
TEST(DenseQp, NoHeapAllocationAfterTheFirstSolve) {
  Rng rng(19);
  const testing::RandomQp qp = testing::random_feasible_qp(rng, 30, 100);
  QpProblem p = qp.problem;
  DenseQpSolver solver(30, 100);
  QpResult r;
  ASSERT_EQ(solver.solve(p, r), QpStatus::kOptimal);
  QpProblem other = testing::random_feasible_qp(rng, 30, 100).problem;
  QpProblem infeasible = p;
  infeasible.A.row(1) = infeasible.A.row(0);
  infeasible.lbA[0] = 1.0;
  infeasible.ubA[0] = kInf;
  infeasible.lbA[1] = -kInf;
  infeasible.ubA[1] = 0.0;
  QpProblem nan = p;
  nan.g[3] = std::nan("");

  g_allocations = 0;
  g_counting = true;
  const QpStatus warm = solver.solve(p, r, {.warm_start = true, .hessian_unchanged = true});
  const QpStatus cold = solver.solve(other, r);
  const QpStatus warm_other = solver.solve(other, r, {.warm_start = true});
  const QpStatus bad = solver.solve(infeasible, r, {.warm_start = true});
  const QpStatus bad_data = solver.solve(nan, r);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(warm, QpStatus::kOptimal);
  EXPECT_EQ(cold, QpStatus::kOptimal);
  EXPECT_EQ(warm_other, QpStatus::kOptimal);
  EXPECT_EQ(bad, QpStatus::kInfeasible);
  EXPECT_EQ(bad_data, QpStatus::kBadInput);
}

}  // namespace
}  // namespace foliate
