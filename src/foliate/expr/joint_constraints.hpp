#pragma once
// Ready-made joint constraints: position limits (position level) and
// velocity limits (velocity level), one row per coordinate, named after the
// joint, in the joint's unit (rad or m; rad/s or m/s).
#include <string>
#include <vector>

#include "foliate/expr/constraint.hpp"

namespace foliate {

/// lower_i <= q_i <= upper_i for the given coordinates (q indices); a
/// coordinate without finite limits (continuous joint) gives no row.
/// Throws UsageError for a coordinate out of range.
Constraint joint_position_limits(ExpressionGraph& graph, const std::vector<int>& coordinates,
                                 std::string name = "joint_limits");

/// -v_max_i <= q̇_i <= v_max_i for the given coordinates.
Constraint joint_velocity_limits(ExpressionGraph& graph, const std::vector<int>& coordinates,
                                 std::string name = "joint_velocity_limits");

/// The coordinates of every actuated joint (JointRole::kActuated), in q order.
std::vector<int> actuated_coordinates(const RobotModel& model);

}  // namespace foliate
