#pragma once
// Disturbances of an execution (seed 4.3.2, 4.3.4: the tracked human arm of
// Fig. 4.9, the camera-measured cube of Benchmark 4), declared in a YAML
// file (docs/execution.md):
//   - a sphere moving along a path of timed waypoints: an obstacle the
//     controllers learn about online, cycle by cycle, and keep their
//     distance from;
//   - a measured pose: at a given time the object turns out to be somewhere
//     other than where the plan assumed (its attachment's relative pose
//     changes, the discrete attachment stays);
//   - a drop: at a given time a held object is released and comes to rest
//     on the surface below it.
#include <optional>
#include <string>
#include <vector>

#include "foliate/core/types.hpp"
#include "foliate/scene/scene.hpp"

namespace foliate {

struct SphereWaypoint {
  double time = 0.0;             // [s], execution time
  Vec3 position = Vec3::Zero();  // sphere centre, world frame [m]
};

/// How a sphere moves from one waypoint to the next, along the straight line.
enum class SphereProfile {
  kMinimumJerk,  // from rest to rest: s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (a reaching human arm; smooth velocity and
                 // acceleration)
  kLinear,  // constant speed on each piece (velocity jumps at the waypoints)
};

/// A sphere moving along straight lines between its waypoints; before the
/// first waypoint's time it waits at the first, after the last it stays at
/// the last.
struct MovingSphere {
  std::string name;                  // obstacle name in the execution scene
  double radius = 0.0;               // [m], > 0
  std::vector<SphereWaypoint> path;  // at least one; times strictly increasing
  SphereProfile profile = SphereProfile::kMinimumJerk;

  Vec3 position_at(double t) const;  // [m]
  /// [m/s]; zero before the first and after the last waypoint (at a
  /// waypoint: the piece that starts there).
  Vec3 velocity_at(double t) const;
  /// [m/s²]; zero outside the path and for the linear profile.
  Vec3 acceleration_at(double t) const;
};

/// The object's true pose differs from the planned one (a camera
/// measurement), from `time` on. Either `pose` (T_world_object as measured)
/// or the offset from where the object is at that time: translation by
/// `offset` (world frame) and rotation by `yaw` about the world z axis
/// through the object origin.
struct PoseMeasurement {
  std::string object;
  int object_index = -1;
  double time = 0.0;           // [s]
  std::optional<Iso3> pose;    // T_world_object
  Vec3 offset = Vec3::Zero();  // [m], world frame (when no pose)
  double yaw = 0.0;            // [rad] (when no pose)

  /// The measured T_world_object given where the state puts the object.
  Iso3 measured(const Iso3& T_world_object) const;
};

/// At `time` the object, if held, is released: it comes to rest on the
/// highest surface below its centre, on the stable face pointing most
/// downward (exec/resting_pose.hpp).
struct ObjectDrop {
  std::string object;
  int object_index = -1;
  double time = 0.0;  // [s]
};

struct Disturbances {
  std::string source;  // the file (errors and logs)
  std::vector<MovingSphere> spheres;
  std::vector<PoseMeasurement> measurements;  // sorted by time (stable)
  std::vector<ObjectDrop> drops;              // sorted by time (stable)

  bool empty() const { return spheres.empty() && measurements.empty() && drops.empty(); }
};

/// Reads a disturbance file against `scene`. Throws InputError(path, line,
/// FIELD, reason) for malformed YAML, unknown keys, an unknown object, a
/// sphere name that a scene body or another sphere already has, a radius
/// that is not positive, a path without waypoints or with times out of
/// order, a negative or non-finite time, a pose that is not a pose.
Disturbances load_disturbances(const std::string& path, const Scene& scene);

/// The same from YAML text; `source` names it in errors.
Disturbances parse_disturbances(const std::string& yaml_text, const std::string& source, const Scene& scene);

}  // namespace foliate
