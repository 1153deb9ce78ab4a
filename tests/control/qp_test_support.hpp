#pragma once
// Shared helpers of the QP tests: random feasible problems (feasible by
// construction: every bound is placed around a point x0), an independent
// KKT check of a result, and the size of randomized runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "foliate/control/qp/dense_qp.hpp"
#include "foliate/core/random.hpp"

namespace foliate::testing {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Randomized property tests: count and seed from FOLIATE_TEST_COUNT and
/// FOLIATE_TEST_SEED (gtest_main owns the command line); CI runs the defaults.
inline int random_test_count(int fallback) {
  const char* v = std::getenv("FOLIATE_TEST_COUNT");
  return v ? std::atoi(v) : fallback;
}
inline std::uint64_t random_test_seed() {
  const char* v = std::getenv("FOLIATE_TEST_SEED");
  return v ? std::strtoull(v, nullptr, 10) : 1;
}

inline double log_uniform(Rng& rng, double lo_exp, double hi_exp) {
  return std::pow(10.0, rng.uniform(lo_exp, hi_exp));
}

/// Symmetric positive definite: diagonal (as in the controllers) or dense
/// B B^T / n + D, condition numbers up to about 1e4.
inline MatX random_hessian(Rng& rng, int n, bool diagonal) {
  MatX H = MatX::Zero(n, n);
  if (diagonal) {
    for (int i = 0; i < n; ++i) H(i, i) = log_uniform(rng, -3.0, 1.0);
    return H;
  }
  MatX B(n, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) B(i, j) = rng.normal();
  }
  H = B * B.transpose() / n;
  for (int i = 0; i < n; ++i) H(i, i) += log_uniform(rng, -2.0, 0.0);
  return H;
}

struct RandomQp {
  QpProblem problem;
  VecX x0;  // a feasible point
};

/// n variables, m rows: a mix of two-sided, one-sided, equality and free
/// rows and bounds around a random x0 (equalities at most n/2 of them).
inline RandomQp random_feasible_qp(Rng& rng, int n, int m) {
  RandomQp out;
  QpProblem& p = out.problem;
  out.x0 = VecX(n);
  for (int i = 0; i < n; ++i) out.x0[i] = rng.normal();
  p.H = random_hessian(rng, n, rng.uniform() < 0.5);
  p.g = VecX(n);
  const double g_scale = log_uniform(rng, -1.0, 1.0);
  for (int i = 0; i < n; ++i) p.g[i] = g_scale * rng.normal();
  p.A = MatX(m, n);
  for (int i = 0; i < m; ++i) {
    const double scale = log_uniform(rng, -1.0, 1.0);
    const bool sparse = rng.uniform() < 0.3;
    for (int j = 0; j < n; ++j) p.A(i, j) = (sparse && rng.uniform() < 0.7) ? 0.0 : scale * rng.normal();
  }
  int equalities = 0;
  const int max_equalities = n / 2;
  const auto place = [&](double v, double width, double& lo, double& hi) {
    const double r = rng.uniform();
    if (r < 0.45) {
      lo = v - width * rng.uniform(0.0, 2.0);
      hi = v + width * rng.uniform(0.0, 2.0);
    } else if (r < 0.65) {
      lo = v - width * rng.uniform(0.0, 2.0);
      hi = kInf;
    } else if (r < 0.85) {
      lo = -kInf;
      hi = v + width * rng.uniform(0.0, 2.0);
    } else if (r < 0.93 && equalities < max_equalities) {
      lo = hi = v;
      ++equalities;
    } else {
      lo = -kInf;
      hi = kInf;
    }
  };
  p.lb = VecX(n);
  p.ub = VecX(n);
  for (int i = 0; i < n; ++i) place(out.x0[i], 1.0, p.lb[i], p.ub[i]);
  p.lbA = VecX(m);
  p.ubA = VecX(m);
  const VecX v = p.A * out.x0;
  for (int i = 0; i < m; ++i) place(v[i], std::max(p.A.row(i).norm(), 1e-3), p.lbA[i], p.ubA[i]);
  return out;
}

inline double qp_objective(const QpProblem& p, const VecX& x) { return 0.5 * x.dot(p.H * x) + p.g.dot(x); }

/// The KKT conditions of `r` for `p`, checked independently of the solver:
/// primal feasibility, stationarity H x + g = A^T y_A + y_b, signs of the
/// multipliers, complementarity, and agreement of the working set with x.
inline ::testing::AssertionResult satisfies_kkt(const QpProblem& p, const QpResult& r, double tol = 1e-7) {
  const int n = p.variables();
  const int m = p.rows();
  const double x_scale = std::max(1.0, r.x.lpNorm<Eigen::Infinity>());
  const VecX Ax = m > 0 ? VecX(p.A * r.x) : VecX();
  std::ostringstream failure;
  const auto check_side = [&](const char* what, int i, double value, double lo, double hi, double y,
                              QpActivity activity, double row_scale) {
    const double t = tol * row_scale * x_scale;
    if (value < lo - t || value > hi + t) {
      failure << what << " " << i << ": value " << value << " outside [" << lo << ", " << hi << "]\n";
    }
    if (y > t && std::abs(value - lo) > t)
      failure << what << " " << i << ": y = " << y << " but not at lower\n";
    if (y < -t && std::abs(value - hi) > t)
      failure << what << " " << i << ": y = " << y << " but not at upper\n";
    if (activity == QpActivity::kLower && std::abs(value - lo) > t)
      failure << what << " " << i << ": kLower off\n";
    if (activity == QpActivity::kUpper && std::abs(value - hi) > t)
      failure << what << " " << i << ": kUpper off\n";
    if (activity == QpActivity::kEquality && lo != hi)
      failure << what << " " << i << ": kEquality, lo != hi\n";
    if (activity == QpActivity::kInactive && y != 0.0)
      failure << what << " " << i << ": inactive, y = " << y << "\n";
  };
  const auto at = [](const VecX& v, int i, double fallback) { return v.size() == 0 ? fallback : v[i]; };
  for (int i = 0; i < n; ++i) {
    check_side("bound", i, r.x[i], at(p.lb, i, -kInf), at(p.ub, i, kInf), r.bound_multipliers[i],
               r.bound_status[static_cast<std::size_t>(i)], 1.0);
  }
  for (int i = 0; i < m; ++i) {
    check_side("row", i, Ax[i], at(p.lbA, i, -kInf), at(p.ubA, i, kInf), r.constraint_multipliers[i],
               r.constraint_status[static_cast<std::size_t>(i)], std::max(1.0, p.A.row(i).norm()));
  }
  VecX stationarity = p.H * r.x + p.g - r.bound_multipliers;
  if (m > 0) stationarity -= p.A.transpose() * r.constraint_multipliers;
  const double y_scale =
      std::max({1.0, r.bound_multipliers.lpNorm<Eigen::Infinity>(),
                r.constraint_multipliers.size() ? r.constraint_multipliers.lpNorm<Eigen::Infinity>() : 0.0,
                p.g.lpNorm<Eigen::Infinity>()});
  const double residual = stationarity.lpNorm<Eigen::Infinity>();
  if (residual > tol * y_scale * std::max(1.0, p.H.lpNorm<Eigen::Infinity>()) * x_scale) {
    failure << "stationarity residual " << residual << "\n";
  }
  if (std::abs(r.objective - qp_objective(p, r.x)) > 1e-9 * std::max(1.0, std::abs(r.objective))) {
    failure << "objective " << r.objective << " != " << qp_objective(p, r.x) << "\n";
  }
  if (failure.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << failure.str();
}

}  // namespace foliate::testing
