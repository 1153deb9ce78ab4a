#include "foliate/expr/contact_constraints.hpp"

#include <cmath>
#include <numbers>
#include <utility>

#include "foliate/core/error.hpp"
#include "foliate/expr/frame_constraints.hpp"

namespace foliate {
namespace {

constexpr double kFullTurnTolerance = 1e-9;  // [rad]
constexpr double kGridTolerance = 1e-9;      // [rad] an angle on a discrete family's grid

void check_index(int index, std::size_t size, const char* what) {
  if (index < 0 || index >= static_cast<int>(size)) {
    throw UsageError(std::string("contact constraint: ") + what + " index " + std::to_string(index) +
                     " out of range");
  }
}

template <typename T>
int find_named(const ExpressionGraph& g, const std::vector<T>& items, std::string_view name,
               const std::string& field, const char* what) {
  std::string known;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == name) return static_cast<int>(i);
    known += (known.empty() ? "" : ", ") + items[i].name;
  }
  g.input_error(field, std::string("unknown ") + what + " '" + std::string(name) +
                           "' (known: " + (known.empty() ? std::string("none") : known) + ")");
}

}  // namespace

Constraint placement_constraint(ExpressionGraph& g, int object, int face, int surface, int region,
                                const ContactRowsSettings& settings, std::string name) {
  const Scene& scene = g.scene();
  check_index(object, scene.objects.size(), "object");
  const MovableObject& o = scene.objects[static_cast<std::size_t>(object)];
  check_index(face, o.faces.size(), "face");
  check_index(surface, scene.surfaces.size(), "surface");
  const Surface& s = scene.surfaces[static_cast<std::size_t>(surface)];
  if (region != -1) check_index(region, s.regions.size(), "region");
  const StableFace& f = o.faces[static_cast<std::size_t>(face)];
  if (name.empty()) {
    name = "placement." + o.name + "." + f.name + "@" + s.name +
           (region >= 0 ? "." + s.regions[static_cast<std::size_t>(region)].name : std::string());
  }
  const FrameExpr S = g.surface_frame(surface);
  const FrameExpr O = g.object_frame(object);
  const VectorExpr p = g.inverse_transform(S, g.position(O));  // O's origin in S [m]
  // The face's inward normal, in S: +z when the face lies on the surface.
  const VectorExpr inward = g.rotate_inverse(S, g.rotate(O, g.constant(Vec3(-f.normal))));
  const auto [nx, ny] = swing_components(g, inward);

  Constraint c(std::move(name), g);
  c.add_row("height", g.affine(g.component(p, 2), 1.0, -f.offset), Bounds::equal(0.0));
  c.add_row("normal.x", nx, Bounds::equal(0.0));
  c.add_row("normal.y", ny, Bounds::equal(0.0));
  if (region >= 0) {
    const PlacementRegion& r = s.regions[static_cast<std::size_t>(region)];
    c.add_row("region.x", g.component(p, 0), Bounds::between(r.min.x(), r.max.x()));
    c.add_row("region.y", g.component(p, 1), Bounds::between(r.min.y(), r.max.y()));
  }
  if (settings.velocity_rows) c.add_rows("velocity", g.relative_twist(S, O), Bounds::equal(0.0));
  return c;
}

Constraint placement_constraint(ExpressionGraph& g, std::string_view object, std::string_view face,
                                std::string_view surface, std::string_view region,
                                const ContactRowsSettings& settings, std::string name) {
  const Scene& scene = g.scene();
  const std::string field = "constraints." + (name.empty() ? std::string("placement") : name);
  const int o = find_named(g, scene.objects, object, field + ".object", "object");
  const int f =
      find_named(g, scene.objects[static_cast<std::size_t>(o)].faces, face, field + ".face", "face");
  const int s = find_named(g, scene.surfaces, surface, field + ".surface", "surface");
  const int r = region.empty() ? -1
                               : find_named(g, scene.surfaces[static_cast<std::size_t>(s)].regions, region,
                                            field + ".region", "region");
  return placement_constraint(g, o, f, s, r, settings, std::move(name));
}

