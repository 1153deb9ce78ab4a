#pragma once
// Ipopt as the reference solver of the QP tests: the QpProblem as a TNLP
// (sparse triplets of the non-zeros of A and of the lower triangle of H),
// solved to tol 1e-10 by one IpoptApplication reused across problems.
// Header-only; include it from exactly one translation unit per test
// executable (it defines getrusage, below).
//
// Ipopt is slow on problems this small: 2-50 ms a solve, most of it not
// arithmetic. Two test-only measures make 1000 reference solves take a few
// seconds: (1) Ipopt 3.11 times each internal task with getrusage, a system
// call (~400 per iteration, ~1 us each here); this executable never reads
// Ipopt's timing statistics, so getrusage is replaced by one that reports
// zero. (2) MUMPS allocates and frees its work arrays at every
// factorisation; glibc's default thresholds hand them back to the kernel
// each time (brk/munmap and page faults), so the reference raises them.
#include <malloc.h>
#include <sys/resource.h>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <cmath>
#include <cstring>
#include <stdexcept>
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
  double objective = 0.0;
  int iterations = 0;
};

namespace detail {

class QpTnlp : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;

  QpTnlp(const QpProblem& problem, double infinity, IpoptQpSolution& out)
      : p_(problem), inf_(infinity), out_(out) {
    const int n = p_.variables();
    for (int j = 0; j < n; ++j) {
      for (int i = j; i < n; ++i) {
        if (p_.H(i, j) != 0.0) hess_.push_back({i, j});
      }
    }
    for (int i = 0; i < p_.rows(); ++i) {
      for (int j = 0; j < n; ++j) {
        if (p_.A(i, j) != 0.0) jac_.push_back({i, j});
      }
    }
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = p_.variables();
    m = p_.rows();
    nnz_jac_g = static_cast<Index>(jac_.size());
    nnz_h_lag = static_cast<Index>(hess_.size());
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index j = 0; j < n; ++j) {
      x_l[j] = side(p_.lb, j, -1.0);
      x_u[j] = side(p_.ub, j, 1.0);
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = side(p_.lbA, i, -1.0);
      g_u[i] = side(p_.ubA, i, 1.0);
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

  bool eval_f(Index n, const Number* x, bool, Number& value) override {
    const Eigen::Map<const VecX> v(x, n);
    value = 0.5 * v.dot(p_.H * v) + p_.g.dot(v);
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    const Eigen::Map<const VecX> v(x, n);
    Eigen::Map<VecX>(grad, n) = p_.H * v + p_.g;
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    if (m > 0) Eigen::Map<VecX>(g, m) = p_.A * Eigen::Map<const VecX>(x, n);
    return true;
  }

  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    for (std::size_t k = 0; k < jac_.size(); ++k) {
      if (values == nullptr) {
        rows[k] = jac_[k].first;
        cols[k] = jac_[k].second;
      } else {
        values[k] = p_.A(jac_[k].first, jac_[k].second);
      }
    }
    return true;
  }

  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index, Index* rows,
              Index* cols, Number* values) override {
    for (std::size_t k = 0; k < hess_.size(); ++k) {
      if (values == nullptr) {
        rows[k] = hess_[k].first;
        cols[k] = hess_[k].second;
      } else {
        values[k] = obj_factor * p_.H(hess_[k].first, hess_[k].second);
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*, const Number*,
                         Index, const Number*, const Number*, Number objective, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_.solved = status == Ipopt::SUCCESS;
    out_.x = Eigen::Map<const VecX>(x, n);
    out_.objective = objective;
  }

 private:
  // Absent sides as Ipopt's infinity (|value| >= 1e19).
  double side(const VecX& v, Index i, double direction) const {
    if (v.size() == 0) return direction * 2e19;
    const double value = v[i];
    return std::abs(value) >= inf_ ? direction * 2e19 : value;
  }

  const QpProblem& p_;
  double inf_;
  IpoptQpSolution& out_;
  std::vector<std::pair<int, int>> hess_;
  std::vector<std::pair<int, int>> jac_;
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
    app_->Options()->SetNumericValue("tol", 1e-10);
    app_->Options()->SetNumericValue("constr_viol_tol", 1e-10);
    app_->Options()->SetNumericValue("dual_inf_tol", 1e-10);
    app_->Options()->SetNumericValue("compl_inf_tol", 1e-10);
    // No relaxation of the bounds: the reference solves the stated problem.
    app_->Options()->SetNumericValue("bound_relax_factor", 0.0);
    app_->Options()->SetIntegerValue("max_iter", 3000);
    app_->Options()->SetStringValue("hessian_constant", "yes");
    app_->Options()->SetStringValue("jac_c_constant", "yes");
    app_->Options()->SetStringValue("jac_d_constant", "yes");
    // Mehrotra's predictor-corrector: Ipopt's mode for convex QPs (fewer iterations).
    app_->Options()->SetStringValue("mehrotra_algorithm", "yes");
    if (app_->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt failed to initialise");
  }

  IpoptQpSolution solve(const QpProblem& problem, double infinity = DenseQpSettings{}.infinity) {
    IpoptQpSolution out;
    Ipopt::SmartPtr<Ipopt::TNLP> tnlp = new detail::QpTnlp(problem, infinity, out);
    app_->OptimizeTNLP(tnlp);
    const Ipopt::SmartPtr<Ipopt::SolveStatistics> statistics = app_->Statistics();
    out.iterations = Ipopt::IsValid(statistics) ? statistics->IterationCount() : -1;
    return out;
  }

 private:
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
};

}  // namespace foliate::testing
