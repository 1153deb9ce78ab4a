#include "foliate/expr/kinematic_state.hpp"

#include <optional>
#include <string>

#include "foliate/core/error.hpp"
#include "foliate/model/kinematics.hpp"

namespace foliate {
namespace {

const Iso3 kIdentity = Iso3::Identity();

[[noreturn]] void size_error(const char* what, Eigen::Index got, Eigen::Index want) {
  throw UsageError(std::string("compute_kinematic_state: ") + what + " has " + std::to_string(got) +
                   " entries, the scene needs " + std::to_string(want));
}

[[noreturn]] void bad_attachment(const Scene& scene, std::size_t object, const Attachment& a,
                                 const char* what) {
  throw UsageError("compute_kinematic_state: attachment of object '" + scene.objects[object].name +
                   "' names " + what + " " + std::to_string(a.parent) + " the scene does not have");
}

// Carrier and T_carrier_object of one object under its attachment.
void resolve_object(const Scene& scene, std::size_t object, const Attachment& a, Carrier& carrier,
                    Iso3& offset) {
  auto bad = [&](const char* what) { bad_attachment(scene, object, a, what); };
  switch (a.kind) {
    case AttachmentKind::kGrasped: {
      if (a.parent < 0 || a.parent >= static_cast<int>(scene.grippers.size())) bad("gripper");
      const Gripper& g = scene.grippers[static_cast<std::size_t>(a.parent)];
      carrier = {CarrierKind::kLink, g.link};
      offset = g.grasp_frame * a.relative;
      return;
    }
    case AttachmentKind::kPlaced: {
      if (a.parent < 0 || a.parent >= static_cast<int>(scene.surfaces.size())) bad("surface");
      const Surface& s = scene.surfaces[static_cast<std::size_t>(a.parent)];
      if (s.frame == "world") {
        carrier = {};
      } else {
        const std::optional<int> m = scene.find_moving_frame(s.frame);
        if (!m) bad_attachment(scene, object, a, "a surface on an unknown frame,");
        carrier = {CarrierKind::kMovingFrame, m.value_or(-1)};
      }
      offset = s.pose * a.relative;
      return;
    }
    case AttachmentKind::kFixed:
      if (a.parent >= static_cast<int>(scene.moving_frames.size())) bad("moving frame");
      carrier = a.parent < 0 ? Carrier{} : Carrier{CarrierKind::kMovingFrame, a.parent};
      offset = a.relative;
      return;
  }
  throw UsageError("compute_kinematic_state: bad attachment kind");
}

}  // namespace

KinematicState::KinematicState(const Scene& scene)
    : robot(scene.model),
      q(VecX::Zero(scene.model.dof())),
      dq(VecX::Zero(scene.model.dof())),
      attachments(scene.objects.size()),
      link_velocity(scene.model.links().size(), Vec3::Zero()),
      link_angular_velocity(scene.model.links().size(), Vec3::Zero()),
      link_bias_acceleration(scene.model.links().size(), Vec3::Zero()),
      link_bias_angular_acceleration(scene.model.links().size(), Vec3::Zero()),
      moving_frame_poses(scene.moving_frames.size(), Iso3::Identity()),
      moving_frame_velocities(scene.moving_frames.size(), Vec3::Zero()),
      moving_frame_angular_velocities(scene.moving_frames.size(), Vec3::Zero()),
      moving_frame_accelerations(scene.moving_frames.size(), Vec3::Zero()),
      moving_frame_overridden(scene.moving_frames.size(), 0),
      object_carriers(scene.objects.size()),
      object_offsets(scene.objects.size(), Iso3::Identity()) {}

void compute_kinematic_state(const Scene& scene, const VecX& q, const VecX& dq, double t,
                             const std::vector<Attachment>& attachments, KinematicState& state) {
  const RobotModel& model = scene.model;
  if (q.size() != model.dof()) size_error("q", q.size(), model.dof());
  if (dq.size() != model.dof()) size_error("dq", dq.size(), model.dof());
  if (attachments.size() != scene.objects.size()) {
    size_error("attachments", static_cast<Eigen::Index>(attachments.size()),
               static_cast<Eigen::Index>(scene.objects.size()));
  }
  if (state.link_velocity.size() != model.links().size() ||
      state.moving_frame_poses.size() != scene.moving_frames.size() ||
      state.object_carriers.size() != scene.objects.size()) {
    throw UsageError("compute_kinematic_state: KinematicState was made for another scene");
  }
  state.valid = false;
  compute_kinematics(model, q, state.robot);
  state.q = q;
  state.dq = dq;
  state.time = t;
  for (std::size_t o = 0; o < attachments.size(); ++o) state.attachments[o] = attachments[o];

  // Velocity and bias recursion, parent before child (links are in
  // topological order). The child origin r = p_i - p_p is fixed in the
  // parent except along a prismatic axis, where it also grows by a q̇.
  const std::vector<KinematicStep>& steps = model.kinematic_steps();
  const std::vector<Iso3>& poses = state.robot.link_poses;
  state.link_velocity[0].setZero();
  state.link_angular_velocity[0].setZero();
  state.link_bias_acceleration[0].setZero();
  state.link_bias_angular_acceleration[0].setZero();
  for (std::size_t i = 1; i < steps.size(); ++i) {
    const KinematicStep& step = steps[i];
    const auto p = static_cast<std::size_t>(step.parent_link);
    const Vec3 r = poses[i].translation() - poses[p].translation();
    const Vec3& wp = state.link_angular_velocity[p];
    const Vec3& ap = state.link_bias_angular_acceleration[p];
    const Vec3 wxr = wp.cross(r);
    Vec3 v = state.link_velocity[p] + wxr;
    Vec3 w = wp;
    Vec3 acc = state.link_bias_acceleration[p] + ap.cross(r) + wp.cross(wxr);
    Vec3 alpha = ap;
    if (step.q_index >= 0) {
      const Joint& joint = model.joints()[static_cast<std::size_t>(step.joint)];
      const Vec3 u = state.robot.joint_axes[static_cast<std::size_t>(step.joint)] * dq[step.q_index];
      if (joint.type == JointType::kPrismatic) {
        v += u;
        acc += 2.0 * wp.cross(u);
      } else {
        w += u;
        alpha += wp.cross(u);
      }
    }
    state.link_velocity[i] = v;
    state.link_angular_velocity[i] = w;
    state.link_bias_acceleration[i] = acc;
    state.link_bias_angular_acceleration[i] = alpha;
  }

  for (std::size_t m = 0; m < scene.moving_frames.size(); ++m) {
    if (state.moving_frame_overridden[m]) continue;  // set from outside (set_moving_frame_motion)
    const MovingFrame& frame = scene.moving_frames[m];
    state.moving_frame_poses[m] = frame.pose_at(t);
    state.moving_frame_velocities[m] = frame.linear_velocity;
    state.moving_frame_angular_velocities[m] = frame.angular_velocity;
    state.moving_frame_accelerations[m].setZero();
  }
  for (std::size_t o = 0; o < attachments.size(); ++o) {
    resolve_object(scene, o, attachments[o], state.object_carriers[o], state.object_offsets[o]);
  }
  state.valid = true;
}

namespace {

void check_frame(const KinematicState& state, int frame, const char* function) {
  if (frame < 0 || frame >= static_cast<int>(state.moving_frame_poses.size())) {
    throw UsageError(std::string(function) + ": moving frame " + std::to_string(frame) +
                     " out of range (the scene has " + std::to_string(state.moving_frame_poses.size()) + ")");
  }
}

}  // namespace

void set_moving_frame_motion(KinematicState& state, int frame, const Iso3& pose, const Vec3& linear_velocity,
                             const Vec3& angular_velocity, const Vec3& linear_acceleration) {
  check_frame(state, frame, "set_moving_frame_motion");
  if (!pose.matrix().allFinite() || !linear_velocity.allFinite() || !angular_velocity.allFinite() ||
      !linear_acceleration.allFinite()) {
    throw UsageError("set_moving_frame_motion: moving frame " + std::to_string(frame) +
                     ": pose, twist or acceleration not finite");
  }
  const auto m = static_cast<std::size_t>(frame);
  state.moving_frame_poses[m] = pose;
  state.moving_frame_velocities[m] = linear_velocity;
  state.moving_frame_angular_velocities[m] = angular_velocity;
  state.moving_frame_accelerations[m] = linear_acceleration;
  state.moving_frame_overridden[m] = 1;
}

void clear_moving_frame_motion(KinematicState& state, int frame) {
  check_frame(state, frame, "clear_moving_frame_motion");
  state.moving_frame_overridden[static_cast<std::size_t>(frame)] = 0;
}

const Iso3& carrier_pose(const KinematicState& state, const Carrier& carrier) {
  switch (carrier.kind) {
    case CarrierKind::kWorld:
      return kIdentity;
    case CarrierKind::kLink:
      return state.robot.link_poses[static_cast<std::size_t>(carrier.index)];
    case CarrierKind::kMovingFrame:
      return state.moving_frame_poses[static_cast<std::size_t>(carrier.index)];
  }
  return kIdentity;
}

}  // namespace foliate
