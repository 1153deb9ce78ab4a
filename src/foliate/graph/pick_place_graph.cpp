// build_pick_place_graph: the modes of a pick / place / hand-over domain as
// the product of every object's attachments, their entering constraints
// and the neighbours that change one object's attachment
// (docs/constraint-graph.md, "The generated graph").
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "foliate/core/error.hpp"
#include "foliate/graph/attachment_constraints.hpp"
#include "foliate/graph/constraint_graph.hpp"
#include "foliate/graph/scene_declarations.hpp"

namespace foliate {
namespace {

// Two unit axes count as the same direction within this (cosine).
constexpr double kSameAxisTolerance = 1e-6;

// One attachment an object can take in the generated graph, with the
// constraints that enter it.
struct Option {
  Attachment attachment;
  std::string label;  // "cube@right_table/bottom", "cube@right_hand/top", "cube@fixed:world"
  std::vector<int> constraints;
  std::vector<std::vector<int>> alternatives;  // discrete grasp angles
  Vec3 approach = Vec3::Zero();                // grasped: approach axis in the object frame
};

class Builder {
 public:
  Builder(const Scene& scene, const PickPlaceGraphSettings& settings)
      : scene_(scene), settings_(settings), graph_(scene, settings.collision) {}

  ConstraintGraph build() {
    if (scene_declares_generated_graph(scene_)) {
      qualify_names_ = names_clash();
      for (int o = 0; o < static_cast<int>(scene_.objects.size()); ++o) options_.push_back(options_of(o));
      enumerate();
      connect();
    }
    add_scene_declarations(graph_);
    graph_.validate();
    return std::move(graph_);
  }

 private:
  // A surface and a gripper of the same name would give two modes one name:
  // then mode names say which is which.
  bool names_clash() const {
    for (const Surface& s : scene_.surfaces) {
      for (const Gripper& g : scene_.grippers) {
        if (s.name == g.name) return true;
      }
    }
    return false;
  }

  std::vector<Option> options_of(int o) {
    const MovableObject& object = scene_.objects[static_cast<std::size_t>(o)];
    std::vector<Option> out;
    for (int s = 0; s < static_cast<int>(scene_.surfaces.size()); ++s) {
      for (int f = 0; f < static_cast<int>(object.faces.size()); ++f) {
        Option option;
        option.attachment.kind = AttachmentKind::kPlaced;
        option.attachment.parent = s;
        option.attachment.feature = f;
        option.label = object.name + "@" + (qualify_names_ ? "surface:" : "") +
                       scene_.surfaces[static_cast<std::size_t>(s)].name + "/" +
                       object.faces[static_cast<std::size_t>(f)].name;
        option.constraints = attachment_constraints(graph_, o, option.attachment).constraints;
        out.push_back(std::move(option));
      }
    }
    for (int gr = 0; gr < static_cast<int>(scene_.grippers.size()); ++gr) {
      const Gripper& gripper = scene_.grippers[static_cast<std::size_t>(gr)];
      for (int k = 0; k < static_cast<int>(object.grasps.size()); ++k) {
        const GraspFamily& family = object.grasps[static_cast<std::size_t>(k)];
        Option option;
        option.attachment.kind = AttachmentKind::kGrasped;
        option.attachment.parent = gr;
        option.attachment.feature = k;
        option.label =
            object.name + "@" + (qualify_names_ ? "gripper:" : "") + gripper.name + "/" + family.name;
        option.approach = family.base.linear().col(2);
        AttachmentConstraints rows = attachment_constraints(graph_, o, option.attachment);
        option.constraints = std::move(rows.constraints);
        option.alternatives = std::move(rows.alternatives);
        out.push_back(std::move(option));
      }
    }
    // Fixed attachments are not generated: an object fixed at a task's start
    // keeps that attachment (the validator forbids changing it).
    for (const Task& task : scene_.tasks) {
      const Attachment& a = task.start.attachments[static_cast<std::size_t>(o)];
      if (a.kind != AttachmentKind::kFixed) continue;
      bool known = false;
      for (const Option& other : out) known = known || other.attachment.same_mode(a);
      if (known) continue;
      Option option;
      option.attachment.kind = AttachmentKind::kFixed;
      option.attachment.parent = a.parent;
      option.label = object.name + "@fixed:" +
                     (a.parent < 0 ? std::string("world")
                                   : scene_.moving_frames[static_cast<std::size_t>(a.parent)].name);
      out.push_back(std::move(option));
    }
    if (out.empty()) {
      throw InputError(
          scene_.source_path, "objects." + object.name,
          "no attachment to generate modes from: the object has no stable face for any surface, no "
          "grasp for any gripper and is fixed at no task's start");
    }
    return out;
  }

