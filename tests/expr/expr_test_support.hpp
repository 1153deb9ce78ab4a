#pragma once
// Shared helpers of the expression tests: the test scenes, random states,
// and the finite-difference checks every expression node and constraint row
// goes through:
//   Jacobian       vs central differences in q,
//   time partial   vs central differences in t,
//   velocity       vs J q̇ + ∂t and vs central differences along the motion,
//   bias           vs the second central difference along q(s) = q + s q̇,
//                  t(s) = t + s (q̈ = 0),
// and for velocity-level nodes: ∂v/∂q̇ vs differences in q̇, the bias vs
// the first difference of v along the same motion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "foliate/core/random.hpp"
#include "foliate/expr/constraint_set.hpp"
#include "foliate/expr/expression_evaluator.hpp"
#include "foliate/expr/expression_graph.hpp"
#include "foliate/expr/kinematic_state.hpp"
#include "foliate/scene/scene_loader.hpp"

namespace foliate::testing {

inline const std::string kDualScenePath =
    std::string(FOLIATE_SOURCE_DIR) + "/tests/data/scenes/expr_dual_arm.yaml";
inline const std::string kRegraspScenePath = std::string(FOLIATE_SOURCE_DIR) + "/scenes/regrasp.yaml";

inline const Scene& dual_scene() {
  static const Scene scene = load_scene(kDualScenePath);
  return scene;
}
inline const Scene& regrasp_scene() {
  static const Scene scene = load_scene(kRegraspScenePath);
  return scene;
}

/// Randomized counts from FOLIATE_TEST_COUNT / FOLIATE_TEST_SEED (gtest_main
/// owns the command line); the defaults keep each executable within a few
/// seconds in Release and well under a minute under ASan.
inline int test_count(int fallback) {
  const char* v = std::getenv("FOLIATE_TEST_COUNT");
  return v ? std::max(1, std::atoi(v)) : fallback;
}
inline std::uint64_t test_seed() {
  const char* v = std::getenv("FOLIATE_TEST_SEED");
  return v ? std::strtoull(v, nullptr, 10) : 20240705ULL;
}

struct TestState {
  VecX q, dq;
  double t = 0.0;
  std::vector<Attachment> attachments;
};

/// q uniform within the limits shrunk by 0.1 rad, q̇ uniform in [-1, 1]
/// rad/s, t in [0, 3] s, the attachments of `task` (or of the first task).
inline TestState random_state(const Scene& scene, Rng& rng, const std::string& task = "") {
  const RobotModel& model = scene.model;
  TestState s;
  s.q.resize(model.dof());
  s.dq.resize(model.dof());
  for (int i = 0; i < model.dof(); ++i) {
    const JointLimits& l = model.joint(model.joint_of_coordinate(i)).limits;
    const double lo = std::isfinite(l.lower) ? l.lower + 0.1 : -3.0;
    const double hi = std::isfinite(l.upper) ? l.upper - 0.1 : 3.0;
    s.q[i] = rng.uniform(lo, hi);
    s.dq[i] = rng.uniform(-1.0, 1.0);
  }
  s.t = rng.uniform(0.0, 3.0);
  const Task* tk = task.empty() ? &scene.tasks.front() : scene.find_task(task);
  if (tk == nullptr) throw std::runtime_error("no task " + task);
  s.attachments = tk->start.attachments;
  return s;
}

/// Log of a rotation (axis * angle).
inline Vec3 rotation_log(const Mat3& r) {
  const AngleAxis aa(r);
  return aa.angle() * aa.axis();
}

/// Evaluates graph nodes at any (q, q̇, t) for the difference checks.
class Probe {
 public:
  Probe(const ExpressionGraph& graph, const std::vector<int>& nodes, std::vector<Attachment> attachments)
      : graph_(graph),
        evaluator_(graph, nodes),
        data_(evaluator_),
        state_(graph.scene()),
        attachments_(std::move(attachments)) {}

  void at(const VecX& q, const VecX& dq, double t) {
    compute_kinematic_state(graph_.scene(), q, dq, t, attachments_, state_);
    evaluator_.evaluate(state_, data_);
  }
  const ExpressionEvaluator& evaluator() const { return evaluator_; }
  const ExpressionData& data() const { return data_; }
  const KinematicState& state() const { return state_; }

