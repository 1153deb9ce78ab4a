#include "foliate/expr/expression_graph.hpp"

#include <algorithm>
#include <bit>
#include <set>
#include <string>

#include "foliate/core/error.hpp"

namespace foliate {
namespace {

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

void append(std::vector<std::uint64_t>& key, const Vec3& v) {
  for (int i = 0; i < 3; ++i) key.push_back(bits(v[i]));
}

void append(std::vector<std::uint64_t>& key, const Iso3& t) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) key.push_back(bits(t.matrix()(i, j)));
  }
}

void append(std::vector<std::uint64_t>& key, const CollisionShape& s) {
  key.push_back(static_cast<std::uint64_t>(s.type));
  append(key, s.half_extents);
  key.push_back(bits(s.radius));
  key.push_back(bits(s.length));
  append(key, s.origin);
}

std::vector<std::uint64_t> node_key(const ExprNode& n) {
  std::vector<std::uint64_t> key;
  key.reserve(40);
  key.push_back(static_cast<std::uint64_t>(n.op));
  key.push_back(static_cast<std::uint64_t>(n.shape));
  key.push_back(n.rate ? 1 : 0);
  key.push_back(static_cast<std::uint64_t>(static_cast<std::int64_t>(n.inputs[0])));
  key.push_back(static_cast<std::uint64_t>(static_cast<std::int64_t>(n.inputs[1])));
  key.push_back(static_cast<std::uint64_t>(static_cast<std::int64_t>(n.index)));
  key.push_back(static_cast<std::uint64_t>(n.carrier.kind));
  key.push_back(static_cast<std::uint64_t>(static_cast<std::int64_t>(n.carrier.index)));
  key.push_back(bits(n.k));
  key.push_back(bits(n.c));
  append(key, n.vector);
  append(key, n.frame);
  return key;
}

const char* kind_name(FrameKind kind) {
  switch (kind) {
    case FrameKind::kWorld:
      return "frame";
    case FrameKind::kLink:
      return "link";
    case FrameKind::kGripper:
      return "gripper";
    case FrameKind::kObject:
      return "object";
    case FrameKind::kSurface:
      return "surface";
    case FrameKind::kObstacle:
      return "obstacle";
    case FrameKind::kMovingFrame:
      return "moving frame";
  }
  return "frame";
}

template <typename T>
std::string known_names(const std::vector<T>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item.name;
  return out.empty() ? "none" : out;
}

}  // namespace

ExpressionGraph::ExpressionGraph(const Scene& scene) : scene_(scene) {}

const ExprNode& ExpressionGraph::node(int id) const {
  if (id < 0 || id >= size()) {
    throw UsageError("ExpressionGraph: node " + std::to_string(id) + " out of range (graph has " +
                     std::to_string(size()) + " nodes)");
  }
  return nodes_[static_cast<std::size_t>(id)];
}

int ExpressionGraph::checked(int id, ExprShape shape, bool rate) const {
  const ExprNode& n = node(id);
  // A velocity-level handle may name a position-level node (its velocity);
  // a position-level handle must name a position-level node.
  if (n.shape != shape || (!rate && n.rate)) {
    throw UsageError("ExpressionGraph: handle " + std::to_string(id) + " does not name a node of its type");
  }
  return id;
}

int ExpressionGraph::add_node(ExprNode n) {
  for (int input : n.inputs) {
    if (input >= 0 && nodes_[static_cast<std::size_t>(input)].depends_on_attachments)
      n.depends_on_attachments = true;
  }
  if (n.op == ExprOp::kObjectFrame) n.depends_on_attachments = true;
  std::vector<std::uint64_t> key = node_key(n);
  if (n.op == ExprOp::kSignedDistance) {
    // The shapes are part of the node's identity.
    const DistanceShapes& s = distance_shapes_[static_cast<std::size_t>(n.index)];
    key[5] = 0;
    append(key, s.a);
    append(key, s.b);
  }
  auto [it, inserted] = merged_.emplace(std::move(key), size());
  if (!inserted) {
    if (n.op == ExprOp::kSignedDistance) distance_shapes_.pop_back();
    return it->second;
  }
  nodes_.push_back(n);
  return it->second;
}

// ---- leaves ---------------------------------------------------------------

ScalarExpr ExpressionGraph::constant(double value) {
  ExprNode n;
  n.op = ExprOp::kConstant;
  n.shape = ExprShape::kScalar;
  n.c = value;
  return {add_node(n)};
}

