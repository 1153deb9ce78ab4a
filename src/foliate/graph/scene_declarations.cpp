// Reads the scene file's `constraint_graph` section (kept by the scene
// loader as a DocumentNode tree) into a ConstraintGraph. The syntax is in
// docs/constraint-graph.md; every access goes through the typed helpers
// below, so that a wrong type or an unknown name is an InputError naming
// the file, the line and the field.
#include "foliate/graph/scene_declarations.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <initializer_list>
#include <locale>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "foliate/core/error.hpp"
#include "foliate/core/pose.hpp"
#include "foliate/expr/distance_constraints.hpp"
#include "foliate/expr/frame_constraints.hpp"
#include "foliate/graph/attachment_constraints.hpp"

namespace foliate {
namespace {

using Node = DocumentNode;
using NodeType = DocumentNode::Type;

constexpr double kUnitTolerance = 1e-6;           // axes and quaternions must be unit within this
constexpr double kDefaultActivationGap = 0.1;     // [m] default activation − margin of a distance
constexpr std::size_t kListedNames = 20;          // names listed after "known:" in messages
const std::string kSection = "constraint_graph";  // field prefix

std::string join(const std::string& path, std::string_view key) { return path + "." + std::string(key); }
std::string index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// Quoted, shortened, printable: for echoing input in messages.
std::string quote(std::string_view text) {
  std::string out = "'";
  for (std::size_t i = 0; i < text.size() && i < 60; ++i) {
    const auto ch = static_cast<unsigned char>(text[i]);
    out += std::isprint(ch) ? static_cast<char>(ch) : '?';
  }
  if (text.size() > 60) out += "...";
  return out + "'";
}

std::string describe(const Node& node) {
  switch (node.type) {
    case NodeType::kNull:
      return "nothing (null)";
    case NodeType::kScalar:
      return quote(node.scalar);
    case NodeType::kSequence:
      return "a list";
    case NodeType::kMap:
      return "a map";
  }
  return "nothing";
}

std::string format_number(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

std::string unknown(const std::string& what, std::string_view name, const std::vector<std::string>& known) {
  std::string out = "unknown " + what + " " + quote(name) + "; known: ";
  if (known.empty()) out += "none";
  for (std::size_t i = 0; i < known.size() && i < kListedNames; ++i) out += (i ? ", " : "") + known[i];
  if (known.size() > kListedNames) out += ", ...";
  return out;
}

template <typename T>
std::vector<std::string> names_of(const std::vector<T>& items) {
  std::vector<std::string> out;
  for (const T& item : items) out.push_back(item.name);
  return out;
}

// A plain finite number, the whole string.
bool parse_plain_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  std::istringstream in(s);
  in.imbue(std::locale::classic());
  in >> out;
  return !in.fail() && (in >> std::ws).eof() && std::isfinite(out);
}

class Reader;

// A map with a fixed set of keys: an unknown key is an error.
class MapView {
 public:
  MapView(const Reader& reader, const Node& node, std::string path,
          std::initializer_list<std::string_view> allowed);

  const Node* find(std::string_view key) const {
    for (std::size_t i = 0; i < node_.keys.size(); ++i) {
      if (node_.keys[i] == key) return &node_.items[i];
    }
    return nullptr;
  }
  bool has(std::string_view key) const { return find(key) != nullptr; }
  const Node& need(std::string_view key) const;
  std::string field(std::string_view key) const { return join(path_, key); }
  const std::string& path() const { return path_; }
  const Node& node() const { return node_; }
  /// At most one of the keys (exactly one when required); "" if none.
  std::string_view one_of(std::initializer_list<std::string_view> keys, bool required) const;

 private:
  const Reader& reader_;
  const Node& node_;
  std::string path_;
};

class Reader {
 public:
  explicit Reader(const Scene& scene) : scene_(scene) {}

  [[noreturn]] void fail(int line, const std::string& field, const std::string& reason) const {
    throw InputError(scene_.source_path, line, field, reason);
  }
  [[noreturn]] void fail(const Node& node, const std::string& field, const std::string& reason) const {
    fail(node.line, field, reason);
  }

