#include "foliate/control/qp/dense_qp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <string>

#include "foliate/core/error.hpp"

namespace foliate {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// H counts as symmetric when |H_ij - H_ji| <= kSymmetryTolerance * max |H_kl|.
constexpr double kSymmetryTolerance = 1e-10;
// H counts as not positive definite when a Cholesky pivot falls below this
// fraction of its diagonal entry (a condition number beyond ~1e13 after
// scaling H to a unit diagonal).
constexpr double kPivotTolerance = 1e-13;
// Multipliers above -kMultiplierTolerance * max(1, max |u|) count as
// non-negative (rounding of a multiplier that is zero).
constexpr double kMultiplierTolerance = 1e-12;
// Active-row residuals above this fraction of the feasibility tolerance
// get a step of iterative refinement.
constexpr double kRefinementThreshold = 1e-3;

[[gnu::format(printf, 2, 3)]] void set_reason(QpResult& result, const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(result.reason_buffer.data(), result.reason_buffer.size(), format, args);
  va_end(args);
}

// Givens rotation (c, s) with [c s; -s c] [a; b] = [h; 0].
struct Givens {
  double c;
  double s;
  double h;
};
inline Givens make_givens(double a, double b) {
  double h = std::sqrt(a * a + b * b);
  if (!(h > 1e-150 && h < 1e150)) h = std::hypot(a, b);
  return {a / h, b / h, h};
}

// (x, y) <- (c x + s y, -s x + c y) elementwise over two columns.
inline void rotate_columns(double* x, double* y, Eigen::Index n, double c, double s) {
  for (Eigen::Index i = 0; i < n; ++i) {
    const double a = x[i];
    const double b = y[i];
    x[i] = c * a + s * b;
    y[i] = c * b - s * a;
  }
}

std::string size_text(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

}  // namespace

const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::kOptimal:
      return "optimal";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kMaxIterations:
      return "max_iterations";
    case QpStatus::kNotPositiveDefinite:
      return "not_positive_definite";
    case QpStatus::kBadInput:
      return "bad_input";
  }
  return "unknown";
}

QpProblem::QpProblem(int n, int m) {
  if (n < 0 || m < 0) {
    throw UsageError("QpProblem: sizes must not be negative, got n = " + std::to_string(n) +
                     ", m = " + std::to_string(m));
  }
  H = MatX::Identity(n, n);
  g = VecX::Zero(n);
  A = MatX::Zero(m, n);
  lb = VecX::Constant(n, -kInf);
  ub = VecX::Constant(n, kInf);
  lbA = VecX::Constant(m, -kInf);
  ubA = VecX::Constant(m, kInf);
}

DenseQpSolver::DenseQpSolver(const DenseQpSettings& settings) : settings_(settings) {
  const std::string source = "DenseQpSettings";
  if (settings_.max_iterations < 1) throw InputError(source, "max_iterations", "must be at least 1");
  if (!(settings_.feasibility_tolerance > 0.0) || !std::isfinite(settings_.feasibility_tolerance)) {
    throw InputError(
        source, "feasibility_tolerance",
        "must be a positive finite number, got " + std::to_string(settings_.feasibility_tolerance));
  }
  if (!(settings_.dependency_tolerance > 0.0 && settings_.dependency_tolerance < 1.0)) {
    throw InputError(source, "dependency_tolerance",
                     "must lie in (0, 1), got " + std::to_string(settings_.dependency_tolerance));
  }
  if (!(settings_.infinity > 0.0)) {
    throw InputError(source, "infinity", "must be positive, got " + std::to_string(settings_.infinity));
  }
}

DenseQpSolver::DenseQpSolver(int n, int m, const DenseQpSettings& settings) : DenseQpSolver(settings) {
  if (n < 0 || m < 0) {
    throw UsageError("DenseQpSolver: sizes must not be negative, got n = " + std::to_string(n) +
                     ", m = " + std::to_string(m));
  }
  resize(n, m);
}