  /// Position-level value: scalar/vector components, or a frame.
  VecX value(int node) const {
    const ExprNode& n = graph_.node(node);
    if (n.shape == ExprShape::kScalar) return VecX::Constant(1, evaluator_.value(data_, ScalarExpr{node}));
    if (n.shape == ExprShape::kVector) return evaluator_.value(data_, VectorExpr{node});
    throw std::logic_error("value(): frame");
  }
  Iso3 frame(int node) const { return evaluator_.value(data_, FrameExpr{node}); }
  /// Velocity-level value (the velocity column).
  VecX rate_value(int node) const { return evaluator_.derivatives(data_, node).velocity; }
  ExprDerivatives derivatives(int node) const { return evaluator_.derivatives(data_, node); }

 private:
  const ExpressionGraph& graph_;
  ExpressionEvaluator evaluator_;
  ExpressionData data_;
  KinematicState state_;
  std::vector<Attachment> attachments_;
};

struct Tolerances {
  double jacobian = 2e-6;  // relative to 1 + |entry|
  double bias = 5e-5;      // relative to 1 + |entry|
  double fd_step = 1e-6;   // first differences
  double fd_step2 = 1e-4;  // second differences
};

inline void expect_close(const VecX& got, const VecX& want, double tol, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (Eigen::Index i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i], want[i], tol * (1.0 + std::abs(want[i]))) << what << " [" << i << "]";
  }
}

/// Checks the value derivatives of a position-level node against finite
/// differences at state s. Works for scalars, vectors and frames.
inline void check_position_node(const ExpressionGraph& graph, int node, const TestState& s,
                                const std::string& what, const Tolerances& tol = {}) {
  SCOPED_TRACE(what);
  Probe probe(graph, {node}, s.attachments);
  const bool is_frame = graph.node(node).shape == ExprShape::kFrame;
  const int m = tangent_size(graph.node(node).shape);
  const int dof = graph.dof();
  probe.at(s.q, s.dq, s.t);
  const ExprDerivatives d = probe.derivatives(node);
  const VecX x0 = is_frame ? VecX() : probe.value(node);
  const Iso3 f0 = is_frame ? probe.frame(node) : Iso3::Identity();

  // Difference of two evaluations (b - a), divided by `scale`: for frames the
  // position difference and the rotation log of R_b R_a^T.
  auto diff = [&](const VecX& xa, const Iso3& fa, const VecX& xb, const Iso3& fb, double scale) {
    VecX out(m);
    if (is_frame) {
      out.head<3>() = (fb.translation() - fa.translation()) / scale;
      out.tail<3>() = rotation_log(fb.linear() * fa.linear().transpose()) / scale;
    } else {
      out = (xb - xa) / scale;
    }
    return out;
  };
  auto sample = [&](const VecX& q, const VecX& dq, double t, VecX& x, Iso3& f) {
    probe.at(q, dq, t);
    if (is_frame) {
      f = probe.frame(node);
    } else {
      x = probe.value(node);
    }
  };

  VecX xa, xb;
  Iso3 fa, fb;
  const double h = tol.fd_step;
  // Jacobian.
  for (int i = 0; i < dof; ++i) {
    VecX qa = s.q, qb = s.q;
    qa[i] -= h;
    qb[i] += h;
    sample(qa, s.dq, s.t, xa, fa);
    sample(qb, s.dq, s.t, xb, fb);
    expect_close(d.jacobian.col(i), diff(xa, fa, xb, fb, 2.0 * h), tol.jacobian,
                 "jacobian column " + std::to_string(i));
  }
  // Time partial.
  sample(s.q, s.dq, s.t - h, xa, fa);
  sample(s.q, s.dq, s.t + h, xb, fb);
  expect_close(d.time_partial, diff(xa, fa, xb, fb, 2.0 * h), tol.jacobian, "time partial");
  // Velocity: consistency and along the motion.
  expect_close(d.velocity, d.jacobian * s.dq + d.time_partial, 1e-12, "velocity = J dq + dt");
  sample(s.q - h * s.dq, s.dq, s.t - h, xa, fa);
  sample(s.q + h * s.dq, s.dq, s.t + h, xb, fb);
  expect_close(d.velocity, diff(xa, fa, xb, fb, 2.0 * h), tol.jacobian, "velocity along the motion");
  // Bias: second difference along q(s) = q + s dq, t(s) = t + s.
  const double h2 = tol.fd_step2;
  sample(s.q - h2 * s.dq, s.dq, s.t - h2, xa, fa);
  sample(s.q + h2 * s.dq, s.dq, s.t + h2, xb, fb);
  VecX second(m);
  if (is_frame) {
    second.head<3>() = (fb.translation() - 2.0 * f0.translation() + fa.translation()) / (h2 * h2);
    // log(R(s) R(0)^T) = ω s + α s²/2 + O(s³): the sum over ±s is α s².
    second.tail<3>() = (rotation_log(fb.linear() * f0.linear().transpose()) +
                        rotation_log(fa.linear() * f0.linear().transpose())) /
                       (h2 * h2);
  } else {
    second = (xb - 2.0 * x0 + xa) / (h2 * h2);
  }
  expect_close(d.bias, second, tol.bias, "bias (second difference along the motion)");
}