  // Every combination of options in which no gripper holds two objects.
  void enumerate() {
    const std::size_t n = options_.size();
    std::vector<int> choice(n, 0);
    std::vector<int> holder(scene_.grippers.size(), -1);
    std::vector<std::vector<int>> combinations;
    auto recurse = [&](auto&& self, std::size_t k) -> void {
      if (k == n) {
        if (static_cast<int>(combinations.size()) >= settings_.max_modes) {
          throw InputError(
              scene_.source_path, "objects",
              "the generated graph has more than " + std::to_string(settings_.max_modes) +
                  " modes (every object's attachments multiply); raise max_modes or use fewer objects");
        }
        combinations.push_back(choice);
        return;
      }
      for (int i = 0; i < static_cast<int>(options_[k].size()); ++i) {
        const Attachment& a = options_[k][static_cast<std::size_t>(i)].attachment;
        int* held =
            a.kind == AttachmentKind::kGrasped ? &holder[static_cast<std::size_t>(a.parent)] : nullptr;
        if (held != nullptr && *held >= 0) continue;
        if (held != nullptr) *held = static_cast<int>(k);
        choice[k] = i;
        self(self, k + 1);
        if (held != nullptr) *held = -1;
      }
    };
    recurse(recurse, 0);
    for (const std::vector<int>& c : combinations) {
      GraphMode mode;
      std::vector<std::vector<int>> alternatives = {{}};
      for (std::size_t k = 0; k < n; ++k) {
        const Option& option = options_[k][static_cast<std::size_t>(c[k])];
        mode.name += (k == 0 ? "" : "+") + option.label;
        mode.attachments.push_back(option.attachment);
        mode.constraints.insert(mode.constraints.end(), option.constraints.begin(), option.constraints.end());
        if (option.alternatives.empty()) continue;
        // Several objects with alternatives: one per combination of theirs.
        std::vector<std::vector<int>> product;
        for (const auto& head : alternatives) {
          for (const auto& tail : option.alternatives) {
            product.push_back(head);
            product.back().insert(product.back().end(), tail.begin(), tail.end());
          }
        }
        alternatives = std::move(product);
      }
      if (alternatives.size() > 1 || !alternatives.front().empty())
        mode.alternatives = std::move(alternatives);
      index_.emplace(c, graph_.add_mode(std::move(mode)));
    }
    combinations_ = std::move(combinations);
  }

  // May object k go from option a to option b in one mode change?
  bool edge(std::size_t k, const Option& a, const Option& b) const {
    const AttachmentKind ka = a.attachment.kind, kb = b.attachment.kind;
    if (ka == AttachmentKind::kFixed || kb == AttachmentKind::kFixed) return false;
    if (ka == AttachmentKind::kPlaced && kb == AttachmentKind::kPlaced) return false;
    if (ka == AttachmentKind::kGrasped && kb == AttachmentKind::kGrasped) {
      if (!settings_.handovers || a.attachment.parent == b.attachment.parent) return false;
      return !(settings_.skip_blocked_grasps && a.approach.dot(b.approach) > 1.0 - kSameAxisTolerance);
    }
    if (!settings_.skip_blocked_grasps) return true;
    const Option& placed = ka == AttachmentKind::kPlaced ? a : b;
    const Option& grasped = ka == AttachmentKind::kPlaced ? b : a;
    // The grasp approaches through the resting face when its approach axis
    // is the face's inward normal: the gripper would sit inside the surface.
    const StableFace& face = scene_.objects[k].faces[static_cast<std::size_t>(placed.attachment.feature)];
    return grasped.approach.dot(-face.normal) <= 1.0 - kSameAxisTolerance;
  }

  void connect() {
    for (const std::vector<int>& c : combinations_) {
      const int from = index_.at(c);
      for (std::size_t k = 0; k < c.size(); ++k) {
        const Option& a = options_[k][static_cast<std::size_t>(c[k])];
        for (int i = 0; i < static_cast<int>(options_[k].size()); ++i) {
          if (i == c[k] || !edge(k, a, options_[k][static_cast<std::size_t>(i)])) continue;
          std::vector<int> other = c;
          other[k] = i;
          const auto to = index_.find(other);
          if (to != index_.end()) graph_.add_neighbour(from, to->second);  // absent: that gripper is busy
        }
      }
    }
  }

  const Scene& scene_;
  const PickPlaceGraphSettings& settings_;
  ConstraintGraph graph_;
  bool qualify_names_ = false;
  std::vector<std::vector<Option>> options_;    // per object
  std::vector<std::vector<int>> combinations_;  // option index per object, per mode
  std::map<std::vector<int>, int> index_;       // combination -> mode index
};

}  // namespace

ConstraintGraph build_pick_place_graph(const Scene& scene, const PickPlaceGraphSettings& settings) {
  if (settings.max_modes < 1) {
    throw UsageError("build_pick_place_graph: max_modes must be >= 1, got " +
                     std::to_string(settings.max_modes));
  }
  return Builder(scene, settings).build();
}

}  // namespace foliate
