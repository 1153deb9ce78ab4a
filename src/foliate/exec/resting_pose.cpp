#include "foliate/exec/resting_pose.hpp"

#include <cmath>
#include <string>

#include "foliate/core/error.hpp"
#include "foliate/scene/scene_kinematics.hpp"

namespace foliate {
namespace {

constexpr double kUpwardCosine = 0.99;    // a surface whose normal is within ~8° of +z counts as a table
constexpr double kAboveTolerance = 1e-6;  // [m] the origin may lie this little below the plane

// The origin (world) lies over the footprint of surface `s`.
bool over_footprint(const Scene& scene, const Surface& s, const Iso3& T_world_surface, const Vec3& p,
                    double t) {
  if (!s.obstacle.empty()) {
    if (const auto o = scene.find_obstacle(s.obstacle)) {
      const Obstacle& obstacle = scene.obstacles[static_cast<std::size_t>(*o)];
      const Iso3 T_world_obstacle = obstacle_pose(scene, *o, t);
      for (const CollisionShape& shape : obstacle.shapes) {
        const Vec3 local = (T_world_obstacle * shape.origin).inverse() * p;
        if (shape.type == ShapeType::kBox) {
          if (std::abs(local.x()) <= shape.half_extents.x() && std::abs(local.y()) <= shape.half_extents.y())
            return true;
        } else if (local.head<2>().norm() <= shape.bounding_radius()) {
          return true;
        }
      }
      if (!obstacle.shapes.empty()) return false;
    }
  }
  const Vec3 local = T_world_surface.inverse() * p;
  for (const PlacementRegion& region : s.regions) {
    if (local.x() >= region.min.x() && local.x() <= region.max.x() && local.y() >= region.min.y() &&
        local.y() <= region.max.y()) {
      return true;
    }
  }
  return false;
}

}  // namespace

std::optional<Attachment> resting_attachment(const Scene& scene, int object, const Iso3& T_world_object,
                                             double t) {
  if (object < 0 || object >= static_cast<int>(scene.objects.size())) {
    throw UsageError("resting_attachment: object " + std::to_string(object) + " out of range");
  }
  const MovableObject& o = scene.objects[static_cast<std::size_t>(object)];
  if (o.faces.empty()) return std::nullopt;
  const Vec3 p = T_world_object.translation();
  int best = -1;
  double best_height = INFINITY;  // of the origin above the plane [m]
  Iso3 best_pose = Iso3::Identity();
  for (std::size_t i = 0; i < scene.surfaces.size(); ++i) {
    const Surface& s = scene.surfaces[i];
    const Iso3 T_world_surface = surface_pose(scene, static_cast<int>(i), t);
    if (T_world_surface.linear().col(2).dot(Vec3::UnitZ()) < kUpwardCosine) continue;
    const double height = (T_world_surface.inverse() * p).z();
    if (height < -kAboveTolerance || height >= best_height) continue;
    if (!over_footprint(scene, s, T_world_surface, p, t)) continue;
    best = static_cast<int>(i);
    best_height = height;
    best_pose = T_world_surface;
  }
  if (best < 0) return std::nullopt;

  // T_surface_object before the fall; the face whose normal points most
  // down (toward −z of the surface) lands on it.
  const Iso3 T_surface_object = best_pose.inverse() * T_world_object;
  int face = 0;
  double lowest = INFINITY;
  for (std::size_t f = 0; f < o.faces.size(); ++f) {
    const double z = (T_surface_object.linear() * o.faces[f].normal.normalized()).z();
    if (z < lowest) {
      lowest = z;
      face = static_cast<int>(f);
    }
  }
  const StableFace& resting = o.faces[static_cast<std::size_t>(face)];
  const Vec3 normal = T_surface_object.linear() * resting.normal.normalized();
  Iso3 rest = Iso3::Identity();
  rest.linear() = Quat::FromTwoVectors(normal, -Vec3::UnitZ()).toRotationMatrix() * T_surface_object.linear();
  rest.translation() =
      Vec3(T_surface_object.translation().x(), T_surface_object.translation().y(), resting.offset);
  Attachment a;
  a.kind = AttachmentKind::kPlaced;
  a.parent = best;
  a.feature = face;
  a.relative = rest;
  return a;
}

}  // namespace foliate