/// Checks a velocity-level node (value in the velocity column): ∂v/∂q̇ by
/// differences in q̇, the bias by the first difference of v along the motion.
inline void check_rate_node(const ExpressionGraph& graph, int node, const TestState& s,
                            const std::string& what, const Tolerances& tol = {}) {
  SCOPED_TRACE(what);
  Probe probe(graph, {node}, s.attachments);
  const int dof = graph.dof();
  probe.at(s.q, s.dq, s.t);
  const ExprDerivatives d = probe.derivatives(node);
  const double h = tol.fd_step;
  for (int i = 0; i < dof; ++i) {
    VecX da = s.dq, db = s.dq;
    da[i] -= h;
    db[i] += h;
    probe.at(s.q, da, s.t);
    const VecX va = probe.rate_value(node);
    probe.at(s.q, db, s.t);
    const VecX vb = probe.rate_value(node);
    expect_close(d.jacobian.col(i), (vb - va) / (2.0 * h), tol.jacobian,
                 "dv/ddq column " + std::to_string(i));
  }
  // v is linear in dq: v(0) + M dq reproduces it.
  probe.at(s.q, VecX::Zero(dof), s.t);
  expect_close(d.velocity, probe.rate_value(node) + d.jacobian * s.dq, 1e-9, "v linear in dq");
  const double h1 = 1e-5;
  probe.at(s.q - h1 * s.dq, s.dq, s.t - h1);
  const VecX va = probe.rate_value(node);
  probe.at(s.q + h1 * s.dq, s.dq, s.t + h1);
  const VecX vb = probe.rate_value(node);
  expect_close(d.bias, (vb - va) / (2.0 * h1), tol.bias, "bias (difference of v along the motion)");
}

/// The rows of a set at a state, with row identities for matching.
struct RowSnapshot {
  std::vector<RowInfo> info;
  VecX value, time_partial, velocity, bias, lower, upper;
  MatX jacobian;
  int find(const RowInfo& r) const {
    for (std::size_t i = 0; i < info.size(); ++i) {
      if (info[i].constraint == r.constraint && info[i].row == r.row && info[i].distance == r.distance)
        return static_cast<int>(i);
    }
    return -1;
  }
};

inline RowSnapshot snapshot(const ConstraintSet& set, ConstraintData& data, const VecX& q, const VecX& dq,
                            double t, const std::vector<Attachment>& attachments) {
  evaluate(set, q, dq, t, attachments, data);
  const ConstraintRows& r = data.rows;
  RowSnapshot s;
  s.info.assign(r.info.begin(), r.info.begin() + r.count);
  s.value = r.value.head(r.count);
  s.time_partial = r.time_partial.head(r.count);
  s.velocity = r.velocity.head(r.count);
  s.bias = r.bias.head(r.count);
  s.lower = r.lower.head(r.count);
  s.upper = r.upper.head(r.count);
  s.jacobian = r.jacobian.topRows(r.count);
  return s;
}