Constraint grasp_constraint(ExpressionGraph& g, int gripper, int object, int family,
                            std::optional<double> angle, const ContactRowsSettings& settings,
                            std::string name) {
  const Scene& scene = g.scene();
  check_index(gripper, scene.grippers.size(), "gripper");
  check_index(object, scene.objects.size(), "object");
  const MovableObject& o = scene.objects[static_cast<std::size_t>(object)];
  check_index(family, o.grasps.size(), "grasp family");
  const GraspFamily& k = o.grasps[static_cast<std::size_t>(family)];
  const Gripper& gr = scene.grippers[static_cast<std::size_t>(gripper)];
  if (name.empty()) name = "grasp." + gr.name + "." + o.name + "." + k.name;
  const std::string field = "constraints." + name;
  const double span = k.angle_max - k.angle_min;
  const bool full_turn = span >= 2.0 * std::numbers::pi - kFullTurnTolerance;
  if (angle) {
    if (!std::isfinite(*angle) ||
        (!full_turn && (*angle < k.angle_min - kGridTolerance || *angle > k.angle_max + kGridTolerance))) {
      g.input_error(field + ".angle", "angle " + std::to_string(*angle) + " rad lies outside grasp family '" +
                                          k.name + "' ([" + std::to_string(k.angle_min) + ", " +
                                          std::to_string(k.angle_max) + "] rad)");
    }
    if (k.angle_step > 0.0) {
      const double steps = (*angle - k.angle_min) / k.angle_step;
      if (std::abs(steps - std::round(steps)) * k.angle_step > kGridTolerance) {
        g.input_error(field + ".angle",
                      "angle " + std::to_string(*angle) + " rad is not one of grasp family '" + k.name +
                          "''s discrete angles (step " + std::to_string(k.angle_step) + " rad)");
      }
    }
  } else if (k.angle_step > 0.0) {
    g.input_error(field + ".angle", "grasp family '" + k.name + "' allows only discrete angles (step " +
                                        std::to_string(k.angle_step) + " rad): the grasp needs an angle");
  }

  const FrameExpr G = g.gripper_frame(gripper);
  const FrameExpr O = g.object_frame(object);
  const FrameExpr B = g.compose(O, g.constant(k.base));  // grasp frame at θ = 0
  Constraint c(std::move(name), g);
  c.add_rows("position", g.inverse_transform(B, g.position(G)), Bounds::equal(0.0));
  if (angle) {
    const FrameExpr target = g.compose(O, g.constant(k.grasp_at(*angle)));
    c.add_rows("rotation", g.quaternion_vector(g.relative(target, G)), Bounds::equal(0.0));
  } else {
    const auto [ax, ay] = swing_components(g, g.rotate_inverse(B, g.axis(G, 2)));
    c.add_row("approach.x", ax, Bounds::equal(0.0));
    c.add_row("approach.y", ay, Bounds::equal(0.0));
    if (!full_turn) {
      // θ measured from the middle of the range, so the range never meets
      // atan2's cut at ±π.
      const double middle = 0.5 * (k.angle_min + k.angle_max);
      const FrameExpr M = g.compose(O, g.constant(k.grasp_at(middle)));
      const VectorExpr x = g.rotate_inverse(M, g.axis(G, 0));
      c.add_row("angle", g.atan2(g.component(x, 1), g.component(x, 0)),
                Bounds::between(-0.5 * span, 0.5 * span));
    }
  }
  if (settings.velocity_rows) c.add_rows("velocity", g.relative_twist(G, O), Bounds::equal(0.0));
  return c;
}

Constraint grasp_constraint(ExpressionGraph& g, std::string_view gripper, std::string_view object,
                            std::string_view family, std::optional<double> angle,
                            const ContactRowsSettings& settings, std::string name) {
  const Scene& scene = g.scene();
  const std::string field = "constraints." + (name.empty() ? std::string("grasp") : name);
  const int gi = find_named(g, scene.grippers, gripper, field + ".gripper", "gripper");
  const int o = find_named(g, scene.objects, object, field + ".object", "object");
  const int k = find_named(g, scene.objects[static_cast<std::size_t>(o)].grasps, family, field + ".grasp",
                           "grasp family");
  return grasp_constraint(g, gi, o, k, angle, settings, std::move(name));
}

}  // namespace foliate
