#include "foliate/expr/expression_evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "foliate/core/error.hpp"
#include "foliate/expr/internal/distance_row.hpp"
#include "foliate/scene/signed_distance.hpp"

namespace foliate {
namespace {

using RowMat3 = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;
using Rows3 = Eigen::Map<RowMat3>;
using CRows3 = Eigen::Map<const RowMat3>;
using RowVec = Eigen::Matrix<double, 1, Eigen::Dynamic>;
using Row = Eigen::Map<RowVec>;
using CRow = Eigen::Map<const RowVec>;

Mat3 skew(const Vec3& v) {
  Mat3 k;
  k << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return k;
}

// Column `col` of a 3-row block.
Vec3 col3(const double* b, int cols, int col) { return {b[col], b[cols + col], b[2 * cols + col]}; }
void add_col3(double* b, int cols, int col, const Vec3& v) {
  b[col] += v.x();
  b[cols + col] += v.y();
  b[2 * cols + col] += v.z();
}
void set_col3(double* b, int cols, int col, const Vec3& v) {
  b[col] = v.x();
  b[cols + col] = v.y();
  b[2 * cols + col] = v.z();
}

// Derivative block of the frame T_world_carrier * offset, where
// r = R_carrier * offset.translation() (world): the frame's origin is the
// carrier point at r from the carrier origin, its rotation turns with the
// carrier. `y` is 6 x cols (linear rows, then angular).
void carrier_block(const Scene& scene, const KinematicState& state, const Carrier& carrier, const Vec3& r,
                   double* y, int cols, int dof) {
  std::fill(y, y + 6 * cols, 0.0);
  const int tc = dof, vc = dof + 1, bc = dof + 2;
  double* ang = y + 3 * cols;
  switch (carrier.kind) {
    case CarrierKind::kWorld:
      return;
    case CarrierKind::kLink: {
      const RobotModel& model = scene.model;
      const auto l = static_cast<std::size_t>(carrier.index);
      const Vec3 x = state.robot.link_poses[l].translation() + r;
      for (int qi : model.support(carrier.index)) {
        const auto j = static_cast<std::size_t>(model.joint_of_coordinate(qi));
        const Vec3& a = state.robot.joint_axes[j];
        if (model.joints()[j].type == JointType::kPrismatic) {
          set_col3(y, cols, qi, a);
        } else {
          set_col3(y, cols, qi, a.cross(x - state.robot.joint_origins[j]));
          set_col3(ang, cols, qi, a);
        }
      }
      const Vec3& w = state.link_angular_velocity[l];
      const Vec3 wxr = w.cross(r);
      set_col3(y, cols, vc, state.link_velocity[l] + wxr);
      set_col3(ang, cols, vc, w);
      set_col3(
          y, cols, bc,
          state.link_bias_acceleration[l] + state.link_bias_angular_acceleration[l].cross(r) + w.cross(wxr));
      set_col3(ang, cols, bc, state.link_bias_angular_acceleration[l]);
      return;
    }
    case CarrierKind::kMovingFrame: {
      // The twist and acceleration as the kinematic state holds them: the
      // scene's, or set from outside (set_moving_frame_motion: a tracked
      // obstacle).
      const auto m = static_cast<std::size_t>(carrier.index);
      const Vec3& w = state.moving_frame_angular_velocities[m];
      const Vec3 wxr = w.cross(r);
      const Vec3 v = state.moving_frame_velocities[m] + wxr;
      set_col3(y, cols, tc, v);
      set_col3(ang, cols, tc, w);
      set_col3(y, cols, vc, v);
      set_col3(ang, cols, vc, w);
      set_col3(y, cols, bc, state.moving_frame_accelerations[m] + w.cross(wxr));
      return;
    }
  }
}

}  // namespace

ExpressionData::ExpressionData(const ExpressionEvaluator& ev)
    : scalars_(ev.scalar_count_, 0.0),
      frames_(ev.frame_count_, Iso3::Identity()),
      blocks_(ev.block_size_, 0.0),
      value_stamp_(ev.slots_.size(), 0),
      block_stamp_(ev.slots_.size(), 0),
      owner_(&ev) {
  // Constants: values once, derivative blocks stay zero.
  for (const auto& s : ev.slots_) {
    const ExprNode& n = ev.graph_.nodes()[static_cast<std::size_t>(s.node)];
    if (n.op != ExprOp::kConstant) continue;
    switch (n.shape) {
      case ExprShape::kScalar:
        scalars_[static_cast<std::size_t>(s.value)] = n.c;
        break;
      case ExprShape::kVector:
        for (int i = 0; i < 3; ++i) scalars_[static_cast<std::size_t>(s.value + i)] = n.vector[i];
        break;
      case ExprShape::kFrame:
        frames_[static_cast<std::size_t>(s.value)] = n.frame;
        break;
    }
  }
}

ExpressionEvaluator::ExpressionEvaluator(const ExpressionGraph& graph, const std::vector<int>& nodes,
                                         const std::vector<int>& lazy_leaves)
    : graph_(graph), dof_(graph.dof()) {
  const int n_nodes = graph.size();
  std::vector<char> eager(static_cast<std::size_t>(n_nodes), 0),
      planned(static_cast<std::size_t>(n_nodes), 0);
  std::vector<int> stack;
  for (int id : nodes) {
    graph.node(id);  // range check
    stack.push_back(id);
  }
  while (!stack.empty()) {
    const int id = stack.back();
    stack.pop_back();
    if (eager[static_cast<std::size_t>(id)]) continue;
    eager[static_cast<std::size_t>(id)] = planned[static_cast<std::size_t>(id)] = 1;
    for (int input : graph.nodes()[static_cast<std::size_t>(id)].inputs) {
      if (input >= 0) stack.push_back(input);
    }
  }
  for (int id : lazy_leaves) {
    const ExprNode& n = graph.node(id);
    if (n.op != ExprOp::kCarrierFrame && n.op != ExprOp::kObjectFrame) {
      throw UsageError("ExpressionEvaluator: lazy node " + std::to_string(id) + " is not a frame leaf");
    }
    planned[static_cast<std::size_t>(id)] = 1;
  }
  slot_of_.assign(static_cast<std::size_t>(n_nodes), -1);
  const int cols = columns();
  // Node ids are topological (inputs are made first): ascending id order is
  // an evaluation order.
  for (int id = 0; id < n_nodes; ++id) {
    if (!planned[static_cast<std::size_t>(id)]) continue;
    const ExprNode& n = graph.nodes()[static_cast<std::size_t>(id)];
    Slot s;
    s.node = id;
    if (!n.rate) {
      if (n.shape == ExprShape::kFrame) {
        s.value = static_cast<int>(frame_count_++);
      } else {
        s.value = static_cast<int>(scalar_count_);
        scalar_count_ += static_cast<std::size_t>(value_size(n.shape));
      }
    }
    s.block = static_cast<int>(block_size_);
    block_size_ += static_cast<std::size_t>(tangent_size(n.shape) * cols);
    slot_of_[static_cast<std::size_t>(id)] = static_cast<int>(slots_.size());
    if (eager[static_cast<std::size_t>(id)] && n.op != ExprOp::kConstant) {
      order_.push_back(id);
      eager_slots_.push_back(static_cast<int>(slots_.size()));
    }
    slots_.push_back(s);
  }
}

void ExpressionEvaluator::check(const KinematicState& state, const ExpressionData& data) const {
  if (data.owner_ != this)
    throw UsageError("ExpressionEvaluator: ExpressionData was made for another evaluator");
  if (!state.valid || state.q.size() != dof_ ||
      state.link_velocity.size() != graph_.scene().model.links().size() ||
      state.object_carriers.size() != graph_.scene().objects.size()) {
    throw UsageError("ExpressionEvaluator: the KinematicState is not computed for this scene");
  }
}

void ExpressionEvaluator::evaluate(const KinematicState& state, ExpressionData& data) const {
  check(state, data);
  ++data.cycle_;
  for (int s : eager_slots_) evaluate_node(state, data, s);
}

void ExpressionEvaluator::evaluate_leaf_value(const KinematicState& state, ExpressionData& data,
                                              int slot) const {
  const Slot& s = slots_[static_cast<std::size_t>(slot)];
  const ExprNode& n = graph_.nodes()[static_cast<std::size_t>(s.node)];
  Iso3& out = data.frames_[static_cast<std::size_t>(s.value)];
  if (n.op == ExprOp::kObjectFrame) {
    const auto o = static_cast<std::size_t>(n.index);
    out = carrier_pose(state, state.object_carriers[o]) * (state.object_offsets[o] * n.frame);
  } else {
    out = carrier_pose(state, n.carrier) * n.frame;
  }
  data.value_stamp_[static_cast<std::size_t>(slot)] = data.cycle_;
}

const Iso3& ExpressionEvaluator::leaf_pose(const KinematicState& state, ExpressionData& data,
                                           int slot) const {
  const Slot& s = slots_.at(static_cast<std::size_t>(slot));
  if (data.value_stamp_[static_cast<std::size_t>(slot)] != data.cycle_)
    evaluate_leaf_value(state, data, slot);
  return data.frames_[static_cast<std::size_t>(s.value)];
}

const double* ExpressionEvaluator::leaf_block(const KinematicState& state, ExpressionData& data,
                                              int slot) const {
  const Slot& s = slots_.at(static_cast<std::size_t>(slot));
  if (data.block_stamp_[static_cast<std::size_t>(slot)] != data.cycle_) evaluate_node(state, data, slot);
  return data.blocks_.data() + s.block;
}

void ExpressionEvaluator::evaluate_node(const KinematicState& state, ExpressionData& data, int slot) const {
  const Slot& s = slots_[static_cast<std::size_t>(slot)];
  const ExprNode& n = graph_.nodes()[static_cast<std::size_t>(s.node)];
  const int cols = columns();
  const int dof = dof_;
  const int tc = dof, vc = dof + 1, bc = dof + 2;
  double* y = data.blocks_.data() + s.block;
  double* yv = s.value >= 0 && n.shape != ExprShape::kFrame ? data.scalars_.data() + s.value : nullptr;
  const int m = tangent_size(n.shape);
  data.block_stamp_[static_cast<std::size_t>(slot)] = data.cycle_;

  auto input_slot = [&](int k) -> const Slot& {
    return slots_[static_cast<std::size_t>(slot_of_[static_cast<std::size_t>(n.inputs[k])])];
  };
  auto in_block = [&](int k) -> const double* { return data.blocks_.data() + input_slot(k).block; };
  auto in_scalar = [&](int k) -> const double* { return data.scalars_.data() + input_slot(k).value; };
  auto in_frame = [&](int k) -> const Iso3& {
    return data.frames_[static_cast<std::size_t>(input_slot(k).value)];
  };
  auto in_vec = [&](int k) -> Vec3 {
    const double* v = in_scalar(k);
    return {v[0], v[1], v[2]};
  };

  switch (n.op) {
    case ExprOp::kConstant:
      return;
    case ExprOp::kTime:
      yv[0] = state.time;
      std::fill(y, y + cols, 0.0);
      y[tc] = 1.0;
      y[vc] = 1.0;
      return;
    case ExprOp::kJointPosition:
      yv[0] = state.q[n.index];
      std::fill(y, y + cols, 0.0);
      y[n.index] = 1.0;
      y[vc] = state.dq[n.index];
      return;
    case ExprOp::kCarrierFrame:
    case ExprOp::kObjectFrame: {
      if (data.value_stamp_[static_cast<std::size_t>(slot)] != data.cycle_)
        evaluate_leaf_value(state, data, slot);
      Carrier carrier = n.carrier;
      Vec3 offset = n.frame.translation();
      if (n.op == ExprOp::kObjectFrame) {
        const auto o = static_cast<std::size_t>(n.index);
        carrier = state.object_carriers[o];
        offset = state.object_offsets[o] * n.frame.translation();
      }
      const Vec3 r = carrier_pose(state, carrier).linear() * offset;
      carrier_block(graph_.scene(), state, carrier, r, y, cols, dof);
      return;
    }
    case ExprOp::kAdd:
    case ExprOp::kSub: {
      const double* a = in_block(0);
      const double* b = in_block(1);
      const int len = m * cols;
      if (n.op == ExprOp::kAdd) {
        for (int i = 0; i < len; ++i) y[i] = a[i] + b[i];
      } else {
        for (int i = 0; i < len; ++i) y[i] = a[i] - b[i];
      }
      if (yv) {
        const double* va = in_scalar(0);
        const double* vb = in_scalar(1);
        for (int i = 0; i < m; ++i) yv[i] = n.op == ExprOp::kAdd ? va[i] + vb[i] : va[i] - vb[i];
      }
      return;
    }
    case ExprOp::kAffine: {
      const double* a = in_block(0);
      for (int i = 0; i < m * cols; ++i) y[i] = n.k * a[i];
      if (yv) {
        const double* va = in_scalar(0);
        if (m == 1) {
          yv[0] = n.k * va[0] + n.c;
        } else {
          for (int i = 0; i < 3; ++i) yv[i] = n.k * va[i] + n.vector[i];
        }
      }
      return;
    }
    case ExprOp::kComponent: {
      const double* a = in_block(0) + n.index * cols;
      std::copy(a, a + cols, y);
      if (yv) yv[0] = in_scalar(0)[n.index];
      return;
    }
    case ExprOp::kSubvector: {
      const double* a = in_block(0) + n.index * cols;
      std::copy(a, a + 3 * cols, y);
      if (yv) {
        const Vec3 p = in_frame(0).translation();
        for (int i = 0; i < 3; ++i) yv[i] = p[i];
      }
      return;
    }
    case ExprOp::kMul: {
      const double a = in_scalar(0)[0], b = in_scalar(1)[0];
      const double* A = in_block(0);
      const double* B = in_block(1);
      const double da = A[vc], db = B[vc];
      for (int i = 0; i < cols; ++i) y[i] = b * A[i] + a * B[i];
      y[bc] += 2.0 * da * db;
      yv[0] = a * b;
      return;
    }
    case ExprOp::kDiv: {
      const double a = in_scalar(0)[0], b = in_scalar(1)[0];
      const double* A = in_block(0);
      const double* B = in_block(1);
      const double da = A[vc], db = B[vc];
      const double ib = 1.0 / b, f = a * ib * ib;
      for (int i = 0; i < cols; ++i) y[i] = ib * A[i] - f * B[i];
      y[bc] += -2.0 * da * db * ib * ib + 2.0 * f * ib * db * db;
      yv[0] = a * ib;
      return;
    }
    case ExprOp::kSqrt: {
      const double a = in_scalar(0)[0];
      const double* A = in_block(0);
      const double r = std::sqrt(a);
      const double g = 0.5 / r;
      for (int i = 0; i < cols; ++i) y[i] = g * A[i];
      y[bc] += -A[vc] * A[vc] / (4.0 * r * r * r);
      yv[0] = r;
      return;
    }
    case ExprOp::kSin:
    case ExprOp::kCos: {
      const double a = in_scalar(0)[0];
      const double* A = in_block(0);
      const double s = std::sin(a), c = std::cos(a);
      // d sin = cos, d² sin = -sin; d cos = -sin, d² cos = -cos.
      const double g = n.op == ExprOp::kSin ? c : -s;
      const double h = n.op == ExprOp::kSin ? -s : -c;
      for (int i = 0; i < cols; ++i) y[i] = g * A[i];
      y[bc] += h * A[vc] * A[vc];
      yv[0] = n.op == ExprOp::kSin ? s : c;
      return;
    }
    case ExprOp::kAtan2: {
      const double a = in_scalar(0)[0], b = in_scalar(1)[0];  // atan2(a, b): a ~ y, b ~ x
      const double* A = in_block(0);
      const double* B = in_block(1);
      const double r2 = a * a + b * b;
      if (r2 > 0.0) {
        const double ir2 = 1.0 / r2;
        for (int i = 0; i < cols; ++i) y[i] = ir2 * (b * A[i] - a * B[i]);
        const double da = A[vc], db = B[vc];
        y[bc] +=
            ir2 * ir2 * (-2.0 * a * b * da * da + 2.0 * (a * a - b * b) * da * db + 2.0 * a * b * db * db);
      } else {
        std::fill(y, y + cols, 0.0);
      }
      yv[0] = std::atan2(a, b);
      return;
    }
    case ExprOp::kDot: {
      const Vec3 a = in_vec(0), b = in_vec(1);
      const CRows3 A(in_block(0), 3, cols);
      const CRows3 B(in_block(1), 3, cols);
      Row Y(y, 1, cols);
      Y.noalias() = b.transpose() * A;
      Y.noalias() += a.transpose() * B;
      y[bc] += 2.0 * col3(in_block(0), cols, vc).dot(col3(in_block(1), cols, vc));
      yv[0] = a.dot(b);
      return;
    }
    case ExprOp::kNorm: {
      const Vec3 v = in_vec(0);
      const double r = v.norm();
      yv[0] = r;
      if (!(r > 0.0)) {
        std::fill(y, y + cols, 0.0);
        return;
      }
      const Vec3 u = v / r;
      const CRows3 A(in_block(0), 3, cols);
      Row Y(y, 1, cols);
      Y.noalias() = u.transpose() * A;
      const Vec3 dv = col3(in_block(0), cols, vc);
      const double du = u.dot(dv);
      y[bc] += (dv.squaredNorm() - du * du) / r;
      return;
    }
    case ExprOp::kSignedDistance: {
      const DistanceShapes& shapes = graph_.distance_shapes(n.index);
      const Iso3& ta = in_frame(0);
      const Iso3& tb = in_frame(1);
      const DistanceResult d = foliate::signed_distance(shapes.a, ta, shapes.b, tb);
      detail::distance_row(d, ta, tb, in_block(0), in_block(1), cols, vc, bc, y);
      yv[0] = d.distance;
      return;
    }
    case ExprOp::kScaleVector: {
      const double sv = in_scalar(0)[0];
      const Vec3 v = in_vec(1);
      const CRow S(in_block(0), 1, cols);
      const CRows3 V(in_block(1), 3, cols);
      Rows3 Y(y, 3, cols);
      Y.noalias() = v * S;
      Y += sv * V;
      add_col3(y, cols, bc, 2.0 * in_block(0)[vc] * col3(in_block(1), cols, vc));
      const Vec3 out = sv * v;
      for (int i = 0; i < 3; ++i) yv[i] = out[i];
      return;
    }
    case ExprOp::kCross: {
      const Vec3 a = in_vec(0), b = in_vec(1);
      const CRows3 A(in_block(0), 3, cols);
      const CRows3 B(in_block(1), 3, cols);
      Rows3 Y(y, 3, cols);
      Y.noalias() = skew(a) * B;
      Y.noalias() -= skew(b) * A;
      add_col3(y, cols, bc, 2.0 * col3(in_block(0), cols, vc).cross(col3(in_block(1), cols, vc)));
      const Vec3 out = a.cross(b);
      for (int i = 0; i < 3; ++i) yv[i] = out[i];
      return;
    }
    case ExprOp::kNormalize: {
      const Vec3 v = in_vec(0);
      const double r = v.norm();
      const Vec3 u = v / r;
      const CRows3 A(in_block(0), 3, cols);
      Rows3 Y(y, 3, cols);
      const Mat3 P = (Mat3::Identity() - u * u.transpose()) / r;
      Y.noalias() = P * A;
      const Vec3 dv = col3(in_block(0), cols, vc);
      const double dr = u.dot(dv);
      const Vec3 du = (dv - u * dr) / r;
      add_col3(y, cols, bc, (-2.0 * dr * du - u * du.dot(dv)) / r);
      for (int i = 0; i < 3; ++i) yv[i] = u[i];
      return;
    }
    case ExprOp::kAxis: {
      const Vec3 a = in_frame(0).linear().col(n.index);
      const double* F = in_block(0);
      const CRows3 W(F + 3 * cols, 3, cols);
      Rows3 Y(y, 3, cols);
      Y.noalias() = -skew(a) * W;
      const Vec3 w = col3(F + 3 * cols, cols, vc);
      add_col3(y, cols, bc, w.cross(w.cross(a)));
      for (int i = 0; i < 3; ++i) yv[i] = a[i];
      return;
    }
    case ExprOp::kRotate:
    case ExprOp::kTransform: {
      const Iso3& f = in_frame(0);
      const Vec3 v = in_vec(1);
      const Mat3& R = f.linear();
      const Vec3 u = R * v;
      const double* F = in_block(0);
      const CRows3 FP(F, 3, cols), FW(F + 3 * cols, 3, cols), V(in_block(1), 3, cols);
      Rows3 Y(y, 3, cols);
      Y.noalias() = R * V;
      Y.noalias() -= skew(u) * FW;
      if (n.op == ExprOp::kTransform) Y += FP;
      const Vec3 w = col3(F + 3 * cols, cols, vc);
      add_col3(y, cols, bc, w.cross(w.cross(u)) + 2.0 * w.cross(R * col3(in_block(1), cols, vc)));
      const Vec3 out = n.op == ExprOp::kTransform ? Vec3(u + f.translation()) : u;
      for (int i = 0; i < 3; ++i) yv[i] = out[i];
      return;
    }
    case ExprOp::kRotateInverse:
    case ExprOp::kInverseTransform: {
      const Iso3& f = in_frame(0);
      const Mat3& R = f.linear();
      const bool point = n.op == ExprOp::kInverseTransform;
      const Vec3 w0 = point ? Vec3(in_vec(1) - f.translation()) : in_vec(1);
      const double* F = in_block(0);
      const CRows3 FP(F, 3, cols), FW(F + 3 * cols, 3, cols), V(in_block(1), 3, cols);
      // y = Rᵀ w, w = v (- p): ẏ = Rᵀ (ẇ + [w]× ω).
      Rows3 Y(y, 3, cols);
      const Mat3 Rt = R.transpose();
      Y.noalias() = Rt * V;
      Y.noalias() += (Rt * skew(w0)) * FW;
      if (point) Y.noalias() -= Rt * FP;
      const Vec3 w = col3(F + 3 * cols, cols, vc);
      Vec3 dw = col3(in_block(1), cols, vc);
      if (point) dw -= col3(F, cols, vc);
      add_col3(y, cols, bc, R.transpose() * (w.cross(w.cross(w0)) - 2.0 * w.cross(dw)));
      const Vec3 out = R.transpose() * w0;
      for (int i = 0; i < 3; ++i) yv[i] = out[i];
      return;
    }
    case ExprOp::kQuaternionVector: {
      const Iso3& f = in_frame(0);
      Quat q(f.linear());
      if (q.w() < 0.0) q.coeffs() = -q.coeffs();
      const Vec3 e = q.vec();
      const double qw = q.w();
      const double* F = in_block(0);
      const CRows3 FW(F + 3 * cols, 3, cols);
      Rows3 Y(y, 3, cols);
      const Mat3 G = 0.5 * (qw * Mat3::Identity() - skew(e));
      Y.noalias() = G * FW;
      const Vec3 w = col3(F + 3 * cols, cols, vc);
      const Vec3 de = G * w;
      const double dqw = -0.5 * w.dot(e);
      add_col3(y, cols, bc, 0.5 * (dqw * w + w.cross(de)));
      for (int i = 0; i < 3; ++i) yv[i] = e[i];
      return;
    }
    case ExprOp::kCompose: {
      const Iso3& ta = in_frame(0);
      const Iso3& tb = in_frame(1);
      const Mat3& Ra = ta.linear();
      const Vec3 r = Ra * tb.translation();
      const double* A = in_block(0);
      const double* B = in_block(1);
      const CRows3 AP(A, 3, cols), AW(A + 3 * cols, 3, cols), BP(B, 3, cols), BW(B + 3 * cols, 3, cols);
      Rows3 YP(y, 3, cols), YW(y + 3 * cols, 3, cols);
      YP.noalias() = Ra * BP;
      YP.noalias() -= skew(r) * AW;
      YP += AP;
      YW.noalias() = Ra * BW;
      YW += AW;
      const Vec3 wa = col3(A + 3 * cols, cols, vc);
      add_col3(y, cols, bc, wa.cross(wa.cross(r)) + 2.0 * wa.cross(Ra * col3(B, cols, vc)));
      add_col3(y + 3 * cols, cols, bc, wa.cross(Ra * col3(B + 3 * cols, cols, vc)));
      data.frames_[static_cast<std::size_t>(s.value)] = ta * tb;
      return;
    }
    case ExprOp::kInverse: {
      const Iso3& f = in_frame(0);
      const Mat3 Rt = f.linear().transpose();
      const Vec3 p = f.translation();
      const double* F = in_block(0);
      const CRows3 FP(F, 3, cols), FW(F + 3 * cols, 3, cols);
      Rows3 YP(y, 3, cols), YW(y + 3 * cols, 3, cols);
      // Use YW as scratch for [p]× ω + ṗ before it gets its own value.
      YW.noalias() = skew(p) * FW;
      YW += FP;
      YP.noalias() = -Rt * YW;
      YW.noalias() = -Rt * FW;
      const Vec3 w = col3(F + 3 * cols, cols, vc);
      const Vec3 dp = col3(F, cols, vc);
      add_col3(y, cols, bc, Rt * (2.0 * w.cross(dp) - w.cross(w.cross(p))));
      data.frames_[static_cast<std::size_t>(s.value)] = f.inverse();
      return;
    }
    case ExprOp::kRateRotate:
    case ExprOp::kRateRotateInverse: {
      const Iso3& f = in_frame(0);
      const double* F = in_block(0);
      const Vec3 w = col3(F + 3 * cols, cols, vc);
      // A vector rate, or both halves of a twist.
      for (int half = 0; half < m; half += 3) {
        const double* W = in_block(1) + half * cols;
        double* yh = y + half * cols;
        const CRows3 Win(W, 3, cols);
        Rows3 Y(yh, 3, cols);
        const Vec3 val = col3(W, cols, vc);
        if (n.op == ExprOp::kRateRotate) {
          Y.noalias() = f.linear() * Win;
          add_col3(yh, cols, bc, w.cross(f.linear() * val));
        } else {
          Y.noalias() = f.linear().transpose() * Win;
          add_col3(yh, cols, bc, -(f.linear().transpose() * w.cross(val)));
        }
      }
      return;
    }
    case ExprOp::kRateDot: {
      const Vec3 u = in_vec(0);
      const CRows3 Win(in_block(1), 3, cols);
      Row Y(y, 1, cols);
      Y.noalias() = u.transpose() * Win;
      y[bc] += col3(in_block(0), cols, vc).dot(col3(in_block(1), cols, vc));
      return;
    }
    case ExprOp::kRateCross: {
      const Vec3 u = in_vec(0);
      const CRows3 Win(in_block(1), 3, cols);
      Rows3 Y(y, 3, cols);
      Y.noalias() = skew(u) * Win;
      add_col3(y, cols, bc, col3(in_block(0), cols, vc).cross(col3(in_block(1), cols, vc)));
      return;
    }
  }
}

int ExpressionEvaluator::planned_slot(int node, const char* function) const {
  const int s = slot(node);
  if (s < 0) {
    throw UsageError(std::string("ExpressionEvaluator::") + function + ": node " + std::to_string(node) +
                     " is not planned by this evaluator");
  }
  return s;
}

const double* ExpressionEvaluator::block(const ExpressionData& data, int slot) const {
  return data.blocks_.data() + slots_.at(static_cast<std::size_t>(slot)).block;
}

const double* ExpressionEvaluator::scalar_value(const ExpressionData& data, int slot) const {
  return data.scalars_.data() + slots_.at(static_cast<std::size_t>(slot)).value;
}

double ExpressionEvaluator::value(const ExpressionData& data, ScalarExpr x) const {
  return *scalar_value(data, planned_slot(x.node, "value"));
}

Vec3 ExpressionEvaluator::value(const ExpressionData& data, VectorExpr x) const {
  const double* v = scalar_value(data, planned_slot(x.node, "value"));
  return {v[0], v[1], v[2]};
}

Iso3 ExpressionEvaluator::value(const ExpressionData& data, FrameExpr x) const {
  return data.frames_[static_cast<std::size_t>(
      slots_[static_cast<std::size_t>(planned_slot(x.node, "value"))].value)];
}

double ExpressionEvaluator::value(const ExpressionData& data, ScalarRateExpr x) const {
  return block(data, planned_slot(x.node, "value"))[velocity_column()];
}

Vec3 ExpressionEvaluator::value(const ExpressionData& data, VectorRateExpr x) const {
  return col3(block(data, planned_slot(x.node, "value")), columns(), velocity_column());
}

Vec6 ExpressionEvaluator::value(const ExpressionData& data, TwistExpr x) const {
  const double* b = block(data, planned_slot(x.node, "value"));
  Vec6 out;
  out << col3(b, columns(), velocity_column()), col3(b + 3 * columns(), columns(), velocity_column());
  return out;
}

ExprDerivatives ExpressionEvaluator::derivatives(const ExpressionData& data, int node) const {
  const int s = planned_slot(node, "derivatives");
  const int m = tangent_size(graph_.node(node).shape);
  const double* b = block(data, s);
  const int cols = columns();
  ExprDerivatives d;
  d.jacobian.resize(m, dof_);
  d.time_partial.resize(m);
  d.velocity.resize(m);
  d.bias.resize(m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < dof_; ++j) d.jacobian(i, j) = b[i * cols + j];
    d.time_partial[i] = b[i * cols + time_column()];
    d.velocity[i] = b[i * cols + velocity_column()];
    d.bias[i] = b[i * cols + bias_column()];
  }
  return d;
}

}  // namespace foliate