VectorExpr ExpressionGraph::constant(const Vec3& value) {
  ExprNode n;
  n.op = ExprOp::kConstant;
  n.shape = ExprShape::kVector;
  n.vector = value;
  return {add_node(n)};
}

FrameExpr ExpressionGraph::constant(const Iso3& value) {
  ExprNode n;
  n.op = ExprOp::kConstant;
  n.shape = ExprShape::kFrame;
  n.frame = value;
  return {add_node(n)};
}

ScalarExpr ExpressionGraph::time() {
  ExprNode n;
  n.op = ExprOp::kTime;
  return {add_node(n)};
}

ScalarExpr ExpressionGraph::joint_position(int coordinate) {
  if (coordinate < 0 || coordinate >= dof()) {
    throw UsageError("ExpressionGraph::joint_position: coordinate " + std::to_string(coordinate) +
                     " out of range (model has " + std::to_string(dof()) + ")");
  }
  ExprNode n;
  n.op = ExprOp::kJointPosition;
  n.index = coordinate;
  return {add_node(n)};
}

ScalarExpr ExpressionGraph::joint_position(std::string_view joint, std::string_view field) {
  const auto j = scene_.model.find_joint(joint);
  if (!j) input_error(field, "unknown joint '" + std::string(joint) + "'");
  const Joint& jt = scene_.model.joint(*j);
  if (jt.q_index < 0) input_error(field, "joint '" + std::string(joint) + "' is fixed: it has no position");
  return joint_position(jt.q_index);
}

int ExpressionGraph::leaf_carrier(Carrier carrier, const Iso3& offset) {
  ExprNode n;
  n.op = ExprOp::kCarrierFrame;
  n.shape = ExprShape::kFrame;
  n.carrier = carrier;
  n.frame = offset;
  return add_node(n);
}

FrameExpr ExpressionGraph::world() { return {leaf_carrier({}, Iso3::Identity())}; }

FrameExpr ExpressionGraph::link_frame(int link) {
  if (link < 0 || link >= static_cast<int>(scene_.model.links().size())) {
    throw UsageError("ExpressionGraph::link_frame: link " + std::to_string(link) + " out of range");
  }
  if (link == 0) return world();
  return {leaf_carrier({CarrierKind::kLink, link}, Iso3::Identity())};
}

FrameExpr ExpressionGraph::gripper_frame(int gripper) {
  if (gripper < 0 || gripper >= static_cast<int>(scene_.grippers.size())) {
    throw UsageError("ExpressionGraph::gripper_frame: gripper " + std::to_string(gripper) + " out of range");
  }
  const Gripper& g = scene_.grippers[static_cast<std::size_t>(gripper)];
  return {leaf_carrier({CarrierKind::kLink, g.link}, g.grasp_frame)};
}

FrameExpr ExpressionGraph::object_frame(int object) {
  if (object < 0 || object >= static_cast<int>(scene_.objects.size())) {
    throw UsageError("ExpressionGraph::object_frame: object " + std::to_string(object) + " out of range");
  }
  ExprNode n;
  n.op = ExprOp::kObjectFrame;
  n.shape = ExprShape::kFrame;
  n.index = object;
  return {add_node(n)};
}

namespace {
Carrier frame_carrier(const Scene& scene, const std::string& frame) {
  if (frame == "world") return {};
  const auto m = scene.find_moving_frame(frame);
  if (!m) throw UsageError("ExpressionGraph: unknown scene frame '" + frame + "'");
  return {CarrierKind::kMovingFrame, *m};
}
}  // namespace

FrameExpr ExpressionGraph::surface_frame(int surface) {
  if (surface < 0 || surface >= static_cast<int>(scene_.surfaces.size())) {
    throw UsageError("ExpressionGraph::surface_frame: surface " + std::to_string(surface) + " out of range");
  }
  const Surface& s = scene_.surfaces[static_cast<std::size_t>(surface)];
  return {leaf_carrier(frame_carrier(scene_, s.frame), s.pose)};
}

FrameExpr ExpressionGraph::obstacle_frame(int obstacle) {
  if (obstacle < 0 || obstacle >= static_cast<int>(scene_.obstacles.size())) {
    throw UsageError("ExpressionGraph::obstacle_frame: obstacle " + std::to_string(obstacle) +
                     " out of range");
  }
  const Obstacle& o = scene_.obstacles[static_cast<std::size_t>(obstacle)];
  return {leaf_carrier(frame_carrier(scene_, o.frame), o.pose)};
}

