#include "foliate/graph/attachment_constraints.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>

#include "foliate/core/error.hpp"
#include "foliate/expr/contact_constraints.hpp"

namespace foliate {
namespace {

// "90deg", "-180deg", "22.5deg": an angle in degrees for constraint names.
std::string degrees(double radians) {
  const double deg = radians * 180.0 / std::numbers::pi;
  std::ostringstream out;
  out.precision(6);
  out << (std::abs(deg) < 1e-9 ? 0.0 : deg) << "deg";
  return out.str();
}

// The constraint called `name`, made by `make` and added when the graph
// lacks it.
template <typename Make>
int find_or_add(ConstraintGraph& graph, const std::string& name, int object, Make&& make) {
  const int found = graph.find_constraint(name);
  return found >= 0 ? found : graph.add_constraint(make(), object);
}

int placement(ConstraintGraph& graph, int o, int f, int s, int region) {
  ExpressionGraph& g = graph.expressions();
  const Scene& scene = graph.scene();
  const MovableObject& object = scene.objects[static_cast<std::size_t>(o)];
  const Surface& surface = scene.surfaces[static_cast<std::size_t>(s)];
  if (region >= static_cast<int>(surface.regions.size()) || region < -1) {
    throw UsageError("attachment_constraints: region " + std::to_string(region) +
                     " out of range for surface '" + surface.name + "'");
  }
  std::string name =
      "placement." + object.name + "." + object.faces[static_cast<std::size_t>(f)].name + "@" + surface.name;
  if (region >= 0) name += "." + surface.regions[static_cast<std::size_t>(region)].name;
  return find_or_add(graph, name, o, [&] {
    if (region >= 0 || surface.regions.empty()) return placement_constraint(g, o, f, s, region, {}, name);
    Constraint c = placement_constraint(g, o, f, s, -1, {}, name);
    Eigen::Vector2d lo = surface.regions.front().min, hi = surface.regions.front().max;
    for (const PlacementRegion& r : surface.regions) {
      lo = lo.cwiseMin(r.min);
      hi = hi.cwiseMax(r.max);
    }
    // The node placement_constraint built (identical nodes are merged): the
    // object's origin in the surface frame [m].
    const VectorExpr p = g.inverse_transform(g.surface_frame(s), g.position(g.object_frame(o)));
    c.add_row("region.x", g.component(p, 0), Bounds::between(lo.x(), hi.x()));
    c.add_row("region.y", g.component(p, 1), Bounds::between(lo.y(), hi.y()));
    return c;
  });
}

int grasp(ConstraintGraph& graph, int gripper, int o, int family, std::optional<double> angle) {
  const Scene& scene = graph.scene();
  const MovableObject& object = scene.objects[static_cast<std::size_t>(o)];
  std::string name = "grasp." + scene.grippers[static_cast<std::size_t>(gripper)].name + "." + object.name +
                     "." + object.grasps[static_cast<std::size_t>(family)].name;
  if (angle) name += "@" + degrees(*angle);
  return find_or_add(graph, name, o, [&] {
    return grasp_constraint(graph.expressions(), gripper, o, family, angle, {}, name);
  });
}

}  // namespace

AttachmentConstraints attachment_constraints(ConstraintGraph& graph, int object, const Attachment& attachment,
                                             int region, std::optional<double> angle) {
  const Scene& scene = graph.scene();
  if (object < 0 || object >= static_cast<int>(scene.objects.size())) {
    throw UsageError("attachment_constraints: object " + std::to_string(object) + " out of range");
  }
  const MovableObject& o = scene.objects[static_cast<std::size_t>(object)];
  AttachmentConstraints out;
  switch (attachment.kind) {
    case AttachmentKind::kPlaced:
      if (attachment.parent < 0 || attachment.parent >= static_cast<int>(scene.surfaces.size()) ||
          attachment.feature < 0 || attachment.feature >= static_cast<int>(o.faces.size())) {
        throw UsageError("attachment_constraints: no surface " + std::to_string(attachment.parent) +
                         " or face " + std::to_string(attachment.feature) + " of '" + o.name + "'");
      }
      out.constraints.push_back(placement(graph, object, attachment.feature, attachment.parent, region));
      break;
    case AttachmentKind::kGrasped: {
      if (attachment.parent < 0 || attachment.parent >= static_cast<int>(scene.grippers.size()) ||
          attachment.feature < 0 || attachment.feature >= static_cast<int>(o.grasps.size())) {
        throw UsageError("attachment_constraints: no gripper " + std::to_string(attachment.parent) +
                         " or grasp family " + std::to_string(attachment.feature) + " of '" + o.name + "'");
      }
      const GraspFamily& family = o.grasps[static_cast<std::size_t>(attachment.feature)];
      if (angle || family.angle_step <= 0.0) {
        out.constraints.push_back(grasp(graph, attachment.parent, object, attachment.feature, angle));
      } else {
        // Discrete angles (a parallel gripper on a cube): one 6-DOF grasp per
        // angle, each an alternative.
        for (int j = 0; j < family.angle_count(); ++j) {
          out.alternatives.push_back({grasp(graph, attachment.parent, object, attachment.feature,
                                            family.angle_min + j * family.angle_step)});
        }
      }
      break;
    }
    case AttachmentKind::kFixed:
      break;
  }
  return out;
}

}  // namespace foliate
