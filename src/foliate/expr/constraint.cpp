#include "foliate/expr/constraint.hpp"

#include <cmath>
#include <utility>

#include "foliate/core/error.hpp"

namespace foliate {

const char* to_string(RowLevel level) { return level == RowLevel::kPosition ? "position" : "velocity"; }
const char* to_string(RowKind kind) { return kind == RowKind::kEquality ? "equality" : "inequality"; }

Constraint::Constraint(std::string name, const ExpressionGraph& graph)
    : name_(std::move(name)), graph_(&graph) {}

Constraint& Constraint::add_row(std::string name, int node, int component, RowLevel level, Bounds bounds) {
  const ExprNode& n = graph_->node(node);
  const std::string where = "Constraint '" + name_ + "' row '" + name + "': ";
  if (n.shape == ExprShape::kFrame && level == RowLevel::kPosition) {
    throw UsageError(where + "a frame is not a row: take its position, axes or quaternion vector");
  }
  if (n.rate && level == RowLevel::kPosition)
    throw UsageError(where + "a velocity-level node needs a velocity row");
  if (component < 0 || component >= tangent_size(n.shape)) {
    throw UsageError(where + "component " + std::to_string(component) + " out of range");
  }
  if (std::isnan(bounds.lower) || std::isnan(bounds.upper) || bounds.lower > bounds.upper) {
    throw UsageError(where + "bounds [" + std::to_string(bounds.lower) + ", " + std::to_string(bounds.upper) +
                     "] are not an interval");
  }
  if (std::isinf(bounds.lower) && std::isinf(bounds.upper)) {
    throw UsageError(where + "both bounds are infinite: the row constrains nothing");
  }
  ConstraintRow row;
  row.name = std::move(name);
  row.level = level;
  row.kind = bounds.lower == bounds.upper ? RowKind::kEquality : RowKind::kInequality;
  row.node = node;
  row.component = component;
  row.lower = bounds.lower;
  row.upper = bounds.upper;
  rows_.push_back(std::move(row));
  return *this;
}

Constraint& Constraint::add_row(std::string name, ScalarExpr x, Bounds bounds) {
  return add_row(std::move(name), x.node, 0, RowLevel::kPosition, bounds);
}

Constraint& Constraint::add_rows(const std::string& name, VectorExpr x, Bounds bounds) {
  static const char* const kAxes[] = {".x", ".y", ".z"};
  for (int i = 0; i < 3; ++i) add_row(name + kAxes[i], x.node, i, RowLevel::kPosition, bounds);
  return *this;
}

Constraint& Constraint::add_row(std::string name, ScalarRateExpr v, Bounds bounds) {
  return add_row(std::move(name), v.node, 0, RowLevel::kVelocity, bounds);
}

Constraint& Constraint::add_rows(const std::string& name, VectorRateExpr v, Bounds bounds) {
  static const char* const kAxes[] = {".x", ".y", ".z"};
  for (int i = 0; i < 3; ++i) add_row(name + kAxes[i], v.node, i, RowLevel::kVelocity, bounds);
  return *this;
}

Constraint& Constraint::add_rows(const std::string& name, TwistExpr v, Bounds bounds) {
  static const char* const kAxes[] = {".vx", ".vy", ".vz", ".wx", ".wy", ".wz"};
  for (int i = 0; i < 6; ++i) add_row(name + kAxes[i], v.node, i, RowLevel::kVelocity, bounds);
  return *this;
}

Constraint& Constraint::set_distance_rows(DistanceRowSet rows) {
  const std::string where = "Constraint '" + name_ + "': ";
  if (distance_rows_) throw UsageError(where + "already has distance rows");
  if (!std::isfinite(rows.margin) || !std::isfinite(rows.activation) || rows.activation < rows.margin) {
    throw UsageError(where + "distance rows need finite margin <= activation (margin " +
                     std::to_string(rows.margin) + ", activation " + std::to_string(rows.activation) + ")");
  }
  for (const auto& s : rows.shapes) {
    const ExprNode& n = graph_->node(s.frame_node);
    if (n.shape != ExprShape::kFrame || (n.op != ExprOp::kCarrierFrame && n.op != ExprOp::kObjectFrame)) {
      throw UsageError(where + "a distance shape's frame must be a body frame leaf");
    }
  }
  const int count = static_cast<int>(rows.shapes.size());
  for (const auto& [a, b] : rows.pairs) {
    if (a < 0 || b < 0 || a >= count || b >= count)
      throw UsageError(where + "distance pair index out of range");
    if (rows.shapes[static_cast<std::size_t>(a)].body == rows.shapes[static_cast<std::size_t>(b)].body) {
      throw UsageError(where + "a distance pair joins two shapes of one body");
    }
  }
  distance_rows_ = std::move(rows);
  return *this;
}

}  // namespace foliate