  void expect_map(const Node& node, const std::string& field) const {
    if (node.type != NodeType::kMap) fail(node, field, "expected a map, got " + describe(node));
  }
  const Node& list(const Node& node, const std::string& field) const {
    if (node.type != NodeType::kSequence) fail(node, field, "expected a list, got " + describe(node));
    return node;
  }
  const std::string& text(const Node& node, const std::string& field) const {
    if (node.type != NodeType::kScalar) fail(node, field, "expected a string, got " + describe(node));
    return node.scalar;
  }
  std::string name(const Node& node, const std::string& field) const {
    const std::string& s = text(node, field);
    if (s.empty()) fail(node, field, "a name must not be empty");
    for (const char c : s) {
      const auto ch = static_cast<unsigned char>(c);
      if (!std::isprint(ch) || std::isspace(ch)) {
        fail(node, field, "a name must not contain spaces or control characters");
      }
    }
    return s;
  }
  double number(const Node& node, const std::string& field) const {
    double v = 0.0;
    if (node.type != NodeType::kScalar || !parse_plain_number(node.scalar, v)) {
      fail(node, field, "expected a finite number, got " + describe(node));
    }
    return v;
  }
  bool boolean(const Node& node, const std::string& field) const {
    if (node.type == NodeType::kScalar && node.scalar == "true") return true;
    if (node.type == NodeType::kScalar && node.scalar == "false") return false;
    fail(node, field, "expected true or false, got " + describe(node));
  }
  // An angle in radians: a number or a multiple of pi written [-][A*]pi[/B];
  // with `degrees`, a plain number in degrees.
  double angle(const Node& node, const std::string& field, bool degrees) const {
    if (node.type != NodeType::kScalar) fail(node, field, "expected an angle, got " + describe(node));
    std::string s;
    for (const char ch : node.scalar) {
      if (ch != ' ') s += ch;
    }
    double v = 0.0;
    if (parse_plain_number(s, v)) return degrees ? v * std::numbers::pi / 180.0 : v;
    const std::size_t pi_at = s.find("pi");
    if (degrees || pi_at == std::string::npos) {
      fail(node, field,
           std::string("expected ") +
               (degrees ? "a number [deg]" : "a number [rad] or a multiple of pi such as -pi/2") + ", got " +
               describe(node));
    }
    const std::string head = s.substr(0, pi_at), tail = s.substr(pi_at + 2);
    double factor = 1.0, divisor = 1.0;
    if (head == "-") {
      factor = -1.0;
    } else if (!head.empty() &&
               (head.back() != '*' || !parse_plain_number(head.substr(0, head.size() - 1), factor))) {
      fail(node, field, "cannot read angle " + describe(node) + " (write e.g. 3*pi/4)");
    }
    if (!tail.empty() &&
        (tail.front() != '/' || !parse_plain_number(tail.substr(1), divisor) || divisor == 0.0)) {
      fail(node, field, "cannot read angle " + describe(node) + " (write e.g. -pi/2)");
    }
    v = factor * std::numbers::pi / divisor;
    if (!std::isfinite(v)) fail(node, field, "angle is not finite");
    return v;
  }
  // An angle under key K [rad] or K_deg [deg].
  std::optional<double> angle_key(const MapView& m, const std::string& key, bool required) const {
    const std::string deg = key + "_deg";
    const std::string_view present = m.one_of({key, deg}, required);
    if (present.empty()) return std::nullopt;
    return angle(m.need(present), m.field(present), present == deg);
  }
  template <int N>
  Eigen::Matrix<double, N, 1> tuple(const Node& node, const std::string& field,
                                    double (Reader::*element)(const Node&, const std::string&) const) const {
    if (node.type != NodeType::kSequence || node.items.size() != static_cast<std::size_t>(N)) {
      fail(node, field,
           "expected a list of " + std::to_string(N) + " numbers, got " + describe(node) +
               (node.type == NodeType::kSequence ? " of " + std::to_string(node.items.size())
                                                 : std::string()));
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      v[i] = (this->*element)(node.items[static_cast<std::size_t>(i)],
                              index(field, static_cast<std::size_t>(i)));
    }
    return v;
  }
  Vec3 vector3(const Node& node, const std::string& field) const {
    return tuple<3>(node, field, &Reader::number);
  }
  Vec3 unit_vector(const Node& node, const std::string& field) const {
    const Vec3 v = vector3(node, field);
    if (std::abs(v.norm() - 1.0) > kUnitTolerance) {
      fail(node, field,
           "must be a unit vector (norm " + format_number(v.norm()) + "); foliate does not normalise");
    }
    return v;
  }
  // {xyz: [m], rpy: [rad] | rpy_deg: [deg] | quat_wxyz: [w, x, y, z]}.
  Iso3 pose(const Node& node, const std::string& field) const {
    const MapView m(*this, node, field, {"xyz", "rpy", "rpy_deg", "quat_wxyz"});
    const Vec3 xyz = m.has("xyz") ? vector3(m.need("xyz"), m.field("xyz")) : Vec3::Zero();
    const std::string_view rotation = m.one_of({"rpy", "rpy_deg", "quat_wxyz"}, false);
    if (rotation == "quat_wxyz") {
      const Eigen::Vector4d q = tuple<4>(m.need(rotation), m.field(rotation), &Reader::number);
      Iso3 out;
      if (!pose_from_xyz_wxyz(xyz, {q[0], q[1], q[2], q[3]}, out, kUnitTolerance)) {
        fail(m.need(rotation), m.field(rotation),
             "quaternion is not unit (norm " + format_number(q.norm()) + "); foliate does not normalise");
      }
      return out;
    }
    Vec3 rpy = Vec3::Zero();
    if (!rotation.empty()) {
      const bool degrees = rotation == "rpy_deg";
      rpy = tuple<3>(m.need(rotation), m.field(rotation), degrees ? &Reader::degrees : &Reader::radians);
    }
    return pose_from_xyz_rpy(xyz, rpy);
  }
  double radians(const Node& node, const std::string& field) const { return angle(node, field, false); }
  double degrees(const Node& node, const std::string& field) const { return angle(node, field, true); }

