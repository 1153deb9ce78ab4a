#pragma once
// Dense convex QP for the control loop (seed ch. 4.2, eq. 4.6):
//
//   minimise  1/2 x^T H x + g^T x
//   subject to  lb <= x <= ub,  lbA <= A x <= ubA,
//
// H symmetric positive definite, tens of variables, up to a few hundred
// two-sided rows. Solved with the dual active-set method of Goldfarb and
// Idnani (Math. Programming 27, 1983): start from the unconstrained minimum
// (or from a warm working set), add the most violated constraint, drop
// constraints whose multiplier would turn negative. The factorisation
// J = L^-T Q (H = L L^T; L^-1 N = Q [R; 0] for the active normals N) is
// updated with Givens rotations on every add and drop; the start set of a
// solve is factored by one Householder QR, and J formed from it only once
// the working set changes. docs/qp.md has the method, its tolerances and
// the measured speed and accuracy.
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "foliate/core/types.hpp"

namespace foliate {

/// The data of one QP. Any of lb, ub, lbA, ubA may be empty (that side is
/// absent for every entry); entries with |value| >= DenseQpSettings::infinity
/// (or +-inf) are absent too. lb[i] == ub[i] (lbA[j] == ubA[j]) is an
/// equality. Only the sizes are fixed by the solver: a controller keeps one
/// QpProblem and refills it every cycle.
struct QpProblem {
  QpProblem() = default;
  /// n variables, m rows: H = I, g = 0, A = 0, every bound absent (+-inf).
  QpProblem(int n, int m);

  int variables() const { return static_cast<int>(g.size()); }
  int rows() const { return static_cast<int>(A.rows()); }

  MatX H;    // n x n, symmetric positive definite
  VecX g;    // n
  MatX A;    // m x n (m may be 0)
  VecX lb;   // n or empty
  VecX ub;   // n or empty
  VecX lbA;  // m or empty
  VecX ubA;  // m or empty
};

enum class QpStatus {
  kOptimal,              // x is the minimiser; multipliers satisfy the KKT conditions
  kInfeasible,           // the constraints contradict each other (or lb > ub somewhere)
  kMaxIterations,        // iteration cap reached: x is the last iterate (not feasible in general)
  kNotPositiveDefinite,  // H is not (numerically) positive definite
  kBadInput,             // NaN in the data, H not symmetric, a lower bound of +inf, ...: see reason()
};

const char* to_string(QpStatus status);

/// Where a bound or row stands in the working set.
enum class QpActivity : std::uint8_t {
  kInactive,
  kLower,     // at its lower side (multiplier >= 0)
  kUpper,     // at its upper side (multiplier <= 0)
  kEquality,  // lb == ub, held as an equality (multiplier of either sign)
};

struct QpResult {
  QpStatus status = QpStatus::kBadInput;
  VecX x;                       // n: the solution (or last iterate)
  VecX bound_multipliers;       // n: y_b
  VecX constraint_multipliers;  // m: y_A; H x + g = A^T y_A + y_b, y > 0 at a lower side, < 0 at an upper
  /// The working set at the end of the solve, the warm start of the next
  /// one. A caller may also write its own guess here before a warm solve.
  std::vector<QpActivity> bound_status;       // n
  std::vector<QpActivity> constraint_status;  // m
  double objective = 0.0;                     // 1/2 x^T H x + g^T x at x
  int iterations = 0;  // working-set changes (adds and drops) after the start set was factored
  int active = 0;      // size of the final working set