void DenseQpSolver::resize(int n, int m) {
  n_ = n;
  m_ = m;
  factor_valid_ = false;
  J0_ = MatX::Zero(n, n);
  L_ = MatX::Zero(n, n);
  J_ = MatX::Zero(n, n);
  R_ = MatX::Zero(n, n);
  x_ = VecX::Zero(n);
  x_before_ = VecX::Zero(n);
  d_ = VecX::Zero(n);
  z_ = VecX::Zero(n);
  r_ = VecX::Zero(n);
  u_ = VecX::Zero(n + 1);
  tau_ = VecX::Zero(n);
  j0_diagonal_ = VecX::Zero(n);
  np_ = VecX::Zero(n);
  work_ = VecX::Zero(n);
  Ax_ = VecX::Zero(m);
  row_norm_ = VecX::Zero(m);
  lo_ = VecX::Zero(n + m);
  hi_ = VecX::Zero(n + m);
  q_ = 0;
  active_id_.assign(static_cast<std::size_t>(n), -1);
  active_sign_.assign(static_cast<std::size_t>(n), 0.0);
  active_eq_.assign(static_cast<std::size_t>(n), 0);
  position_.assign(static_cast<std::size_t>(n + m), -1);
}

// Bounds into lo_/hi_ (absent sides become -inf/+inf). Returns false (and
// sets the status) on NaN, a lower side of +inf / upper side of -inf
// (kBadInput), or a lower side above the upper one (kInfeasible).
bool DenseQpSolver::prepare_bounds(const QpProblem& problem, QpResult& result) {
  const double big = settings_.infinity;
  for (int k = 0; k < n_ + m_; ++k) {
    const bool is_bound = k < n_;
    const int i = is_bound ? k : k - n_;
    const VecX& lower = is_bound ? problem.lb : problem.lbA;
    const VecX& upper = is_bound ? problem.ub : problem.ubA;
    const char* lower_name = is_bound ? "lb" : "lbA";
    const char* upper_name = is_bound ? "ub" : "ubA";
    double lo = lower.size() == 0 ? -kInf : lower[i];
    double hi = upper.size() == 0 ? kInf : upper[i];
    if (std::isnan(lo) || std::isnan(hi)) {
      result.status = QpStatus::kBadInput;
      set_reason(result, "%s[%d] is NaN", std::isnan(lo) ? lower_name : upper_name, i);
      return false;
    }
    if (lo >= big) {
      result.status = QpStatus::kBadInput;
      set_reason(result, "%s[%d] = %g is +infinity: no x satisfies it", lower_name, i, lo);
      return false;
    }
    if (hi <= -big) {
      result.status = QpStatus::kBadInput;
      set_reason(result, "%s[%d] = %g is -infinity: no x satisfies it", upper_name, i, hi);
      return false;
    }
    if (lo <= -big) lo = -kInf;
    if (hi >= big) hi = kInf;
    if (lo > hi) {
      result.status = QpStatus::kInfeasible;
      set_reason(result, "%s[%d] = %.17g > %s[%d] = %.17g", lower_name, i, lo, upper_name, i, hi);
      return false;
    }
    lo_[k] = lo;
    hi_[k] = hi;
  }
  return true;
}

// g and A finite; row norms of A for the scaled choice of the violated row.
bool DenseQpSolver::check_data(const QpProblem& problem, QpResult& result) {
  for (int i = 0; i < n_; ++i) {
    if (!std::isfinite(problem.g[i])) {
      result.status = QpStatus::kBadInput;
      set_reason(result, "g[%d] = %g is not finite", i, problem.g[i]);
      return false;
    }
  }
  if (m_ == 0) return true;
  // Column by column: contiguous in Eigen's column-major A.
  row_norm_.setZero();
  for (int j = 0; j < n_; ++j) row_norm_ += problem.A.col(j).cwiseAbs2();
  row_norm_ = row_norm_.cwiseSqrt();
  if (!row_norm_.allFinite()) {
    for (int j = 0; j < n_; ++j) {
      for (int i = 0; i < m_; ++i) {
        if (!std::isfinite(problem.A(i, j))) {
          result.status = QpStatus::kBadInput;
          set_reason(result, "A(%d, %d) = %g is not finite", i, j, problem.A(i, j));
          return false;
        }
      }
    }
    // Finite entries whose squares overflow: the norms are only used to scale.
    for (int i = 0; i < m_; ++i) row_norm_[i] = problem.A.row(i).cwiseAbs().maxCoeff();
  }
  return true;
}

