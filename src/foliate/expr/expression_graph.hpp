#pragma once
// The expression graph of constraint functions (seed ch. 4.1, 4.3.3).
//
// A node is a function of (q, t) (position level) or of (q, q̇, t), linear
// in q̇ (velocity level). Evaluation (expression_evaluator.hpp) propagates,
// in forward mode, for every position-level node x:
//   value x, Jacobian J = ∂x/∂q, time partial ∂x/∂t,
//   velocity ẋ = J q̇ + ∂x/∂t, and bias b = ẍ at q̈ = 0,
// so that along any motion ẍ = J q̈ + b. For a velocity-level node v:
//   value v, M = ∂v/∂q̇ and bias b = v̇ at q̈ = 0, so that v̇ = M q̈ + b.
// Everything is exact (no finite differences) except the bias of the signed
// distance, which drops the terms from witness points sliding on the shapes
// and from the turning normal (docs/constraints.md states them).
//
// Tangents: scalars have one, vectors three, frames six components. A frame
// node's value is a pose T = (R, p) of some frame in some reference frame
// (the world for all leaves); its tangent is (ṗ, ω) with Ṙ = [ω]× R, both in
// the reference frame, so a frame's Jacobian is the geometric Jacobian
// (linear rows, then angular) and its bias is (p̈, ω̇) at q̈ = 0.
//
// The graph is built once (append-only: handles stay valid), then shared
// read-only by any number of evaluators and threads. Identical nodes are
// merged, so building the same sub-expression twice costs nothing at
// evaluation. Handles are plain indices into the graph that made them.
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "foliate/core/types.hpp"
#include "foliate/expr/kinematic_state.hpp"
#include "foliate/model/collision_shape.hpp"
#include "foliate/scene/scene.hpp"

