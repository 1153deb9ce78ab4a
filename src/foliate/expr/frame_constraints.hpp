#pragma once
// Ready-made constraints between frames: pointing (an axis of a frame at a
// target point within an angle), two frames coinciding (closed-chain loop
// closure), and the two-row axis alignment the contact constraints use.
//
// Units (seed 4.3.3, unit-free rows so that one gain fits all): metres for
// positions, radians for angles, unit-quaternion components for rotations.
#include <string>
#include <string_view>
#include <utility>

#include "foliate/expr/constraint.hpp"

namespace foliate {

/// x and y components of the unit quaternion of the shortest rotation that
/// takes e_z to the unit vector u: (-u_y, u_x) / sqrt(2 (1 + u_z)). Both
/// vanish exactly when u = e_z (not at u = -e_z, where they have norm 1 and
/// the pair is singular); near e_z they are half the tilt angles about x
/// and y. Two rows that fix a direction (2 DOF) and leave the turn about it.
std::pair<ScalarExpr, ScalarExpr> swing_components(ExpressionGraph& graph, VectorExpr u);

/// Angle [rad] between the axis `axis` (a unit vector in `frame`) and the
/// direction from the frame's origin to `target` (world point) stays within
/// `max_angle`: one inequality row angle <= max_angle. Throws InputError for
/// an axis that is not a unit vector (within 1e-6) or max_angle outside
/// (0, π].
Constraint pointing_constraint(ExpressionGraph& graph, FrameExpr frame, const Vec3& axis, VectorExpr target,
                               double max_angle, std::string name = "pointing");
/// The same with scene frames by name: `target_offset` is a point in the
/// target frame.
Constraint pointing_constraint(ExpressionGraph& graph, FrameKind kind, std::string_view frame,
                               const Vec3& axis, FrameKind target_kind, std::string_view target,
                               const Vec3& target_offset, double max_angle, std::string name = "pointing");

/// Frames a and b coincide: the position of b's origin in a (rows NAME.position.x/y/z, m) and the
/// quaternion vector of R_a^T R_b (NAME.rotation.x/y/z), all equal to zero. 6 DOF.
Constraint frames_coincide(ExpressionGraph& graph, FrameExpr a, FrameExpr b, std::string name);

/// The loop closure of the robot model named `closure`
/// (RobotModel::loop_closures()); InputError when unknown.
Constraint loop_closure_constraint(ExpressionGraph& graph, std::string_view closure);

}  // namespace foliate