  /// Index of the item called `name` in `items`, or an error listing them.
  template <typename T>
  int item(const std::vector<T>& items, const Node& node, const std::string& field,
           const std::string& what) const {
    const std::string n = name(node, field);
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (items[i].name == n) return static_cast<int>(i);
    }
    fail(node, field, unknown(what, n, names_of(items)));
  }

  const Scene& scene() const { return scene_; }

 private:
  const Scene& scene_;
};

MapView::MapView(const Reader& reader, const Node& node, std::string path,
                 std::initializer_list<std::string_view> allowed)
    : reader_(reader), node_(node), path_(std::move(path)) {
  reader_.expect_map(node_, path_);
  for (std::size_t i = 0; i < node_.keys.size(); ++i) {
    if (std::find(allowed.begin(), allowed.end(), node_.keys[i]) != allowed.end()) continue;
    reader_.fail(node_.key_lines[i], field(node_.keys[i]),
                 unknown("key", node_.keys[i], std::vector<std::string>(allowed.begin(), allowed.end())));
  }
}

const Node& MapView::need(std::string_view key) const {
  if (const Node* v = find(key)) return *v;
  reader_.fail(node_, field(key), "missing required key " + quote(key));
}

std::string_view MapView::one_of(std::initializer_list<std::string_view> keys, bool required) const {
  std::string_view present;
  for (const std::string_view k : keys) {
    if (!has(k)) continue;
    if (!present.empty())
      reader_.fail(need(k), field(k), "give only one of " + quote(present) + " and " + quote(k));
    present = k;
  }
  if (required && present.empty()) {
    std::string names;
    for (const std::string_view k : keys) names += (names.empty() ? "" : ", ") + std::string(k);
    reader_.fail(node_, path_, "missing one of: " + names);
  }
  return present;
}

// A constraint declared in the section: where, for messages.
struct Declared {
  int index = -1;  // into graph.constraints()
  std::string field;
  int line = 0;
};

class Declarations {
 public:
  Declarations(ConstraintGraph& graph, const Node& section)
      : graph_(graph), g_(graph.expressions()), scene_(graph.scene()), r_(scene_), section_(section) {}

  void read() {
    const MapView top(r_, section_, kSection, {"generate", "constraints", "shared", "modes"});
    if (top.has("constraints")) read_constraints(top.need("constraints"), top.field("constraints"));
    if (top.has("shared")) read_shared(top.need("shared"), top.field("shared"));
    if (top.has("modes")) read_modes(top.need("modes"), top.field("modes"));
    check_dependence();
  }

 private:
  // ---- constraints ----------------------------------------------------------
  void read_constraints(const Node& node, const std::string& path) {
    r_.expect_map(node, path);
    for (std::size_t i = 0; i < node.keys.size(); ++i) {
      const std::string field = join(path, node.keys[i]);
      const std::string name =
          r_.name(Node{NodeType::kScalar, node.key_lines[i], node.keys[i], {}, {}, {}}, field);
      if (graph_.find_constraint(name) >= 0) {
        r_.fail(node.key_lines[i], field,
                "a constraint called " + quote(name) + " exists already (generated)");
      }
      const Node& spec = node.items[i];
      Constraint c = build(name, spec, field);
      const int index = graph_.add_constraint(std::move(c));
      declared_.push_back({index, field, node.key_lines[i]});
    }
  }