  /// Why the status is not kOptimal (empty for kOptimal). Stored in the
  /// result itself so that a solve never allocates.
  std::string_view reason() const { return std::string_view(reason_buffer.data()); }
  std::array<char, 160> reason_buffer{};
};

struct DenseQpSettings {
  int max_iterations = 1000;            // working-set changes per solve, >= 1
  double feasibility_tolerance = 1e-9;  // a row counts as violated beyond tol * max(1, |bound|), > 0
  double dependency_tolerance = 1e-11;  // a normal whose part outside the active span (H^-1 metric) is below
                                        // this fraction of its length counts as dependent, in (0, 1)
  double infinity = 1e20;               // bounds with |value| >= this are absent (qpOASES' convention), > 0
};

/// What the caller knows about this solve relative to the previous one.
struct QpSolveHints {
  /// Start from result.bound_status / result.constraint_status (the working
  /// set of the previous solve with the same result). Ignored when their
  /// sizes are not the problem's.
  bool warm_start = false;
  /// H is the matrix of the previous call: its factor is reused and H is not
  /// checked again. Ignored when there is no factor of this size yet.
  bool hessian_unchanged = false;
};

/// Goldfarb-Idnani dual active-set solver with its workspace. One per thread;
/// a solve allocates nothing once the solver and the result have seen the
/// problem's sizes.
class DenseQpSolver {
 public:
  /// Throws InputError for settings outside their ranges.
  explicit DenseQpSolver(const DenseQpSettings& settings = {});
  /// Also sizes the workspace for n variables and m rows.
  DenseQpSolver(int n, int m, const DenseQpSettings& settings = {});

  /// Solves `problem` into `result` and returns result.status. Expected
  /// outcomes (infeasible, non-PD H, NaN data, iteration cap) are statuses.
  /// Throws UsageError when the sizes of H, g, A and the bounds disagree.
  QpStatus solve(const QpProblem& problem, QpResult& result, const QpSolveHints& hints = {});

  const DenseQpSettings& settings() const { return settings_; }

 private:
  void resize(int n, int m);
  bool prepare_bounds(const QpProblem& problem, QpResult& result);
  bool check_data(const QpProblem& problem, QpResult& result);
  bool factor_hessian(const MatX& H, QpResult& result);
  // Constraint k: bound k (k < n) or row k - n, at side sign (+1: lower, -1: upper).
  double constraint_value(const QpProblem& problem, int k) const;
  void load_step_data(const QpProblem& problem, int k, double sign);  // d_ = J^T n+
  void start_column(const QpProblem& problem, int k, double sign, bool equality);
  void form_j_from_reflectors();
  void ensure_explicit_j();
  template <typename Vector>
  void apply_reflector(int j, Vector&& v) const;
  bool add_active(int k, double sign, bool equality, double multiplier);
  void drop_active(int position);
  void primal_dual_from_active(const QpProblem& problem);
  void refine_on_active_set(const QpProblem& problem);
  bool settle_on_active_set(const QpProblem& problem, int& iterations);
  void finish(const QpProblem& problem, QpResult& result, QpStatus status);

  DenseQpSettings settings_;
  int n_ = -1;
  int m_ = -1;
  bool factor_valid_ = false;
  bool hessian_diagonal_ = false;  // of the last factored H: J0 is diagonal too
  bool j_explicit_ = false;        // J_ formed; else J = J0 Q with Q as the reflectors in R_, tau_

  MatX J0_;  // L^-T of the last factored H (upper triangular)
  VecX j0_diagonal_;
  MatX L_;  // Cholesky factor scratch
  MatX J_;  // L^-T Q
  MatX R_;  // upper triangular, top-left q x q used
  VecX x_;
  VecX x_before_;                    // x before the final recomputation from the working set
  VecX d_;                           // J^T n+
  VecX z_;                           // primal step direction
  VecX r_;                           // dual step direction (first q entries)
  VecX u_;                           // multipliers of the active set (first q entries)
  VecX tau_;                         // Householder coefficients of the start set's factorisation
  VecX np_;                          // oriented normal of the constraint being added
  VecX work_;                        // n scratch
  VecX Ax_;                          // m
  VecX row_norm_;                    // m: |A_j|
  VecX lo_;                          // n + m: lower sides (-inf: absent)
  VecX hi_;                          // n + m
  int q_ = 0;                        // active set size
  std::vector<int> active_id_;       // n: constraint index per active position
  std::vector<double> active_sign_;  // n: +1 lower side, -1 upper side
  std::vector<char> active_eq_;      // n: held as an equality
  std::vector<int> position_;        // n + m: active position or -1
};

}  // namespace foliate
