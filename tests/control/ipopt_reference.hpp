#pragma once
// Ipopt as the reference solver of the QP tests. Header-only; include it
// from exactly one translation unit per test executable (it defines
// getrusage, below).
//
// Ipopt is slow on problems this small: a few ms a solve, little of it
// arithmetic, and MUMPS allocates two fixed 0.8 + 1.6 MB buffers in every
// solve of a linear system (dmumps_scatter_rhs), which costs milliseconds
// each under AddressSanitizer. So that 1000 reference solves take seconds
// (Release) and well under a minute (ASan):
//  - solve_batch() hands Ipopt several QPs at once as one separable QP
//    (block-diagonal H and A). Its KKT conditions are those of every block,
//    and Ipopt's termination test (scaled max-norms, tol 1e-12) bounds the
//    error of each block, so each block is solved as accurately as alone,
//    in one run of ~10-15 iterations instead of one run per QP.
//  - Ipopt 3.11 times each internal task with getrusage, a system call
//    (~400 per iteration, ~1 us each here); this executable never reads
//    Ipopt's timing statistics, so getrusage is replaced by one that reports
//    zero.
//  - glibc's default thresholds hand MUMPS's work arrays back to the kernel
//    after every factorisation (brk/munmap and page faults): raised.
#include <malloc.h>
#include <sys/resource.h>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>
#include <vector>

#include "foliate/control/qp/dense_qp.hpp"

extern "C" int getrusage(int, struct rusage* usage) noexcept {
  std::memset(usage, 0, sizeof(*usage));
  return 0;
}

namespace foliate::testing {

struct IpoptQpSolution {
  bool solved = false;  // Ipopt reported Solve_Succeeded
  VecX x;
  double objective = 0.0;  // 1/2 x^T H x + g^T x of this QP at x
  int iterations = 0;      // of the run that solved it
};

namespace detail {

// The QPs of a batch side by side: variables and rows of block b start at
// var_offset_[b] and row_offset_[b].
class QpBatchTnlp : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;

  QpBatchTnlp(const std::vector<const QpProblem*>& problems, double infinity,
              std::vector<IpoptQpSolution>& out)
      : problems_(problems), inf_(infinity), out_(out) {
    int n = 0;
    int m = 0;
    for (const QpProblem* p : problems_) {
      var_offset_.push_back(n);
      row_offset_.push_back(m);
      for (int j = 0; j < p->variables(); ++j) {
        for (int i = j; i < p->variables(); ++i) {
          if (p->H(i, j) != 0.0) hess_.push_back({n + i, n + j, p->H(i, j)});
        }
      }
      for (int i = 0; i < p->rows(); ++i) {
        for (int j = 0; j < p->variables(); ++j) {
          if (p->A(i, j) != 0.0) jac_.push_back({m + i, n + j, p->A(i, j)});
        }
      }
      n += p->variables();
      m += p->rows();
    }
    n_ = n;
    m_ = m;
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = n_;
    m = m_;
    nnz_jac_g = static_cast<Index>(jac_.size());
    nnz_h_lag = static_cast<Index>(hess_.size());
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    for (std::size_t b = 0; b < problems_.size(); ++b) {
      const QpProblem& p = *problems_[b];
      for (int j = 0; j < p.variables(); ++j) {
        x_l[var_offset_[b] + j] = side(p.lb, j, -1.0);
        x_u[var_offset_[b] + j] = side(p.ub, j, 1.0);
      }
      for (int i = 0; i < p.rows(); ++i) {
        g_l[row_offset_[b] + i] = side(p.lbA, i, -1.0);
        g_u[row_offset_[b] + i] = side(p.ubA, i, 1.0);
      }
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    if (init_x) {
      for (Index j = 0; j < n; ++j) x[j] = 0.0;
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& value) override {
    value = 0.0;
    for (std::size_t b = 0; b < problems_.size(); ++b) value += block_objective(b, x);
    return true;
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    for (std::size_t b = 0; b < problems_.size(); ++b) {
      const QpProblem& p = *problems_[b];
      const Eigen::Map<const VecX> v(x + var_offset_[b], p.variables());
      Eigen::Map<VecX>(grad + var_offset_[b], p.variables()) = p.H * v + p.g;
    }
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    for (std::size_t b = 0; b < problems_.size(); ++b) {
      const QpProblem& p = *problems_[b];
      if (p.rows() == 0) continue;
      Eigen::Map<VecX>(g + row_offset_[b], p.rows()) =
          p.A * Eigen::Map<const VecX>(x + var_offset_[b], p.variables());
    }
    return true;
  }

  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    fill(jac_, rows, cols, values, 1.0);
    return true;
  }

  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index, Index* rows,
              Index* cols, Number* values) override {
    fill(hess_, rows, cols, values, obj_factor);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index, const Number* x, const Number*, const Number*,
                         Index, const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_.assign(problems_.size(), IpoptQpSolution{});
    for (std::size_t b = 0; b < problems_.size(); ++b) {
      out_[b].solved = status == Ipopt::SUCCESS;
      out_[b].x = Eigen::Map<const VecX>(x + var_offset_[b], problems_[b]->variables());
      out_[b].objective = block_objective(b, x);
    }
  }