  // Any InputError of the ready-made constraints is reported at the
  // declaration, under its field.
  template <typename Make>
  Constraint guarded(const Node& spec, const std::string& field, Make&& make) {
    try {
      return make();
    } catch (const InputError& e) {
      r_.fail(spec, field, e.reason());
    }
  }

  Constraint build(const std::string& name, const Node& spec, const std::string& field) {
    r_.expect_map(spec, field);
    const Node* type_node = nullptr;
    for (std::size_t i = 0; i < spec.keys.size(); ++i) {
      if (spec.keys[i] == "type") type_node = &spec.items[i];
    }
    if (type_node == nullptr) r_.fail(spec, join(field, "type"), "missing required key 'type'");
    const std::string& type = r_.text(*type_node, join(field, "type"));
    if (type == "pointing") return pointing(name, spec, field);
    if (type == "distance") return distance(name, spec, field);
    if (type == "loop_closure") return loop_closure(name, spec, field);
    if (type == "joint_range") return joint_range(name, spec, field);
    r_.fail(*type_node, join(field, "type"),
            unknown("constraint type", type, {"pointing", "distance", "loop_closure", "joint_range"}));
  }

  // type: pointing — frame, axis (unit, in the frame), target (its origin is
  // the point), max_angle | max_angle_deg in (0, pi].
  Constraint pointing(const std::string& name, const Node& spec, const std::string& field) {
    const MapView m(r_, spec, field, {"type", "frame", "axis", "target", "max_angle", "max_angle_deg"});
    const FrameExpr frame = frame_of(m.need("frame"), m.field("frame"));
    const Vec3 axis = r_.unit_vector(m.need("axis"), m.field("axis"));
    const FrameExpr target = frame_of(m.need("target"), m.field("target"));
    const double max_angle = *r_.angle_key(m, "max_angle", true);
    if (!(max_angle > 0.0) || max_angle > std::numbers::pi) {
      const std::string_view key = m.has("max_angle") ? "max_angle" : "max_angle_deg";
      r_.fail(m.need(key), m.field(key), "must lie in (0, pi] rad, got " + format_number(max_angle) + " rad");
    }
    return guarded(spec, field, [&] {
      return pointing_constraint(g_, frame, axis, g_.position(target), max_angle, name);
    });
  }

  // type: distance — bodies: [a, b] (links, obstacles or objects), margin
  // [m] >= 0, activation [m] >= margin (default margin + 0.1).
  Constraint distance(const std::string& name, const Node& spec, const std::string& field) {
    const MapView m(r_, spec, field, {"type", "bodies", "margin", "activation"});
    const Node& bodies = r_.list(m.need("bodies"), m.field("bodies"));
    if (bodies.items.size() != 2) {
      r_.fail(bodies, m.field("bodies"),
              "expected two body names, got a list of " + std::to_string(bodies.items.size()));
    }
    std::string names[2];
    for (std::size_t k = 0; k < 2; ++k) {
      const std::string f = index(m.field("bodies"), k);
      names[k] = r_.name(bodies.items[k], f);
      if (!is_body(names[k])) {
        std::vector<std::string> known = names_of(scene_.objects);
        for (const auto& o : scene_.obstacles) known.push_back(o.name);
        for (const Link& l : scene_.model.links()) known.push_back(l.name);
        r_.fail(bodies.items[k], f, unknown("body (link, obstacle or object)", names[k], known));
      }
    }
    if (names[0] == names[1]) r_.fail(bodies, m.field("bodies"), "a body's distance to itself");
    const double margin = r_.number(m.need("margin"), m.field("margin"));
    if (margin < 0.0)
      r_.fail(m.need("margin"), m.field("margin"), "must be >= 0, got " + format_number(margin));
    double activation = margin + kDefaultActivationGap;
    if (m.has("activation")) {
      activation = r_.number(m.need("activation"), m.field("activation"));
      if (activation < margin) {
        r_.fail(m.need("activation"), m.field("activation"),
                "must be >= margin (" + format_number(margin) + "), got " + format_number(activation));
      }
    }
    return guarded(spec, field,
                   [&] { return distance_constraint(g_, names[0], names[1], margin, activation, name); });
  }