// H = L L^T (own loops: no allocation), J0 = L^-T.
bool DenseQpSolver::factor_hessian(const MatX& H, QpResult& result) {
  factor_valid_ = false;
  double max_abs = 0.0;
  for (int j = 0; j < n_; ++j) {
    for (int i = 0; i < n_; ++i) {
      if (!std::isfinite(H(i, j))) {
        result.status = QpStatus::kBadInput;
        set_reason(result, "H(%d, %d) = %g is not finite", i, j, H(i, j));
        return false;
      }
      max_abs = std::max(max_abs, std::abs(H(i, j)));
    }
  }
  for (int j = 0; j < n_; ++j) {
    for (int i = j + 1; i < n_; ++i) {
      if (std::abs(H(i, j) - H(j, i)) > kSymmetryTolerance * max_abs) {
        result.status = QpStatus::kBadInput;
        set_reason(result, "H is not symmetric: H(%d, %d) = %.17g, H(%d, %d) = %.17g", i, j, H(i, j), j, i,
                   H(j, i));
        return false;
      }
    }
  }
  for (int j = 0; j < n_; ++j) {
    // Pivot j is H_jj / (H^-1)_jj: compared with H_jj it is the reciprocal of
    // the condition number of H in the scaling of its diagonal, so a
    // diagonal H with entries 1e-8 and 1e8 passes and a singular one fails.
    const double pivot = H(j, j) - L_.row(j).head(j).squaredNorm();
    if (!(H(j, j) > 0.0) || !(pivot > kPivotTolerance * H(j, j))) {
      result.status = QpStatus::kNotPositiveDefinite;
      set_reason(result, "H is not positive definite: Cholesky pivot %d is %g, H(%d, %d) = %g", j, pivot, j,
                 j, H(j, j));
      return false;
    }
    const double ljj = std::sqrt(pivot);
    L_(j, j) = ljj;
    const int below = n_ - j - 1;
    if (below > 0) {
      auto column = L_.col(j).tail(below);
      column = H.col(j).tail(below);
      if (j > 0) column.noalias() -= L_.block(j + 1, 0, below, j) * L_.row(j).head(j).transpose();
      column /= ljj;
    }
  }
  // Column c of L^-T solves L^T y = e_c and is zero below row c.
  J0_.setZero();
  for (int c = 0; c < n_; ++c) {
    auto y = J0_.col(c).head(c + 1);
    y[c] = 1.0;
    L_.topLeftCorner(c + 1, c + 1).triangularView<Eigen::Lower>().transpose().solveInPlace(y);
  }
  hessian_diagonal_ = true;
  for (int j = 0; j < n_ && hessian_diagonal_; ++j) {
    for (int i = 0; i < n_; ++i) {
      if (i != j && H(i, j) != 0.0) {
        hessian_diagonal_ = false;
        break;
      }
    }
  }
  j0_diagonal_ = J0_.diagonal();
  factor_valid_ = true;
  return true;
}

