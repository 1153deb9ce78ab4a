#pragma once
// Everything the constraint expressions of one control cycle read, computed
// once from (q, q̇, t, attachments): link poses (RobotData), the twist and
// the bias acceleration (the acceleration at q̈ = 0) of every link, the
// poses, twists and accelerations of the scene's moving frames at t (or as
// set from outside: set_moving_frame_motion), and for every object the rigid carrier
// it moves with under its attachment. Expressions never run forward
// kinematics themselves, so all expressions of a cycle share this one pass.
//
// Conventions: world frame; a link's linear velocity and acceleration are
// those of the link frame's origin (classical, not spatial, accelerations);
// angular quantities are the link's. Units m, rad, s.
#include <vector>

#include "foliate/core/types.hpp"
#include "foliate/model/robot_data.hpp"
#include "foliate/scene/scene.hpp"

namespace foliate {

/// What a rigid frame is carried by: the world (fixed), a robot link (moves
/// with q), or a scene moving frame (moves with t).
enum class CarrierKind : unsigned char { kWorld, kLink, kMovingFrame };

struct Carrier {
  CarrierKind kind = CarrierKind::kWorld;
  int index = -1;  // link or moving-frame index; -1 for the world
  bool operator==(const Carrier&) const = default;
};

/// Per-thread workspace for one scene (Model/Data: the scene is the model).
/// Filled by compute_kinematic_state; made once, reused every cycle.
struct KinematicState {
  explicit KinematicState(const Scene& scene);

  RobotData robot;                      // link poses T_world_link, joint axes and origins (world)
  VecX q;                               // configuration [rad | m]
  VecX dq;                              // velocity [rad/s | m/s]
  double time = 0.0;                    // [s]
  std::vector<Attachment> attachments;  // one per scene object

  std::vector<Vec3> link_velocity;                   // v of the link origin [m/s]
  std::vector<Vec3> link_angular_velocity;           // ω [rad/s]
  std::vector<Vec3> link_bias_acceleration;          // a of the link origin at q̈ = 0 [m/s²]
  std::vector<Vec3> link_bias_angular_acceleration;  // ω̇ at q̈ = 0 [rad/s²]

  std::vector<Iso3> moving_frame_poses;               // T_world_frame at `time`, per scene moving frame
  std::vector<Vec3> moving_frame_velocities;          // v of the frame origin (world) [m/s]
  std::vector<Vec3> moving_frame_angular_velocities;  // ω (world) [rad/s]
  std::vector<Vec3> moving_frame_accelerations;       // a of the frame origin (world) [m/s²], 0 in the scene
  /// Per moving frame: its motion was set by set_moving_frame_motion, and
  /// compute_kinematic_state keeps it instead of the scene's MovingFrame
  /// (pose_at(t), constant twist, no acceleration).
  std::vector<char> moving_frame_overridden;

  std::vector<Carrier> object_carriers;  // per object: what it moves with
  std::vector<Iso3> object_offsets;      // per object: T_carrier_object

  bool valid = false;  // set by compute_kinematic_state
};

/// Fills `state` for (q, dq, t, attachments). Throws UsageError when a size
/// does not match the scene (q, dq: scene.model.dof(); one attachment per
/// object) or an attachment names a parent or feature the scene lacks.
/// Allocates nothing.
void compute_kinematic_state(const Scene& scene, const VecX& q, const VecX& dq, double t,
                             const std::vector<Attachment>& attachments, KinematicState& state);

/// Overrides moving frame `frame` of the scene: from now on the
/// compute_kinematic_state calls on `state` take T_world_frame = `pose`, its
/// twist (linear velocity of the frame origin and angular velocity, world
/// frame) and the linear acceleration of its origin (world; the angular
/// velocity is taken as constant) as given, whatever their time, instead of
/// the scene's MovingFrame, until clear_moving_frame_motion. For a body whose motion is
/// measured online rather than known in advance: an executor sets a tracked
/// obstacle's frame every cycle (exec: the disturbance sphere); every
/// expression on that frame (distances to it, their time partials) follows.
/// Writes moving_frame_poses at once. Throws UsageError for a frame out of
/// range or a non-finite value. Allocates nothing.
void set_moving_frame_motion(KinematicState& state, int frame, const Iso3& pose, const Vec3& linear_velocity,
                             const Vec3& angular_velocity = Vec3::Zero(),
                             const Vec3& linear_acceleration = Vec3::Zero());

/// Returns moving frame `frame` to the scene's motion from the next
/// compute_kinematic_state on. Throws UsageError for a frame out of range.
void clear_moving_frame_motion(KinematicState& state, int frame);

/// T_world_carrier.
const Iso3& carrier_pose(const KinematicState& state, const Carrier& carrier);

}  // namespace foliate