  // type: loop_closure — closure: a loop closure of the robot model, or
  // frames: [A, B], two frames that must coincide.
  Constraint loop_closure(const std::string& name, const Node& spec, const std::string& field) {
    const MapView m(r_, spec, field, {"type", "closure", "frames"});
    const std::string_view key = m.one_of({"closure", "frames"}, true);
    if (key == "closure") {
      const int closure = r_.item(scene_.model.loop_closures(), m.need(key), m.field(key), "loop closure");
      const LoopClosure& l = scene_.model.loop_closures()[static_cast<std::size_t>(closure)];
      const FrameExpr a = g_.compose(g_.link_frame(l.link_a), g_.constant(l.offset_a));
      const FrameExpr b = g_.compose(g_.link_frame(l.link_b), g_.constant(l.offset_b));
      return frames_coincide(g_, a, b, name);
    }
    const Node& frames = r_.list(m.need(key), m.field(key));
    if (frames.items.size() != 2) {
      r_.fail(frames, m.field(key),
              "expected two frames, got a list of " + std::to_string(frames.items.size()));
    }
    const FrameExpr a = frame_of(frames.items[0], index(m.field(key), 0));
    const FrameExpr b = frame_of(frames.items[1], index(m.field(key), 1));
    return frames_coincide(g_, a, b, name);
  }

  // type: joint_range — joints: {JOINT: [min, max]} in the joint's unit.
  Constraint joint_range(const std::string& name, const Node& spec, const std::string& field) {
    const MapView m(r_, spec, field, {"type", "joints"});
    const Node& joints = m.need("joints");
    r_.expect_map(joints, m.field("joints"));
    if (joints.keys.empty()) r_.fail(joints, m.field("joints"), "needs at least one joint");
    Constraint c(name, g_);
    for (std::size_t i = 0; i < joints.keys.size(); ++i) {
      const std::string f = join(m.field("joints"), joints.keys[i]);
      const auto joint = scene_.model.find_joint(joints.keys[i]);
      if (!joint || scene_.model.joint(*joint).q_index < 0) {
        std::vector<std::string> known;
        for (const Joint& j : scene_.model.joints()) {
          if (j.q_index >= 0) known.push_back(j.name);
        }
        r_.fail(joints.key_lines[i], f, unknown("movable joint", joints.keys[i], known));
      }
      const Joint& j = scene_.model.joint(*joint);
      const Eigen::Vector2d range = r_.tuple<2>(joints.items[i], f, &Reader::radians);
      if (range[0] > range[1]) r_.fail(joints.items[i], f, "min is larger than max");
      if (range[1] < j.limits.lower || range[0] > j.limits.upper) {
        r_.fail(joints.items[i], f,
                "range [" + format_number(range[0]) + ", " + format_number(range[1]) +
                    "] lies outside the joint's limits [" + format_number(j.limits.lower) + ", " +
                    format_number(j.limits.upper) + "]");
      }
      c.add_row(j.name, g_.joint_position(j.q_index), Bounds::between(range[0], range[1]));
    }
    return c;
  }

  bool is_body(const std::string& name) const {
    return scene_.model.find_link(name) || scene_.find_obstacle(name) || scene_.find_object(name);
  }

  // A frame: `world`, or {link | gripper | object | surface | obstacle |
  // frame: NAME, pose: T_named_frame (optional)}.
  FrameExpr frame_of(const Node& node, const std::string& field) {
    if (node.type == NodeType::kScalar && node.scalar == "world") return g_.world();
    if (node.type != NodeType::kMap) {
      r_.fail(node, field,
              "expected 'world' or a map with one of link, gripper, object, surface, obstacle, frame (and an "
              "optional "
              "pose), got " +
                  describe(node));
    }
    const MapView m(r_, node, field, {"link", "gripper", "object", "surface", "obstacle", "frame", "pose"});
    const std::string_view key =
        m.one_of({"link", "gripper", "object", "surface", "obstacle", "frame"}, true);
    const Node& name_node = m.need(key);
    const std::string f = m.field(key);
    FrameExpr frame;
    if (key == "link") {
      const std::string n = r_.name(name_node, f);
      const auto link = scene_.model.find_link(n);
      if (!link) r_.fail(name_node, f, unknown("link", n, names_of(scene_.model.links())));
      frame = g_.link_frame(*link);
    } else if (key == "gripper") {
      frame = g_.gripper_frame(r_.item(scene_.grippers, name_node, f, "gripper"));
    } else if (key == "object") {
      frame = g_.object_frame(r_.item(scene_.objects, name_node, f, "object"));
    } else if (key == "surface") {
      frame = g_.surface_frame(r_.item(scene_.surfaces, name_node, f, "surface"));
    } else if (key == "obstacle") {
      frame = g_.obstacle_frame(r_.item(scene_.obstacles, name_node, f, "obstacle"));
    } else {
      frame = g_.moving_frame(r_.item(scene_.moving_frames, name_node, f, "moving frame"));
    }
    if (m.has("pose")) frame = g_.compose(frame, g_.constant(r_.pose(m.need("pose"), m.field("pose"))));
    return frame;
  }