/// Checks every row of a set against differences: position rows (J, ∂t, ġ,
/// and the bias except for distance rows, whose bias drops the
/// witness-sliding terms: signed_distance_expr_test checks it) and velocity
/// rows (∂v/∂q̇ and the bias). Rows that appear or vanish under a
/// perturbation (distance activation) are skipped for that column.
inline void check_rows(const ConstraintSet& set, const TestState& s, const std::string& what,
                       const Tolerances& tol = {}) {
  SCOPED_TRACE(what);
  ConstraintData data(set);
  const RowSnapshot r0 = snapshot(set, data, s.q, s.dq, s.t, s.attachments);
  const int dof = set.graph().dof();
  const double h = tol.fd_step;
  auto each = [&](const RowSnapshot& a, const RowSnapshot& b, const auto& fn) {
    for (std::size_t i = 0; i < r0.info.size(); ++i) {
      const int ia = a.find(r0.info[i]), ib = b.find(r0.info[i]);
      if (ia < 0 || ib < 0) continue;
      fn(i, ia, ib);
    }
  };
  auto name = [&](std::size_t i) { return set.row_name(r0.info[i]); };
  for (int c = 0; c < dof; ++c) {
    VecX qa = s.q, qb = s.q, da = s.dq, db = s.dq;
    qa[c] -= h;
    qb[c] += h;
    da[c] -= h;
    db[c] += h;
    const RowSnapshot a = snapshot(set, data, qa, s.dq, s.t, s.attachments);
    const RowSnapshot b = snapshot(set, data, qb, s.dq, s.t, s.attachments);
    const RowSnapshot va = snapshot(set, data, s.q, da, s.t, s.attachments);
    const RowSnapshot vb = snapshot(set, data, s.q, db, s.t, s.attachments);
    each(a, b, [&](std::size_t i, int ia, int ib) {
      if (r0.info[i].level != RowLevel::kPosition) return;
      const double fd = (b.value[ib] - a.value[ia]) / (2.0 * h);
      EXPECT_NEAR(r0.jacobian(static_cast<Eigen::Index>(i), c), fd, tol.jacobian * (1.0 + std::abs(fd)))
          << name(i) << " dq" << c;
    });
    each(va, vb, [&](std::size_t i, int ia, int ib) {
      if (r0.info[i].level != RowLevel::kVelocity) return;
      const double fd = (vb.value[ib] - va.value[ia]) / (2.0 * h);
      EXPECT_NEAR(r0.jacobian(static_cast<Eigen::Index>(i), c), fd, tol.jacobian * (1.0 + std::abs(fd)))
          << name(i) << " d(dq" << c << ")";
    });
  }
  {
    const RowSnapshot a = snapshot(set, data, s.q, s.dq, s.t - h, s.attachments);
    const RowSnapshot b = snapshot(set, data, s.q, s.dq, s.t + h, s.attachments);
    each(a, b, [&](std::size_t i, int ia, int ib) {
      if (r0.info[i].level != RowLevel::kPosition) return;
      const double fd = (b.value[ib] - a.value[ia]) / (2.0 * h);
      EXPECT_NEAR(r0.time_partial[static_cast<Eigen::Index>(i)], fd, tol.jacobian * (1.0 + std::abs(fd)))
          << name(i) << " dt";
    });
  }
  {
    const double h1 = 1e-5;
    const RowSnapshot a = snapshot(set, data, s.q - h1 * s.dq, s.dq, s.t - h1, s.attachments);
    const RowSnapshot b = snapshot(set, data, s.q + h1 * s.dq, s.dq, s.t + h1, s.attachments);
    each(a, b, [&](std::size_t i, int ia, int ib) {
      const double fd = (b.value[ib] - a.value[ia]) / (2.0 * h1);
      if (r0.info[i].level == RowLevel::kPosition) {
        EXPECT_NEAR(r0.velocity[static_cast<Eigen::Index>(i)], fd, tol.jacobian * (1.0 + std::abs(fd)))
            << name(i) << " velocity";
      } else {
        EXPECT_NEAR(r0.bias[static_cast<Eigen::Index>(i)], fd, tol.bias * (1.0 + std::abs(fd)))
            << name(i) << " bias";
      }
    });
  }
  {
    const double h2 = tol.fd_step2;
    const RowSnapshot a = snapshot(set, data, s.q - h2 * s.dq, s.dq, s.t - h2, s.attachments);
    const RowSnapshot b = snapshot(set, data, s.q + h2 * s.dq, s.dq, s.t + h2, s.attachments);
    each(a, b, [&](std::size_t i, int ia, int ib) {
      if (r0.info[i].level != RowLevel::kPosition || r0.info[i].distance) return;
      const double fd =
          (b.value[ib] - 2.0 * r0.value[static_cast<Eigen::Index>(i)] + a.value[ia]) / (h2 * h2);
      EXPECT_NEAR(r0.bias[static_cast<Eigen::Index>(i)], fd, tol.bias * (1.0 + std::abs(fd)))
          << name(i) << " bias";
    });
  }
}

}  // namespace foliate::testing