namespace foliate {

/// Position-level handles: functions of (q, t).
struct ScalarExpr {
  int node = -1;
};
struct VectorExpr {
  int node = -1;
};
struct FrameExpr {
  int node = -1;
};

/// Velocity-level handles: functions of (q, q̇, t), linear in q̇.
struct ScalarRateExpr {
  int node = -1;
};
struct VectorRateExpr {
  int node = -1;
};
/// (linear, angular) velocity of a frame: the tangent of a FrameExpr.
struct TwistExpr {
  int node = -1;
};

/// Which scene frame a name refers to (names of different kinds may clash:
/// a surface and its obstacle often share one).
enum class FrameKind { kWorld, kLink, kGripper, kObject, kSurface, kObstacle, kMovingFrame };

/// A collision body: a robot link, an obstacle or a movable object.
enum class BodyKind : unsigned char { kLink, kObstacle, kObject };
struct BodyRef {
  BodyKind kind = BodyKind::kLink;
  int index = -1;  // link, obstacle or object index
  bool operator==(const BodyRef&) const = default;
};

enum class ExprOp : unsigned char {
  // leaves
  kConstant,       // scalar, vector or frame constant
  kTime,           // t
  kJointPosition,  // q[index]
  kCarrierFrame,   // T_world_carrier * offset (world, link, gripper, surface, obstacle, moving frame)
  kObjectFrame,    // T_world_object * offset, the object through its current attachment
  // same-shape arithmetic (either level)
  kAdd,
  kSub,
  kAffine,     // k x + c (c only at position level)
  kComponent,  // x[index] of a vector
  kSubvector,  // rows [index, index + 3) of a frame tangent (position(F) at position level)
  // scalar functions
  kMul,
  kDiv,
  kSqrt,
  kSin,
  kCos,
  kAtan2,  // atan2(a, b)
  kDot,
  kNorm,
  kSignedDistance,
  // vector functions
  kScaleVector,  // s v
  kCross,
  kNormalize,
  kAxis,              // R e_index
  kRotate,            // R v
  kRotateInverse,     // Rᵀ v
  kTransform,         // R v + p
  kInverseTransform,  // Rᵀ (v - p)
  kQuaternionVector,  // vector part of the unit quaternion of R (w >= 0)
  // frame functions
  kCompose,  // T_a T_b
  kInverse,  // T⁻¹
  // velocity level, mixed with position-level inputs
  kRateRotate,         // R(F) w (a vector rate, or both halves of a twist)
  kRateRotateInverse,  // R(F)ᵀ w
  kRateDot,            // u · w (u position level)
  kRateCross,          // u × w (u position level)
};

/// Shape of a node's value: scalar, 3-vector, or frame (pose).
enum class ExprShape : unsigned char { kScalar, kVector, kFrame };

/// Tangent size: 1, 3 or 6.
constexpr int tangent_size(ExprShape shape) {
  return shape == ExprShape::kScalar ? 1 : shape == ExprShape::kVector ? 3 : 6;
}
/// Stored value size of a position-level node: 1, 3 or 12 (R column major, p).
constexpr int value_size(ExprShape shape) {
  return shape == ExprShape::kScalar ? 1 : shape == ExprShape::kVector ? 3 : 12;
}

struct ExprNode {
  ExprOp op = ExprOp::kConstant;
  ExprShape shape = ExprShape::kScalar;
  bool rate = false;                    // velocity-level node
  int inputs[2] = {-1, -1};             // operand nodes (smaller indices)
  int index = -1;                       // coordinate, object, component, axis, row offset, shape pair
  Carrier carrier;                      // kCarrierFrame
  double k = 1.0, c = 0.0;              // kAffine (scalar c), scalar constants (c)
  Vec3 vector = Vec3::Zero();           // vector constants, kAffine vector offset
  Iso3 frame = Iso3::Identity();        // frame constants; leaf offset (T_carrier_frame, T_object_frame)
  bool depends_on_attachments = false;  // an object leaf lies below
};

/// Two collision shapes whose signed distance a kSignedDistance node takes.
struct DistanceShapes {
  CollisionShape a;  // carried by the node's first input frame
  CollisionShape b;  // carried by the second
};

class ExpressionGraph {
 public:
  /// The graph of expressions over `scene` (which must outlive it).
  explicit ExpressionGraph(const Scene& scene);
  ExpressionGraph(const ExpressionGraph&) = delete;
  ExpressionGraph& operator=(const ExpressionGraph&) = delete;

  const Scene& scene() const { return scene_; }
  int dof() const { return scene_.model.dof(); }
  int size() const { return static_cast<int>(nodes_.size()); }
  const ExprNode& node(int id) const;
  const std::vector<ExprNode>& nodes() const { return nodes_; }
  const DistanceShapes& distance_shapes(int index) const {
    return distance_shapes_.at(static_cast<std::size_t>(index));
  }

  // ---- leaves ----------------------------------------------------------
  ScalarExpr constant(double value);
  VectorExpr constant(const Vec3& value);
  FrameExpr constant(const Iso3& value);
  /// t [s]: ∂/∂t = 1.
  ScalarExpr time();
  /// q[coordinate] (UsageError when out of range).
  ScalarExpr joint_position(int coordinate);
  /// Position of a movable joint by model name (InputError naming `field`
  /// when unknown or fixed).
  ScalarExpr joint_position(std::string_view joint, std::string_view field = "joint");

  FrameExpr world();
  /// T_world_link (UsageError for a bad index).
  FrameExpr link_frame(int link);
  /// T_world_graspframe of a gripper.
  FrameExpr gripper_frame(int gripper);
  /// T_world_object, following the object's attachment at evaluation time:
  /// with a grasped object the gripper link, with a placed one its surface
  /// (fixed, or riding its moving frame), with a fixed one the world or its
  /// moving frame.
  FrameExpr object_frame(int object);
  /// T_world_surface(t), T_world_obstacle(t), T_world_frame(t).
  FrameExpr surface_frame(int surface);
  FrameExpr obstacle_frame(int obstacle);
  FrameExpr moving_frame(int frame);
  /// The frame of a collision body (the owner frame of its shapes).
  FrameExpr body_frame(const BodyRef& body);
  /// A scene frame by kind and name; throws InputError(scene file, field,
  /// "unknown ...") when the scene has none of that name.
  FrameExpr frame(FrameKind kind, std::string_view name, std::string_view field = "frame");