 private:
  struct Entry {
    int row;
    int col;
    double value;
  };

  static void fill(const std::vector<Entry>& entries, Index* rows, Index* cols, Number* values,
                   double factor) {
    for (std::size_t k = 0; k < entries.size(); ++k) {
      if (values == nullptr) {
        rows[k] = entries[k].row;
        cols[k] = entries[k].col;
      } else {
        values[k] = factor * entries[k].value;
      }
    }
  }

  double block_objective(std::size_t b, const Number* x) const {
    const QpProblem& p = *problems_[b];
    const Eigen::Map<const VecX> v(x + var_offset_[b], p.variables());
    return 0.5 * v.dot(p.H * v) + p.g.dot(v);
  }

  // Absent sides as Ipopt's infinity (|value| >= 1e19).
  double side(const VecX& v, int i, double direction) const {
    if (v.size() == 0) return direction * 2e19;
    const double value = v[i];
    return std::abs(value) >= inf_ ? direction * 2e19 : value;
  }

  const std::vector<const QpProblem*>& problems_;
  double inf_;
  std::vector<IpoptQpSolution>& out_;
  std::vector<int> var_offset_;
  std::vector<int> row_offset_;
  int n_ = 0;
  int m_ = 0;
  std::vector<Entry> hess_;  // lower triangle
  std::vector<Entry> jac_;
};

}  // namespace detail

class IpoptQpReference {
 public:
  IpoptQpReference() : app_(IpoptApplicationFactory()) {
#if defined(__GLIBC__)
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
#endif
    app_->Options()->SetIntegerValue("print_level", 0);
    app_->Options()->SetStringValue("sb", "yes");
    // Tighter than the 1e-6 the tests ask for by far: at 1e-10 Ipopt's own x
    // is off by up to ~8e-7 where H has eigenvalues of 1e-3 (the control
    // weights), at 1e-12 by ~2e-8.
    app_->Options()->SetNumericValue("tol", 1e-12);
    app_->Options()->SetNumericValue("constr_viol_tol", 1e-12);
    app_->Options()->SetNumericValue("dual_inf_tol", 1e-12);
    app_->Options()->SetNumericValue("compl_inf_tol", 1e-12);
    // No relaxation of the bounds: the reference solves the stated problem.
    app_->Options()->SetNumericValue("bound_relax_factor", 0.0);
    app_->Options()->SetIntegerValue("max_iter", 200);
    app_->Options()->SetStringValue("hessian_constant", "yes");
    app_->Options()->SetStringValue("jac_c_constant", "yes");
    app_->Options()->SetStringValue("jac_d_constant", "yes");
    // Mehrotra's predictor-corrector: Ipopt's mode for convex QPs.
    app_->Options()->SetStringValue("mehrotra_algorithm", "yes");
    // Iterative refinement only where the residual asks for it.
    app_->Options()->SetIntegerValue("min_refinement_steps", 0);
    if (app_->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt failed to initialise");
  }

  /// The QPs as one separable problem; one solution per QP, in order. When
  /// Ipopt does not converge on the batch (one hard block holds up all),
  /// each QP is solved alone.
  std::vector<IpoptQpSolution> solve_batch(const std::vector<const QpProblem*>& problems,
                                           double infinity = DenseQpSettings{}.infinity) {
    std::vector<IpoptQpSolution> out = optimize(problems, infinity);
    if (problems.size() > 1 && !out.front().solved) {
      for (std::size_t b = 0; b < problems.size(); ++b) out[b] = optimize({problems[b]}, infinity).front();
    }
    return out;
  }

  IpoptQpSolution solve(const QpProblem& problem, double infinity = DenseQpSettings{}.infinity) {
    return solve_batch({&problem}, infinity).front();
  }

  /// Ipopt runs so far and the most iterations one took.
  int runs() const { return runs_; }
  int max_iterations() const { return max_iterations_; }

 private:
  std::vector<IpoptQpSolution> optimize(const std::vector<const QpProblem*>& problems, double infinity) {
    std::vector<IpoptQpSolution> out(problems.size());
    Ipopt::SmartPtr<Ipopt::TNLP> tnlp = new detail::QpBatchTnlp(problems, infinity, out);
    app_->OptimizeTNLP(tnlp);
    const Ipopt::SmartPtr<Ipopt::SolveStatistics> statistics = app_->Statistics();
    const int iterations = Ipopt::IsValid(statistics) ? statistics->IterationCount() : -1;
    for (IpoptQpSolution& s : out) s.iterations = iterations;
    ++runs_;
    max_iterations_ = std::max(max_iterations_, iterations);
    return out;
  }

  int runs_ = 0;
  int max_iterations_ = 0;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
};

}  // namespace foliate::testing