// The start set is factored at once rather than added one Givens-updated
// constraint at a time (about half the arithmetic): Householder QR of
// M = J0^T N, one column per candidate (R_ holds R above its diagonal and
// the reflectors' essential parts below), skipping a candidate whose
// component outside the span of the accepted ones is below the dependency
// tolerance (the test of add_active); then J = J0 H_0 ... H_{q-1}.
void DenseQpSolver::start_column(const QpProblem& problem, int k, double sign, bool equality) {
  if (q_ == n_) return;
  const int q = q_;
  auto c = R_.col(q);
  if (hessian_diagonal_) {
    if (k < n_) {
      c.setZero();
      c[k] = sign * j0_diagonal_[k];
    } else {
      c = sign * problem.A.row(k - n_).transpose().cwiseProduct(j0_diagonal_);
    }
  } else if (k < n_) {
    c = sign * J0_.row(k).transpose();
  } else {
    np_ = sign * problem.A.row(k - n_).transpose();
    c.noalias() = J0_.transpose() * np_;
  }
  const double norm = c.norm();
  for (int j = 0; j < q; ++j) apply_reflector(j, c);
  const double outside = c.tail(n_ - q).norm();
  if (!(outside > settings_.dependency_tolerance * norm)) return;
  // Reflector mapping c[q..n) onto beta e_q (LAPACK's dlarfg convention).
  const double alpha = c[q];
  const double beta = alpha >= 0.0 ? -outside : outside;
  // Only an exactly zero tail is left alone: a tail below rounding of alpha
  // still has to move into J2 (it is all that separates nearly parallel
  // normals).
  if (q + 1 == n_ || c.tail(n_ - q - 1).squaredNorm() == 0.0) {
    tau_[q] = 0.0;
  } else {
    tau_[q] = (beta - alpha) / beta;
    c.tail(n_ - q - 1) /= alpha - beta;
    c[q] = beta;
  }
  active_id_[q] = k;
  active_sign_[q] = sign;
  active_eq_[q] = equality ? 1 : 0;
  u_[q] = 0.0;
  position_[k] = q;
  q_ = q + 1;
}

// v <- H_j v with H_j = I - tau_j [1; e_j] [1; e_j]^T acting on v[j..n).
template <typename Vector>
void DenseQpSolver::apply_reflector(int j, Vector&& v) const {
  if (tau_[j] == 0.0) return;
  const auto essential = R_.col(j).tail(n_ - j - 1);
  const double w = tau_[j] * (v[j] + essential.dot(v.tail(n_ - j - 1)));
  v[j] -= w;
  v.tail(n_ - j - 1) -= w * essential;
}

void DenseQpSolver::ensure_explicit_j() {
  if (j_explicit_) return;
  form_j_from_reflectors();
  j_explicit_ = true;
}

void DenseQpSolver::form_j_from_reflectors() {
  J_ = J0_;
  for (int j = 0; j < q_; ++j) {
    if (tau_[j] == 0.0) continue;
    const int len = n_ - j - 1;
    const auto v = R_.col(j).tail(len);
    z_ = J_.col(j);
    if (len > 0) z_.noalias() += J_.rightCols(len) * v;
    z_ *= tau_[j];
    J_.col(j) -= z_;
    if (len > 0) J_.rightCols(len).noalias() -= z_ * v.transpose();
  }
}

double DenseQpSolver::constraint_value(const QpProblem& problem, int k) const {
  return k < n_ ? x_[k] : problem.A.row(k - n_).dot(x_);
}

void DenseQpSolver::load_step_data(const QpProblem& problem, int k, double sign) {
  if (k < n_) {
    d_ = sign * J_.row(k).transpose();
  } else {
    np_ = sign * problem.A.row(k - n_).transpose();
    d_.noalias() = J_.transpose() * np_;
  }
}

// Adds constraint k (d_ = J^T n+ loaded) at position q: rotates d_[q+1..n)
// into d_[q] (columns of J alike) and appends d_[0..q] to R. Returns false,
// changing nothing, when the normal depends on the active ones.
bool DenseQpSolver::add_active(int k, double sign, bool equality, double multiplier) {
  const int q = q_;
  const double outside = d_.tail(n_ - q).norm();
  if (!(outside > settings_.dependency_tolerance * d_.norm())) return false;
  for (int j = n_ - 1; j > q; --j) {
    if (d_[j] == 0.0) continue;
    if (d_[j - 1] == 0.0) {
      // The rotation is a swap: no arithmetic, and no fill-in of a J that
      // is still sparse (a diagonal H with bounds added first).
      std::swap(d_[j - 1], d_[j]);
      J_.col(j - 1).swap(J_.col(j));
      continue;
    }
    const Givens G = make_givens(d_[j - 1], d_[j]);
    d_[j - 1] = G.h;
    d_[j] = 0.0;
    rotate_columns(J_.col(j - 1).data(), J_.col(j).data(), n_, G.c, G.s);
  }
  R_.col(q).head(q + 1) = d_.head(q + 1);
  active_id_[q] = k;
  active_sign_[q] = sign;
  active_eq_[q] = equality ? 1 : 0;
  u_[q] = multiplier;
  position_[k] = q;
  q_ = q + 1;
  return true;
}

