#include "foliate/expr/frame_constraints.hpp"

#include <cmath>
#include <numbers>
#include <utility>

#include "foliate/core/error.hpp"

namespace foliate {
namespace {
constexpr double kUnitTolerance = 1e-6;
}  // namespace

std::pair<ScalarExpr, ScalarExpr> swing_components(ExpressionGraph& g, VectorExpr u) {
  // 2 cos(φ/2) = sqrt(2 (1 + cos φ)), cos φ = u_z.
  const ScalarExpr denominator = g.sqrt(g.affine(g.component(u, 2), 2.0, 2.0));
  return {g.div(g.affine(g.component(u, 1), -1.0), denominator), g.div(g.component(u, 0), denominator)};
}

Constraint pointing_constraint(ExpressionGraph& g, FrameExpr frame, const Vec3& axis, VectorExpr target,
                               double max_angle, std::string name) {
  const std::string field = "constraints." + name;
  if (!axis.allFinite() || std::abs(axis.norm() - 1.0) > kUnitTolerance) {
    g.input_error(field + ".axis", "must be a unit vector (norm " + std::to_string(axis.norm()) + ")");
  }
  if (!(max_angle > 0.0 && max_angle <= std::numbers::pi)) {
    g.input_error(field + ".max_angle", "must lie in (0, pi] rad (got " + std::to_string(max_angle) + ")");
  }
  const VectorExpr direction = g.rotate(frame, g.constant(axis));
  const VectorExpr to_target = g.sub(target, g.position(frame));
  Constraint c(std::move(name), g);
  c.add_row("angle", g.angle(direction, to_target), Bounds::at_most(max_angle));
  return c;
}

Constraint pointing_constraint(ExpressionGraph& g, FrameKind kind, std::string_view frame, const Vec3& axis,
                               FrameKind target_kind, std::string_view target, const Vec3& target_offset,
                               double max_angle, std::string name) {
  const std::string field = "constraints." + name;
  const FrameExpr f = g.frame(kind, frame, field + ".frame");
  const FrameExpr t = g.frame(target_kind, target, field + ".target");
  return pointing_constraint(g, f, axis, g.transform(t, g.constant(target_offset)), max_angle,
                             std::move(name));
}

Constraint frames_coincide(ExpressionGraph& g, FrameExpr a, FrameExpr b, std::string name) {
  Constraint c(std::move(name), g);
  c.add_rows("position", g.inverse_transform(a, g.position(b)), Bounds::equal(0.0));
  c.add_rows("rotation", g.quaternion_vector(g.relative(a, b)), Bounds::equal(0.0));
  return c;
}

Constraint loop_closure_constraint(ExpressionGraph& g, std::string_view closure) {
  for (const LoopClosure& lc : g.scene().model.loop_closures()) {
    if (lc.name != closure) continue;
    const FrameExpr a = g.compose(g.link_frame(lc.link_a), g.constant(lc.offset_a));
    const FrameExpr b = g.compose(g.link_frame(lc.link_b), g.constant(lc.offset_b));
    return frames_coincide(g, a, b, "loop_closure." + lc.name);
  }
  g.input_error("constraints.loop_closure", "unknown loop closure '" + std::string(closure) + "'");
}

}  // namespace foliate