FrameExpr ExpressionGraph::moving_frame(int frame) {
  if (frame < 0 || frame >= static_cast<int>(scene_.moving_frames.size())) {
    throw UsageError("ExpressionGraph::moving_frame: frame " + std::to_string(frame) + " out of range");
  }
  return {leaf_carrier({CarrierKind::kMovingFrame, frame}, Iso3::Identity())};
}

FrameExpr ExpressionGraph::body_frame(const BodyRef& body) {
  switch (body.kind) {
    case BodyKind::kLink:
      return link_frame(body.index);
    case BodyKind::kObstacle:
      return obstacle_frame(body.index);
    case BodyKind::kObject:
      return object_frame(body.index);
  }
  throw UsageError("ExpressionGraph::body_frame: bad body kind");
}

FrameExpr ExpressionGraph::frame(FrameKind kind, std::string_view name, std::string_view field) {
  const std::string n(name);
  auto unknown = [&](const std::string& known) {
    input_error(field, std::string("unknown ") + kind_name(kind) + " '" + n + "' (known: " + known + ")");
  };
  switch (kind) {
    case FrameKind::kWorld:
      if (n != "world") input_error(field, "the world frame is called 'world', not '" + n + "'");
      return world();
    case FrameKind::kLink: {
      const auto l = scene_.model.find_link(n);
      if (!l) unknown(known_names(scene_.model.links()));
      return link_frame(*l);
    }
    case FrameKind::kGripper: {
      const auto g = scene_.find_gripper(n);
      if (!g) unknown(known_names(scene_.grippers));
      return gripper_frame(*g);
    }
    case FrameKind::kObject: {
      const auto o = scene_.find_object(n);
      if (!o) unknown(known_names(scene_.objects));
      return object_frame(*o);
    }
    case FrameKind::kSurface: {
      const auto s = scene_.find_surface(n);
      if (!s) unknown(known_names(scene_.surfaces));
      return surface_frame(*s);
    }
    case FrameKind::kObstacle: {
      const auto o = scene_.find_obstacle(n);
      if (!o) unknown(known_names(scene_.obstacles));
      return obstacle_frame(*o);
    }
    case FrameKind::kMovingFrame: {
      if (n == "world") return world();
      const auto m = scene_.find_moving_frame(n);
      if (!m) unknown(known_names(scene_.moving_frames));
      return moving_frame(*m);
    }
  }
  throw UsageError("ExpressionGraph::frame: bad frame kind");
}

// ---- operations -----------------------------------------------------------

namespace {
ExprNode op_node(ExprOp op, ExprShape shape, bool rate, int a, int b = -1, int index = -1) {
  ExprNode n;
  n.op = op;
  n.shape = shape;
  n.rate = rate;
  n.inputs[0] = a;
  n.inputs[1] = b;
  n.index = index;
  return n;
}
constexpr ExprShape kS = ExprShape::kScalar;
constexpr ExprShape kV = ExprShape::kVector;
constexpr ExprShape kF = ExprShape::kFrame;
}  // namespace

ScalarExpr ExpressionGraph::add(ScalarExpr a, ScalarExpr b) {
  return {add_node(op_node(ExprOp::kAdd, kS, false, checked(a.node, kS, false), checked(b.node, kS, false)))};
}
ScalarExpr ExpressionGraph::sub(ScalarExpr a, ScalarExpr b) {
  return {add_node(op_node(ExprOp::kSub, kS, false, checked(a.node, kS, false), checked(b.node, kS, false)))};
}
ScalarExpr ExpressionGraph::affine(ScalarExpr a, double k, double c) {
  ExprNode n = op_node(ExprOp::kAffine, kS, false, checked(a.node, kS, false));
  n.k = k;
  n.c = c;
  return {add_node(n)};
}
ScalarExpr ExpressionGraph::mul(ScalarExpr a, ScalarExpr b) {
  return {add_node(op_node(ExprOp::kMul, kS, false, checked(a.node, kS, false), checked(b.node, kS, false)))};
}
ScalarExpr ExpressionGraph::div(ScalarExpr a, ScalarExpr b) {
  return {add_node(op_node(ExprOp::kDiv, kS, false, checked(a.node, kS, false), checked(b.node, kS, false)))};
}
ScalarExpr ExpressionGraph::sqrt(ScalarExpr a) {
  return {add_node(op_node(ExprOp::kSqrt, kS, false, checked(a.node, kS, false)))};
}
ScalarExpr ExpressionGraph::sin(ScalarExpr a) {
  return {add_node(op_node(ExprOp::kSin, kS, false, checked(a.node, kS, false)))};
}
ScalarExpr ExpressionGraph::cos(ScalarExpr a) {
  return {add_node(op_node(ExprOp::kCos, kS, false, checked(a.node, kS, false)))};
}
ScalarExpr ExpressionGraph::atan2(ScalarExpr y, ScalarExpr x) {
  return {
      add_node(op_node(ExprOp::kAtan2, kS, false, checked(y.node, kS, false), checked(x.node, kS, false)))};
}