// Removes the active constraint at `position`; Givens rotations on the rows
// of R bring it back to triangular form, the same on the columns of J.
void DenseQpSolver::drop_active(int position) {
  const int q = q_;
  position_[active_id_[position]] = -1;
  for (int c = position; c + 1 < q; ++c) R_.col(c).head(c + 2) = R_.col(c + 1).head(c + 2);
  for (int j = position; j + 1 < q; ++j) {
    const double b = R_(j + 1, j);
    if (b != 0.0) {
      const Givens G = make_givens(R_(j, j), b);
      R_(j, j) = G.h;
      R_(j + 1, j) = 0.0;
      for (int c = j + 1; c + 1 < q; ++c) {
        const double x = R_(j, c);
        const double y = R_(j + 1, c);
        R_(j, c) = G.c * x + G.s * y;
        R_(j + 1, c) = G.c * y - G.s * x;
      }
      rotate_columns(J_.col(j).data(), J_.col(j + 1).data(), n_, G.c, G.s);
    }
    active_id_[j] = active_id_[j + 1];
    active_sign_[j] = active_sign_[j + 1];
    active_eq_[j] = active_eq_[j + 1];
    u_[j] = u_[j + 1];
    position_[active_id_[j]] = j;
  }
  q_ = q - 1;
}

// x and u of the equality-constrained problem on the active set:
// x = J1 R^-T b - J2 J2^T g, u = R^-1 (R^-T b + J1^T g).
void DenseQpSolver::primal_dual_from_active(const QpProblem& problem) {
  const int q = q_;
  for (int i = 0; i < q; ++i) {
    const int k = active_id_[i];
    work_[i] = active_sign_[i] > 0.0 ? lo_[k] : -hi_[k];
  }
  auto y1 = work_.head(q);
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solveInPlace(y1);
  if (!j_explicit_) {
    // The same with J = J0 Q and Q kept as its reflectors: O(n q) instead
    // of forming J, which a warm start whose working set stays never needs.
    if (hessian_diagonal_) {
      z_ = problem.g.cwiseProduct(j0_diagonal_);
    } else {
      z_.noalias() = J0_.transpose() * problem.g;
    }
    for (int j = 0; j < q; ++j) apply_reflector(j, z_);  // z = Q^T J0^T g = J^T g
    r_.head(q) = y1;
    r_.tail(n_ - q) = -z_.tail(n_ - q);
    for (int j = q - 1; j >= 0; --j) apply_reflector(j, r_);
    if (hessian_diagonal_) {
      x_ = r_.cwiseProduct(j0_diagonal_);
    } else {
      x_.noalias() = J0_ * r_;
    }
    u_.head(q) = y1 + z_.head(q);
    R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(u_.head(q));
  } else {
    z_.noalias() = J_.transpose() * problem.g;
    r_.head(q) = y1;
    r_.tail(n_ - q) = -z_.tail(n_ - q);
    x_.noalias() = J_ * r_;
    u_.head(q) = y1 + z_.head(q);
    R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(u_.head(q));
  }
  refine_on_active_set(problem);
}

// One step of iterative refinement on the active rows. The formulas above
// are backward stable, but where R is ill-conditioned (normals nearly
// parallel in the H^-1 metric, badly scaled H) the active rows keep
// residuals: with res = b - N1^T x, y1 += R^-T res moves x by J1 R^-T res
// and u by R^-1 R^-T res; the part J2^T of x is untouched.
void DenseQpSolver::refine_on_active_set(const QpProblem& problem) {
  const int q = q_;
  if (q == 0) return;
  bool needed = false;
  for (int i = 0; i < q; ++i) {
    const int k = active_id_[i];
    const double b = active_sign_[i] > 0.0 ? lo_[k] : -hi_[k];
    work_[i] = b - active_sign_[i] * constraint_value(problem, k);
    // Residuals far below the feasibility tolerance are left as they are.
    needed = needed || std::abs(work_[i]) > kRefinementThreshold * settings_.feasibility_tolerance *
                                                std::max(1.0, std::abs(b));
  }
  if (!needed) return;
  auto delta = work_.head(q);
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solveInPlace(delta);
  if (j_explicit_) {
    x_.noalias() += J_.leftCols(q) * delta;
  } else {
    r_.head(q) = delta;
    r_.tail(n_ - q).setZero();
    for (int j = q - 1; j >= 0; --j) apply_reflector(j, r_);
    if (hessian_diagonal_) {
      x_ += r_.cwiseProduct(j0_diagonal_);
    } else {
      x_.noalias() += J0_ * r_;
    }
  }
  r_.head(q) = delta;
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
  u_.head(q) += r_.head(q);
}