  // ---- shared ---------------------------------------------------------------
  void read_shared(const Node& node, const std::string& path) {
    r_.list(node, path);
    for (std::size_t i = 0; i < node.items.size(); ++i) {
      const std::string f = index(path, i);
      const Declared& d = declared(node.items[i], f);
      if (is_shared(d.index)) r_.fail(node.items[i], f, "listed twice");
      graph_.add_shared(d.index);
    }
  }

  // A constraint declared in this section, by name.
  const Declared& declared(const Node& node, const std::string& field) const {
    const std::string n = r_.name(node, field);
    for (const Declared& d : declared_) {
      if (graph_.constraint(d.index).name() == n) return d;
    }
    std::vector<std::string> known;
    for (const Declared& d : declared_) known.push_back(graph_.constraint(d.index).name());
    r_.fail(node, field, unknown("declared constraint", n, known));
  }

  bool is_shared(int index) const {
    return std::find(graph_.shared().begin(), graph_.shared().end(), index) != graph_.shared().end();
  }

  // ---- modes ----------------------------------------------------------------
  void read_modes(const Node& node, const std::string& path) {
    r_.list(node, path);
    std::set<std::string> seen;
    std::vector<std::pair<int, std::pair<const Node*, std::string>>> neighbours;  // mode, list, field
    for (std::size_t i = 0; i < node.items.size(); ++i) {
      const std::string f = index(path, i);
      const MapView m(r_, node.items[i], f, {"name", "attachments", "constraints", "neighbours"});
      const std::string name = r_.name(m.need("name"), m.field("name"));
      if (!seen.insert(name).second)
        r_.fail(m.need("name"), m.field("name"), "mode " + quote(name) + " declared twice");
      int mode = -1;
      if (m.has("attachments")) {
        mode = new_mode(name, m);
      } else {
        mode = find_mode(name);
        if (mode < 0) {
          r_.fail(m.need("name"), m.field("name"),
                  unknown("mode", name, mode_names()) + " (give 'attachments' to declare a new mode)");
        }
      }
      if (m.has("constraints")) {
        const Node& list = r_.list(m.need("constraints"), m.field("constraints"));
        for (std::size_t k = 0; k < list.items.size(); ++k) {
          const std::string fk = index(m.field("constraints"), k);
          const std::string c_name = r_.name(list.items[k], fk);
          const int c = graph_.find_constraint(c_name);
          if (c < 0) {
            std::vector<std::string> known;
            for (const Constraint& each : graph_.constraints()) known.push_back(each.name());
            r_.fail(list.items[k], fk, unknown("constraint", c_name, known));
          }
          if (is_shared(c))
            r_.fail(list.items[k], fk, "constraint " + quote(c_name) + " is shared by every mode");
          const auto& own = graph_.mode(mode).constraints;
          if (std::find(own.begin(), own.end(), c) != own.end()) {
            r_.fail(list.items[k], fk,
                    "mode " + quote(name) + " has constraint " + quote(c_name) + " already");
          }
          graph_.add_mode_constraint(mode, c);
        }
      }
      if (m.has("neighbours")) neighbours.push_back({mode, {&m.need("neighbours"), m.field("neighbours")}});
    }
    // Neighbours last, so that a mode may name one declared after it.
    for (const auto& [mode, where] : neighbours) {
      const Node& list = r_.list(*where.first, where.second);
      for (std::size_t k = 0; k < list.items.size(); ++k) {
        const std::string fk = index(where.second, k);
        const std::string n = r_.name(list.items[k], fk);
        const int other = find_mode(n);
        if (other < 0) r_.fail(list.items[k], fk, unknown("mode", n, mode_names()));
        if (other == mode) r_.fail(list.items[k], fk, "a mode cannot neighbour itself");
        graph_.add_neighbour(mode, other);
        graph_.add_neighbour(other, mode);
      }
    }
  }