VectorExpr ExpressionGraph::add(VectorExpr a, VectorExpr b) {
  return {add_node(op_node(ExprOp::kAdd, kV, false, checked(a.node, kV, false), checked(b.node, kV, false)))};
}
VectorExpr ExpressionGraph::sub(VectorExpr a, VectorExpr b) {
  return {add_node(op_node(ExprOp::kSub, kV, false, checked(a.node, kV, false), checked(b.node, kV, false)))};
}
VectorExpr ExpressionGraph::affine(VectorExpr a, double k, const Vec3& c) {
  ExprNode n = op_node(ExprOp::kAffine, kV, false, checked(a.node, kV, false));
  n.k = k;
  n.vector = c;
  return {add_node(n)};
}
VectorExpr ExpressionGraph::scale(ScalarExpr s, VectorExpr v) {
  return {add_node(
      op_node(ExprOp::kScaleVector, kV, false, checked(s.node, kS, false), checked(v.node, kV, false)))};
}
ScalarExpr ExpressionGraph::component(VectorExpr v, int index) {
  if (index < 0 || index > 2) throw UsageError("ExpressionGraph::component: index must be 0, 1 or 2");
  return {add_node(op_node(ExprOp::kComponent, kS, false, checked(v.node, kV, false), -1, index))};
}
ScalarExpr ExpressionGraph::dot(VectorExpr a, VectorExpr b) {
  return {add_node(op_node(ExprOp::kDot, kS, false, checked(a.node, kV, false), checked(b.node, kV, false)))};
}
VectorExpr ExpressionGraph::cross(VectorExpr a, VectorExpr b) {
  return {
      add_node(op_node(ExprOp::kCross, kV, false, checked(a.node, kV, false), checked(b.node, kV, false)))};
}
ScalarExpr ExpressionGraph::norm(VectorExpr v) {
  return {add_node(op_node(ExprOp::kNorm, kS, false, checked(v.node, kV, false)))};
}
VectorExpr ExpressionGraph::normalize(VectorExpr v) {
  return {add_node(op_node(ExprOp::kNormalize, kV, false, checked(v.node, kV, false)))};
}
ScalarExpr ExpressionGraph::angle(VectorExpr a, VectorExpr b) { return atan2(norm(cross(a, b)), dot(a, b)); }