// x and u from the working set, then the most negative inequality
// multiplier dropped until none is left (each drop counts as an iteration
// and re-solves on the smaller set). Multipliers within rounding of zero
// stay. Returns false at the iteration cap.
bool DenseQpSolver::settle_on_active_set(const QpProblem& problem, int& iterations) {
  for (;;) {
    primal_dual_from_active(problem);
    const double scale = q_ > 0 ? std::max(1.0, u_.head(q_).cwiseAbs().maxCoeff()) : 1.0;
    int worst = -1;
    double worst_u = -kMultiplierTolerance * scale;
    for (int i = 0; i < q_; ++i) {
      if (!active_eq_[i] && u_[i] < worst_u) {
        worst_u = u_[i];
        worst = i;
      }
    }
    if (worst < 0) break;
    if (iterations >= settings_.max_iterations) return false;
    ensure_explicit_j();
    drop_active(worst);
    ++iterations;
  }
  for (int i = 0; i < q_; ++i) {
    if (!active_eq_[i]) u_[i] = std::max(u_[i], 0.0);
  }
  return true;
}

void DenseQpSolver::finish(const QpProblem& problem, QpResult& result, QpStatus status) {
  result.status = status;
  if (status == QpStatus::kOptimal) result.reason_buffer[0] = '\0';
  result.x = x_;
  result.bound_multipliers.setZero();
  result.constraint_multipliers.setZero();
  std::fill(result.bound_status.begin(), result.bound_status.end(), QpActivity::kInactive);
  std::fill(result.constraint_status.begin(), result.constraint_status.end(), QpActivity::kInactive);
  for (int i = 0; i < q_; ++i) {
    const int k = active_id_[i];
    const double y = active_sign_[i] * u_[i];
    const QpActivity activity = active_eq_[i]           ? QpActivity::kEquality
                                : active_sign_[i] > 0.0 ? QpActivity::kLower
                                                        : QpActivity::kUpper;
    if (k < n_) {
      result.bound_multipliers[k] = y;
      result.bound_status[static_cast<std::size_t>(k)] = activity;
    } else {
      result.constraint_multipliers[k - n_] = y;
      result.constraint_status[static_cast<std::size_t>(k - n_)] = activity;
    }
  }
  work_.noalias() = problem.H * x_;
  result.objective = 0.5 * x_.dot(work_) + problem.g.dot(x_);
  result.active = q_;
}