  int find_mode(const std::string& name) const {
    for (std::size_t i = 0; i < graph_.modes().size(); ++i) {
      if (graph_.modes()[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }

  std::vector<std::string> mode_names() const { return names_of(graph_.modes()); }

  // A new mode: every object's attachment, with its entering constraints.
  int new_mode(const std::string& name, const MapView& m) {
    if (find_mode(name) >= 0)
      r_.fail(m.need("name"), m.field("name"), "a mode called " + quote(name) + " exists already");
    const Node& node = m.need("attachments");
    const std::string path = m.field("attachments");
    r_.expect_map(node, path);
    GraphMode mode;
    mode.name = name;
    std::vector<std::optional<Attachment>> attachments(scene_.objects.size());
    std::vector<AttachmentConstraints> rows(scene_.objects.size());
    std::vector<int> holder(scene_.grippers.size(), -1);
    for (std::size_t i = 0; i < node.keys.size(); ++i) {
      const std::string f = join(path, node.keys[i]);
      const Node key{NodeType::kScalar, node.key_lines[i], node.keys[i], {}, {}, {}};
      const int object = r_.item(scene_.objects, key, f, "object");
      attachments[static_cast<std::size_t>(object)] =
          attachment(object, node.items[i], f, rows[static_cast<std::size_t>(object)]);
      const Attachment& a = *attachments[static_cast<std::size_t>(object)];
      if (a.kind == AttachmentKind::kGrasped) {
        int& h = holder[static_cast<std::size_t>(a.parent)];
        if (h >= 0) {
          r_.fail(node.items[i], f,
                  "gripper " + quote(scene_.grippers[static_cast<std::size_t>(a.parent)].name) + " holds " +
                      quote(scene_.objects[static_cast<std::size_t>(h)].name) + " already");
        }
        h = object;
      }
    }
    std::vector<std::vector<int>> alternatives = {{}};
    for (std::size_t k = 0; k < scene_.objects.size(); ++k) {
      if (!attachments[k]) {
        r_.fail(
            node, path,
            "no attachment for object " + quote(scene_.objects[k].name) + " (a mode gives every object's)");
      }
      mode.attachments.push_back(*attachments[k]);
      mode.constraints.insert(mode.constraints.end(), rows[k].constraints.begin(), rows[k].constraints.end());
      if (rows[k].alternatives.empty()) continue;
      std::vector<std::vector<int>> product;
      for (const auto& head : alternatives) {
        for (const auto& tail : rows[k].alternatives) {
          product.push_back(head);
          product.back().insert(product.back().end(), tail.begin(), tail.end());
        }
      }
      alternatives = std::move(product);
    }
    if (alternatives.size() > 1 || !alternatives.front().empty()) mode.alternatives = std::move(alternatives);
    if (const int same = graph_.find_mode(mode.attachments); same >= 0) {
      r_.fail(node, path,
              "mode " + quote(name) + " has the attachments of mode " + quote(graph_.mode(same).name) +
                  " (to add constraints or neighbours to it, give its name without attachments)");
    }
    return graph_.add_mode(std::move(mode));
  }

  // {placed: {surface, face, region}} | {grasped: {gripper, grasp, angle |
  // angle_deg}} | {fixed: {frame}} (frame: world or a moving frame).
  Attachment attachment(int object, const Node& node, const std::string& field, AttachmentConstraints& rows) {
    const MapView outer(r_, node, field, {"placed", "grasped", "fixed"});
    const std::string_view kind = outer.one_of({"placed", "grasped", "fixed"}, true);
    const std::string f = outer.field(kind);
    const MovableObject& o = scene_.objects[static_cast<std::size_t>(object)];
    Attachment a;
    int region = -1;
    std::optional<double> angle;
    if (kind == "placed") {
      const MapView m(r_, outer.need(kind), f, {"surface", "face", "region"});
      a.kind = AttachmentKind::kPlaced;
      a.parent = r_.item(scene_.surfaces, m.need("surface"), m.field("surface"), "surface");
      a.feature = r_.item(o.faces, m.need("face"), m.field("face"), "face of " + quote(o.name));
      if (m.has("region")) {
        const Surface& s = scene_.surfaces[static_cast<std::size_t>(a.parent)];
        region = r_.item(s.regions, m.need("region"), m.field("region"), "region of " + quote(s.name));
      }
    } else if (kind == "grasped") {
      const MapView m(r_, outer.need(kind), f, {"gripper", "grasp", "angle", "angle_deg"});
      a.kind = AttachmentKind::kGrasped;
      a.parent = r_.item(scene_.grippers, m.need("gripper"), m.field("gripper"), "gripper");
      a.feature = r_.item(o.grasps, m.need("grasp"), m.field("grasp"), "grasp of " + quote(o.name));
      angle = r_.angle_key(m, "angle", false);
    } else {
      const MapView m(r_, outer.need(kind), f, {"frame"});
      a.kind = AttachmentKind::kFixed;
      if (m.has("frame") &&
          !(m.need("frame").type == NodeType::kScalar && m.need("frame").scalar == "world")) {
        a.parent = r_.item(scene_.moving_frames, m.need("frame"), m.field("frame"),
                           "frame (world or a moving frame)");
      }
    }
    try {
      rows = attachment_constraints(graph_, object, a, region, angle);
    } catch (const InputError& e) {
      r_.fail(outer.need(kind), f, e.reason());
    }
    return a;
  }

  // ---- dependence -----------------------------------------------------------
  // Does constraint c move with a controllable coordinate under attachments?
  bool depends(const Constraint& c, const std::vector<Attachment>& attachments) const {
    auto moves = [&](int node) {
      for (int i : g_.support(node, attachments)) {
        if (controllable_[static_cast<std::size_t>(i)]) return true;
      }
      return false;
    };
    for (const ConstraintRow& row : c.rows()) {
      if (moves(row.node)) return true;
    }
    if (c.distance_rows()) {
      for (const DistanceShape& s : c.distance_rows()->shapes) {
        if (moves(s.frame_node)) return true;
      }
    }
    return false;
  }

  std::string controllable_names() const {
    std::string out;
    int listed = 0;
    for (int i : graph_.controllable()) {
      if (listed++ == 14) {
        out += ", ...";
        break;
      }
      out += (out.empty() ? "" : ", ") + scene_.model.joint(scene_.model.joint_of_coordinate(i)).name;
    }
    return out.empty() ? "none" : out;
  }

  void check_dependence() {
    controllable_.assign(static_cast<std::size_t>(scene_.model.dof()), 0);
    for (int i : graph_.controllable()) controllable_[static_cast<std::size_t>(i)] = 1;
    for (const Declared& d : declared_) {
      const Constraint& c = graph_.constraint(d.index);
      const bool shared = is_shared(d.index);
      bool used = shared, some = false;
      for (const GraphMode& mode : graph_.modes()) {
        const bool holds = shared || std::find(mode.constraints.begin(), mode.constraints.end(), d.index) !=
                                         mode.constraints.end();
        const bool moves = depends(c, mode.attachments);
        some = some || moves;
        if (!holds) continue;
        used = true;
        if (!moves) {
          r_.fail(d.line, d.field,
                  "depends on no controllable coordinate in mode " + quote(mode.name) +
                      (shared ? " (it is shared by every mode)" : "") +
                      "; controllable: " + controllable_names());
        }
      }
      if (used) continue;
      // Not held by any mode: it must move in some mode (or, in a graph
      // without modes, in some task's start).
      for (const Task& task : scene_.tasks) some = some || depends(c, task.start.attachments);
      if (!some && (!graph_.modes().empty() || !scene_.tasks.empty())) {
        r_.fail(d.line, d.field,
                "depends on no controllable coordinate in any mode; controllable: " + controllable_names());
      }
    }
  }

  ConstraintGraph& graph_;
  ExpressionGraph& g_;
  const Scene& scene_;
  Reader r_;
  const Node& section_;
  std::vector<Declared> declared_;
  std::vector<char> controllable_;  // per coordinate
};

}  // namespace

bool scene_declares_generated_graph(const Scene& scene) {
  if (!scene.constraint_graph) return true;
  const Reader r(scene);
  const Node& section = *scene.constraint_graph;
  r.expect_map(section, kSection);
  for (std::size_t i = 0; i < section.keys.size(); ++i) {
    if (section.keys[i] == "generate") return r.boolean(section.items[i], join(kSection, "generate"));
  }
  return true;
}

void add_scene_declarations(ConstraintGraph& graph) {
  const Scene& scene = graph.scene();
  if (!scene.constraint_graph) return;
  scene_declares_generated_graph(scene);  // the section's shape and its `generate`
  Declarations(graph, *scene.constraint_graph).read();
}

}  // namespace foliate