VectorExpr ExpressionGraph::position(FrameExpr f) {
  return {add_node(op_node(ExprOp::kSubvector, kV, false, checked(f.node, kF, false), -1, 0))};
}
VectorExpr ExpressionGraph::axis(FrameExpr f, int index) {
  if (index < 0 || index > 2) throw UsageError("ExpressionGraph::axis: index must be 0, 1 or 2");
  return {add_node(op_node(ExprOp::kAxis, kV, false, checked(f.node, kF, false), -1, index))};
}
VectorExpr ExpressionGraph::rotate(FrameExpr f, VectorExpr v) {
  return {
      add_node(op_node(ExprOp::kRotate, kV, false, checked(f.node, kF, false), checked(v.node, kV, false)))};
}
VectorExpr ExpressionGraph::rotate_inverse(FrameExpr f, VectorExpr v) {
  return {add_node(
      op_node(ExprOp::kRotateInverse, kV, false, checked(f.node, kF, false), checked(v.node, kV, false)))};
}
VectorExpr ExpressionGraph::transform(FrameExpr f, VectorExpr v) {
  return {add_node(
      op_node(ExprOp::kTransform, kV, false, checked(f.node, kF, false), checked(v.node, kV, false)))};
}
VectorExpr ExpressionGraph::inverse_transform(FrameExpr f, VectorExpr v) {
  return {add_node(
      op_node(ExprOp::kInverseTransform, kV, false, checked(f.node, kF, false), checked(v.node, kV, false)))};
}
VectorExpr ExpressionGraph::quaternion_vector(FrameExpr f) {
  return {add_node(op_node(ExprOp::kQuaternionVector, kV, false, checked(f.node, kF, false)))};
}
FrameExpr ExpressionGraph::compose(FrameExpr a, FrameExpr b) {
  const ExprNode& na = node(checked(a.node, kF, false));
  const ExprNode& nb = node(checked(b.node, kF, false));
  if (nb.op == ExprOp::kConstant && (na.op == ExprOp::kCarrierFrame || na.op == ExprOp::kObjectFrame)) {
    // A leaf with a constant offset is a leaf: fold it (cheaper to evaluate).
    ExprNode n = na;
    n.frame = na.frame * nb.frame;
    return {add_node(n)};
  }
  return {
      add_node(op_node(ExprOp::kCompose, kF, false, checked(a.node, kF, false), checked(b.node, kF, false)))};
}
FrameExpr ExpressionGraph::inverse(FrameExpr f) {
  return {add_node(op_node(ExprOp::kInverse, kF, false, checked(f.node, kF, false)))};
}

ScalarExpr ExpressionGraph::signed_distance(FrameExpr fa, const CollisionShape& a, FrameExpr fb,
                                            const CollisionShape& b) {
  const int ia = checked(fa.node, kF, false), ib = checked(fb.node, kF, false);
  for (const CollisionShape* s : {&a, &b}) {
    if (!(s->radius >= 0.0) || !(s->length >= 0.0) || !(s->half_extents.minCoeff() >= 0.0) ||
        !s->origin.matrix().allFinite()) {
      throw UsageError("ExpressionGraph::signed_distance: shape dimensions must be finite and non-negative");
    }
  }
  distance_shapes_.push_back({a, b});
  return {add_node(
      op_node(ExprOp::kSignedDistance, kS, false, ia, ib, static_cast<int>(distance_shapes_.size()) - 1))};
}

// ---- velocity level -------------------------------------------------------

VectorRateExpr ExpressionGraph::linear(TwistExpr t) {
  return {add_node(op_node(ExprOp::kSubvector, kV, true, checked(t.node, kF, true), -1, 0))};
}
VectorRateExpr ExpressionGraph::angular(TwistExpr t) {
  return {add_node(op_node(ExprOp::kSubvector, kV, true, checked(t.node, kF, true), -1, 3))};
}
ScalarRateExpr ExpressionGraph::add(ScalarRateExpr a, ScalarRateExpr b) {
  return {add_node(op_node(ExprOp::kAdd, kS, true, checked(a.node, kS, true), checked(b.node, kS, true)))};
}
ScalarRateExpr ExpressionGraph::sub(ScalarRateExpr a, ScalarRateExpr b) {
  return {add_node(op_node(ExprOp::kSub, kS, true, checked(a.node, kS, true), checked(b.node, kS, true)))};
}
ScalarRateExpr ExpressionGraph::scale(ScalarRateExpr a, double k) {
  ExprNode n = op_node(ExprOp::kAffine, kS, true, checked(a.node, kS, true));
  n.k = k;
  return {add_node(n)};
}
VectorRateExpr ExpressionGraph::add(VectorRateExpr a, VectorRateExpr b) {
  return {add_node(op_node(ExprOp::kAdd, kV, true, checked(a.node, kV, true), checked(b.node, kV, true)))};
}
VectorRateExpr ExpressionGraph::sub(VectorRateExpr a, VectorRateExpr b) {
  return {add_node(op_node(ExprOp::kSub, kV, true, checked(a.node, kV, true), checked(b.node, kV, true)))};
}
VectorRateExpr ExpressionGraph::scale(VectorRateExpr a, double k) {
  ExprNode n = op_node(ExprOp::kAffine, kV, true, checked(a.node, kV, true));
  n.k = k;
  return {add_node(n)};
}
ScalarRateExpr ExpressionGraph::component(VectorRateExpr v, int index) {
  if (index < 0 || index > 2) throw UsageError("ExpressionGraph::component: index must be 0, 1 or 2");
  return {add_node(op_node(ExprOp::kComponent, kS, true, checked(v.node, kV, true), -1, index))};
}
VectorRateExpr ExpressionGraph::rotate(FrameExpr f, VectorRateExpr w) {
  return {add_node(
      op_node(ExprOp::kRateRotate, kV, true, checked(f.node, kF, false), checked(w.node, kV, true)))};
}
VectorRateExpr ExpressionGraph::rotate_inverse(FrameExpr f, VectorRateExpr w) {
  return {add_node(
      op_node(ExprOp::kRateRotateInverse, kV, true, checked(f.node, kF, false), checked(w.node, kV, true)))};
}
TwistExpr ExpressionGraph::rotate(FrameExpr f, TwistExpr w) {
  return {add_node(
      op_node(ExprOp::kRateRotate, kF, true, checked(f.node, kF, false), checked(w.node, kF, true)))};
}
TwistExpr ExpressionGraph::rotate_inverse(FrameExpr f, TwistExpr w) {
  return {add_node(
      op_node(ExprOp::kRateRotateInverse, kF, true, checked(f.node, kF, false), checked(w.node, kF, true)))};
}
ScalarRateExpr ExpressionGraph::dot(VectorExpr u, VectorRateExpr w) {
  return {
      add_node(op_node(ExprOp::kRateDot, kS, true, checked(u.node, kV, false), checked(w.node, kV, true)))};
}
VectorRateExpr ExpressionGraph::cross(VectorExpr u, VectorRateExpr w) {
  return {
      add_node(op_node(ExprOp::kRateCross, kV, true, checked(u.node, kV, false), checked(w.node, kV, true)))};
}