QpStatus DenseQpSolver::solve(const QpProblem& problem, QpResult& result, const QpSolveHints& hints) {
  const Eigen::Index n = problem.g.size();
  const Eigen::Index m = problem.A.rows();
  if (problem.H.rows() != n || problem.H.cols() != n) {
    throw UsageError("DenseQpSolver::solve: H is " + size_text(problem.H.rows(), problem.H.cols()) +
                     ", g has " + std::to_string(n) + " entries");
  }
  if (m > 0 && problem.A.cols() != n) {
    throw UsageError("DenseQpSolver::solve: A is " + size_text(m, problem.A.cols()) + ", g has " +
                     std::to_string(n) + " entries");
  }
  const auto check_size = [](const VecX& v, Eigen::Index expected, const char* name) {
    if (v.size() != 0 && v.size() != expected) {
      throw UsageError(std::string("DenseQpSolver::solve: ") + name + " has " + std::to_string(v.size()) +
                       " entries, expected " + std::to_string(expected) + " (or none)");
    }
  };
  check_size(problem.lb, n, "lb");
  check_size(problem.ub, n, "ub");
  check_size(problem.lbA, m, "lbA");
  check_size(problem.ubA, m, "ubA");

  if (n != n_ || m != m_) resize(static_cast<int>(n), static_cast<int>(m));
  const bool warm = hints.warm_start && result.bound_status.size() == static_cast<std::size_t>(n) &&
                    result.constraint_status.size() == static_cast<std::size_t>(m);
  if (result.x.size() != n) result.x.resize(n);
  if (result.bound_multipliers.size() != n) result.bound_multipliers.resize(n);
  if (result.constraint_multipliers.size() != m) result.constraint_multipliers.resize(m);
  if (result.bound_status.size() != static_cast<std::size_t>(n)) {
    result.bound_status.assign(static_cast<std::size_t>(n), QpActivity::kInactive);
  }
  if (result.constraint_status.size() != static_cast<std::size_t>(m)) {
    result.constraint_status.assign(static_cast<std::size_t>(m), QpActivity::kInactive);
  }
  result.iterations = 0;
  result.reason_buffer[0] = '\0';

  // Early failures leave the working set in the result as it was (the next
  // cycle may still warm start from it); x and the multipliers are zero.
  const auto fail_early = [&]() {
    result.x.setZero();
    result.bound_multipliers.setZero();
    result.constraint_multipliers.setZero();
    result.objective = 0.0;
    result.active = 0;
    return result.status;
  };
  if (!prepare_bounds(problem, result) || !check_data(problem, result)) return fail_early();
  if (!(hints.hessian_unchanged && factor_valid_) && !factor_hessian(problem.H, result)) return fail_early();
  if (n_ == 0) {
    // No variables: every row is the number 0.
    q_ = 0;
    for (int i = 0; i < m_; ++i) {
      if (lo_[i] > settings_.feasibility_tolerance * std::max(1.0, std::abs(lo_[i])) ||
          hi_[i] < -settings_.feasibility_tolerance * std::max(1.0, std::abs(hi_[i]))) {
        set_reason(result, "row %d of a problem without variables asks 0 to lie in [%g, %g]", i, lo_[i],
                   hi_[i]);
        finish(problem, result, QpStatus::kInfeasible);
        return result.status;
      }
    }
    finish(problem, result, QpStatus::kOptimal);
    return result.status;
  }

  // Start set: every equality, then (warm) the previous working set.
  q_ = 0;
  std::fill(position_.begin(), position_.end(), -1);
  for (int k = 0; k < n_ + m_; ++k) {
    if (lo_[k] == hi_[k]) start_column(problem, k, 1.0, true);
  }
  if (warm) {
    for (int k = 0; k < n_ + m_; ++k) {
      if (lo_[k] == hi_[k]) continue;
      const QpActivity activity = k < n_ ? result.bound_status[static_cast<std::size_t>(k)]
                                         : result.constraint_status[static_cast<std::size_t>(k - n_)];
      if (activity == QpActivity::kLower && lo_[k] > -kInf) start_column(problem, k, 1.0, false);
      if (activity == QpActivity::kUpper && hi_[k] < kInf) start_column(problem, k, -1.0, false);
    }
  }
  j_explicit_ = false;  // formed when the working set first changes
  // Dual feasibility of the warm start.
  int iterations = 0;
  if (!settle_on_active_set(problem, iterations)) {
    result.iterations = iterations;
    set_reason(result, "iteration cap %d reached while dropping the warm start set",
               settings_.max_iterations);
    finish(problem, result, QpStatus::kMaxIterations);
    return result.status;
  }

  const double tol = settings_.feasibility_tolerance;
  const double max_row_norm = std::max(1.0, m_ > 0 ? row_norm_.maxCoeff() : 0.0);
  bool polished = false;
  for (;;) {
    // The most violated constraint outside the working set, violations
    // measured in x units (divided by the row norm).
    if (m_ > 0) Ax_.noalias() = problem.A * x_;
    int p = -1;
    double p_sign = 0.0;
    double worst = 0.0;
    for (int k = 0; k < n_ + m_; ++k) {
      if (position_[k] >= 0) continue;
      const double v = k < n_ ? x_[k] : Ax_[k - n_];
      const double norm = k < n_ ? 1.0 : row_norm_[k - n_];
      const double lo = lo_[k];
      const double hi = hi_[k];
      if (lo - v > tol * std::max(1.0, std::abs(lo))) {
        const double violation = norm > 0.0 ? (lo - v) / norm : kInf;
        if (violation > worst) {
          worst = violation;
          p = k;
          p_sign = 1.0;
        }
      } else if (v - hi > tol * std::max(1.0, std::abs(hi))) {
        const double violation = norm > 0.0 ? (v - hi) / norm : kInf;
        if (violation > worst) {
          worst = violation;
          p = k;
          p_sign = -1.0;
        }
      }
    }
    if (p < 0) {
      // Nothing violated. The steps x += t z keep the active constraints
      // only up to rounding (large steps along nearly dependent normals
      // drift most): x and u are recomputed from the working set once, and
      // checked again.
      // Without an explicit J no step was taken: x is the exact one.
      if (polished || !j_explicit_) break;
      polished = true;
      x_before_ = x_;
      const int before = iterations;
      if (!settle_on_active_set(problem, iterations)) {
        result.iterations = iterations;
        set_reason(result, "iteration cap %d reached", settings_.max_iterations);
        finish(problem, result, QpStatus::kMaxIterations);
        return result.status;
      }
      // |a . dx| <= |a| |dx|: a move far below the tolerance needs no check.
      if (iterations == before && max_row_norm * (x_ - x_before_).norm() <= 0.1 * tol) break;
      continue;
    }
    polished = false;
    ensure_explicit_j();

    const double rhs = p_sign > 0.0 ? lo_[p] : -hi_[p];
    const bool p_equality = lo_[p] == hi_[p];
    double u_plus = 0.0;
    for (;;) {
      if (iterations >= settings_.max_iterations) {
        result.iterations = iterations;
        set_reason(result, "iteration cap %d reached", settings_.max_iterations);
        finish(problem, result, QpStatus::kMaxIterations);
        return result.status;
      }
      load_step_data(problem, p, p_sign);
      const int q = q_;
      // z = J2 J2^T n+ (primal direction), r = R^-1 J1^T n+ (dual direction).
      const double outside = d_.tail(n_ - q).norm();
      const bool dependent = !(outside > settings_.dependency_tolerance * d_.norm());
      if (!dependent) z_.noalias() = J_.rightCols(n_ - q) * d_.tail(n_ - q);
      r_.head(q) = d_.head(q);
      R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
      // Partial step: the largest dual step that keeps the inequality
      // multipliers non-negative.
      double t1 = kInf;
      int drop = -1;
      for (int i = 0; i < q; ++i) {
        if (active_eq_[i] || !(r_[i] > 0.0)) continue;
        const double t = u_[i] / r_[i];
        if (t < t1) {
          t1 = t;
          drop = i;
        }
      }
      // Full step: the primal step that satisfies constraint p.
      const double slack = p_sign * constraint_value(problem, p) - rhs;
      const double t2 = dependent ? kInf : -slack / (outside * outside);
      const double t = std::min(t1, t2);
      if (t == kInf) {
        result.iterations = iterations;
        set_reason(result, "%s %d cannot be satisfied together with the %d constraints of the working set",
                   p < n_ ? "bound" : "row", p < n_ ? p : p - n_, q);
        finish(problem, result, QpStatus::kInfeasible);
        return result.status;
      }
      for (int i = 0; i < q; ++i) {
        u_[i] -= t * r_[i];
        if (!active_eq_[i] && u_[i] < 0.0) u_[i] = 0.0;
      }
      u_plus += t;
      if (!dependent) x_ += t * z_;
      ++iterations;
      if (t2 <= t1) {
        add_active(p, p_sign, p_equality, u_plus);
        break;
      }
      drop_active(drop);
    }
  }
  result.iterations = iterations;
  finish(problem, result, QpStatus::kOptimal);
  return result.status;
}

}  // namespace foliate