  // ---- arithmetic ---------------------------------------------------------
  ScalarExpr add(ScalarExpr a, ScalarExpr b);
  ScalarExpr sub(ScalarExpr a, ScalarExpr b);
  /// k a + c.
  ScalarExpr affine(ScalarExpr a, double k, double c = 0.0);
  ScalarExpr mul(ScalarExpr a, ScalarExpr b);
  /// a / b (b = 0 gives non-finite results).
  ScalarExpr div(ScalarExpr a, ScalarExpr b);
  /// √a (a < 0 gives NaN; a = 0 infinite derivatives).
  ScalarExpr sqrt(ScalarExpr a);
  ScalarExpr sin(ScalarExpr a);
  ScalarExpr cos(ScalarExpr a);
  /// atan2(y, x) [rad], in (-π, π]; not differentiable at y = x = 0.
  ScalarExpr atan2(ScalarExpr y, ScalarExpr x);

  VectorExpr add(VectorExpr a, VectorExpr b);
  VectorExpr sub(VectorExpr a, VectorExpr b);
  /// k a + c.
  VectorExpr affine(VectorExpr a, double k, const Vec3& c = Vec3::Zero());
  /// s v.
  VectorExpr scale(ScalarExpr s, VectorExpr v);
  ScalarExpr component(VectorExpr v, int index);
  ScalarExpr dot(VectorExpr a, VectorExpr b);
  VectorExpr cross(VectorExpr a, VectorExpr b);
  /// |v| (derivatives set to zero at v = 0, where the norm has none).
  ScalarExpr norm(VectorExpr v);
  /// v / |v| (v = 0 gives non-finite results).
  VectorExpr normalize(VectorExpr v);
  /// Angle between a and b [rad] in [0, π]: atan2(|a × b|, a · b), smooth
  /// except where a and b are parallel.
  ScalarExpr angle(VectorExpr a, VectorExpr b);

  // ---- frames -------------------------------------------------------------
  /// Origin p of a frame.
  VectorExpr position(FrameExpr f);
  /// Unit axis `index` (0: x, 1: y, 2: z) of a frame, R e_index.
  VectorExpr axis(FrameExpr f, int index);
  /// R v: a direction given in f, expressed in f's reference frame.
  VectorExpr rotate(FrameExpr f, VectorExpr v);
  /// Rᵀ v: a direction given in the reference frame, expressed in f.
  VectorExpr rotate_inverse(FrameExpr f, VectorExpr v);
  /// R v + p: a point given in f, in f's reference frame.
  VectorExpr transform(FrameExpr f, VectorExpr v);
  /// Rᵀ (v - p): a point given in the reference frame, expressed in f.
  VectorExpr inverse_transform(FrameExpr f, VectorExpr v);
  /// Vector part (x, y, z) of the unit quaternion of f's rotation, with the
  /// sign chosen so that w >= 0: the rotation error in "quaternion
  /// components" (seed 4.3.3), sin(θ/2) · axis. Jumps at θ = π.
  VectorExpr quaternion_vector(FrameExpr f);
  /// T_a T_b.
  FrameExpr compose(FrameExpr a, FrameExpr b);
  /// T⁻¹.
  FrameExpr inverse(FrameExpr f);
  /// T_a⁻¹ T_b: frame b seen from frame a.
  FrameExpr relative(FrameExpr a, FrameExpr b) { return compose(inverse(a), b); }