// ---- queries --------------------------------------------------------------

std::vector<int> ExpressionGraph::support(int id, const std::vector<Attachment>& attachments) const {
  node(id);
  std::set<int> out;
  std::vector<char> seen(nodes_.size(), 0);
  std::vector<int> stack{id};
  auto add_link = [&](int link) {
    for (int qi : scene_.model.support(link)) out.insert(qi);
  };
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    if (seen[static_cast<std::size_t>(i)]) continue;
    seen[static_cast<std::size_t>(i)] = 1;
    const ExprNode& n = nodes_[static_cast<std::size_t>(i)];
    switch (n.op) {
      case ExprOp::kJointPosition:
        out.insert(n.index);
        break;
      case ExprOp::kCarrierFrame:
        if (n.carrier.kind == CarrierKind::kLink) add_link(n.carrier.index);
        break;
      case ExprOp::kObjectFrame: {
        if (attachments.size() != scene_.objects.size()) {
          throw UsageError("ExpressionGraph::support: " + std::to_string(attachments.size()) +
                           " attachments for " + std::to_string(scene_.objects.size()) + " objects");
        }
        const Attachment& a = attachments[static_cast<std::size_t>(n.index)];
        if (a.kind == AttachmentKind::kGrasped && a.parent >= 0 &&
            a.parent < static_cast<int>(scene_.grippers.size())) {
          add_link(scene_.grippers[static_cast<std::size_t>(a.parent)].link);
        }
        break;
      }
      default:
        break;
    }
    for (int input : n.inputs) {
      if (input >= 0) stack.push_back(input);
    }
  }
  return {out.begin(), out.end()};
}

std::string ExpressionGraph::body_name(const BodyRef& body) const {
  switch (body.kind) {
    case BodyKind::kLink:
      return scene_.model.link(body.index).name;
    case BodyKind::kObstacle:
      return scene_.obstacles.at(static_cast<std::size_t>(body.index)).name;
    case BodyKind::kObject:
      return scene_.objects.at(static_cast<std::size_t>(body.index)).name;
  }
  return "?";
}

BodyRef ExpressionGraph::find_body(std::string_view name, std::string_view field) const {
  const std::string n(name);
  if (const auto l = scene_.model.find_link(n)) return {BodyKind::kLink, *l};
  if (const auto o = scene_.find_obstacle(n)) return {BodyKind::kObstacle, *o};
  if (const auto o = scene_.find_object(n)) return {BodyKind::kObject, *o};
  input_error(field, "unknown body '" + n + "' (not a link, obstacle or object of the scene)");
}

void ExpressionGraph::input_error(std::string_view field, const std::string& reason) const {
  throw InputError(scene_.source_path.empty() ? scene_.name : scene_.source_path, std::string(field), reason);
}

}  // namespace foliate
