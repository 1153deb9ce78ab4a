#include "foliate/expr/joint_constraints.hpp"

#include <cmath>
#include <utility>

#include "foliate/core/error.hpp"

namespace foliate {
namespace {

const Joint& coordinate_joint(const RobotModel& model, int qi, const char* function) {
  if (qi < 0 || qi >= model.dof()) {
    throw UsageError(std::string(function) + ": coordinate " + std::to_string(qi) +
                     " out of range (model has " + std::to_string(model.dof()) + ")");
  }
  return model.joint(model.joint_of_coordinate(qi));
}

}  // namespace

Constraint joint_position_limits(ExpressionGraph& graph, const std::vector<int>& coordinates,
                                 std::string name) {
  Constraint c(std::move(name), graph);
  const RobotModel& model = graph.scene().model;
  for (int qi : coordinates) {
    const Joint& j = coordinate_joint(model, qi, "joint_position_limits");
    if (!std::isfinite(j.limits.lower) && !std::isfinite(j.limits.upper)) continue;
    c.add_row(j.name, graph.joint_position(qi), Bounds::between(j.limits.lower, j.limits.upper));
  }
  return c;
}

Constraint joint_velocity_limits(ExpressionGraph& graph, const std::vector<int>& coordinates,
                                 std::string name) {
  Constraint c(std::move(name), graph);
  const RobotModel& model = graph.scene().model;
  for (int qi : coordinates) {
    const Joint& j = coordinate_joint(model, qi, "joint_velocity_limits");
    c.add_row(j.name, graph.velocity(graph.joint_position(qi)),
              Bounds::between(-j.limits.velocity, j.limits.velocity));
  }
  return c;
}

std::vector<int> actuated_coordinates(const RobotModel& model) {
  std::vector<int> out;
  for (int qi = 0; qi < model.dof(); ++qi) {
    if (model.joint(model.joint_of_coordinate(qi)).role == JointRole::kActuated) out.push_back(qi);
  }
  return out;
}

}  // namespace foliate