  /// Signed distance [m] between shape `a` carried by frame `fa` and shape
  /// `b` carried by `fb` (the owner frames: each shape's own origin is
  /// applied inside; scene/signed_distance.hpp). Its Jacobian is
  /// n · (J_b(p_b) − J_a(p_a)) with the witness points p and normal n; its
  /// bias is that of the witness points frozen in their bodies and the
  /// normal frozen in the world (docs/constraints.md).
  ScalarExpr signed_distance(FrameExpr fa, const CollisionShape& a, FrameExpr fb, const CollisionShape& b);

  // ---- velocity level -----------------------------------------------------
  /// ẋ of a position-level expression (v̇ = J q̈ + b: the Jacobian and bias of x).
  ScalarRateExpr velocity(ScalarExpr x) const {
    return ScalarRateExpr{checked(x.node, ExprShape::kScalar, false)};
  }
  VectorRateExpr velocity(VectorExpr x) const {
    return VectorRateExpr{checked(x.node, ExprShape::kVector, false)};
  }
  /// (ṗ, ω) of a frame, in its reference frame.
  TwistExpr twist(FrameExpr f) const { return TwistExpr{checked(f.node, ExprShape::kFrame, false)}; }
  /// Twist of b relative to a, expressed in a: the velocity of T_a⁻¹ T_b.
  /// Zero exactly when b is at rest in a.
  TwistExpr relative_twist(FrameExpr a, FrameExpr b) { return twist(relative(a, b)); }
  /// The same twist expressed in frame c: both halves turned by R_cᵀ R_a.
  TwistExpr relative_twist(FrameExpr a, FrameExpr b, FrameExpr c) {
    return rotate_inverse(c, rotate(a, relative_twist(a, b)));
  }
  VectorRateExpr linear(TwistExpr t);
  VectorRateExpr angular(TwistExpr t);
  ScalarRateExpr add(ScalarRateExpr a, ScalarRateExpr b);
  ScalarRateExpr sub(ScalarRateExpr a, ScalarRateExpr b);
  ScalarRateExpr scale(ScalarRateExpr a, double k);
  VectorRateExpr add(VectorRateExpr a, VectorRateExpr b);
  VectorRateExpr sub(VectorRateExpr a, VectorRateExpr b);
  VectorRateExpr scale(VectorRateExpr a, double k);
  ScalarRateExpr component(VectorRateExpr v, int index);
  /// R w: a rate given in f, expressed in f's reference frame.
  VectorRateExpr rotate(FrameExpr f, VectorRateExpr w);
  /// Rᵀ w: a rate given in the reference frame, expressed in f.
  VectorRateExpr rotate_inverse(FrameExpr f, VectorRateExpr w);
  /// Both halves of a twist turned by R (R w) or Rᵀ (Rᵀ w).
  TwistExpr rotate(FrameExpr f, TwistExpr w);
  TwistExpr rotate_inverse(FrameExpr f, TwistExpr w);
  ScalarRateExpr dot(VectorExpr u, VectorRateExpr w);
  VectorRateExpr cross(VectorExpr u, VectorRateExpr w);

  /// Coordinates (q indices, sorted) whose Jacobian column may be non-zero
  /// for `node`, with objects resolved through `attachments`.
  std::vector<int> support(int node, const std::vector<Attachment>& attachments) const;

  /// Name of a body ("left_iiwa_link_3", "table", "cube").
  std::string body_name(const BodyRef& body) const;
  /// Body by name: links, obstacles and objects share one namespace.
  /// InputError(scene file, field, reason) when unknown.
  BodyRef find_body(std::string_view name, std::string_view field = "body") const;

  /// InputError(scene file, field, reason): for the ready-made constraints.
  [[noreturn]] void input_error(std::string_view field, const std::string& reason) const;

 private:
  int add_node(ExprNode node);
  int checked(int id, ExprShape shape, bool rate) const;
  int leaf_carrier(Carrier carrier, const Iso3& offset);

  const Scene& scene_;
  std::vector<ExprNode> nodes_;
  std::vector<DistanceShapes> distance_shapes_;
  std::map<std::vector<std::uint64_t>, int> merged_;  // node key -> id (identical nodes merged)
};

}  // namespace foliate
