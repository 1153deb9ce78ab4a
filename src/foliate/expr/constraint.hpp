#pragma once
// A constraint: named rows over an expression graph, each with its level
// (position: a function g(q, t); velocity: a function v(q, q̇, t)) and its
// bounds lower <= row <= upper (equal bounds make an equality; either side
// may be infinite). Seed eq. 4.3 and 4.4: f = 0 and g <= 0 at position
// level, v = 0 and w <= 0 at velocity level.
//
// Besides fixed rows, a constraint may hold a set of collision-shape pairs
// (distance >= margin): these give one row per pair closer than the
// activation distance, so the number of rows changes from cycle to cycle
// (constraint_set.hpp evaluates them with broad-phase culling).
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "foliate/expr/expression_graph.hpp"
#include "foliate/model/collision_shape.hpp"

namespace foliate {

enum class RowLevel : unsigned char { kPosition, kVelocity };
enum class RowKind : unsigned char { kEquality, kInequality };

const char* to_string(RowLevel level);
const char* to_string(RowKind kind);

/// lower <= row <= upper, in the row's unit.
struct Bounds {
  double lower = 0.0;
  double upper = 0.0;
  static Bounds equal(double target = 0.0) { return {target, target}; }
  static Bounds at_least(double lower) { return {lower, std::numeric_limits<double>::infinity()}; }
  static Bounds at_most(double upper) { return {-std::numeric_limits<double>::infinity(), upper}; }
  static Bounds between(double lower, double upper) { return {lower, upper}; }
};

struct ConstraintRow {
  std::string name;
  RowLevel level = RowLevel::kPosition;
  RowKind kind = RowKind::kEquality;
  int node = -1;      // expression node (scalar or vector, either level)
  int component = 0;  // component of the node's value
  double lower = 0.0;
  double upper = 0.0;
};

/// One collision shape of a distance row set.
struct DistanceShape {
  BodyRef body;
  int shape = 0;        // index into the body's shapes
  int frame_node = -1;  // the body's frame (ExpressionGraph::body_frame)
  CollisionShape geometry;
  double bounding_radius = 0.0;  // about geometry.origin [m]
};

/// Rows distance(a, b) >= margin for shape pairs, each present only while
/// the pair is closer than `activation`.
struct DistanceRowSet {
  double margin = 0.0;      // [m]
  double activation = 0.1;  // [m], >= margin
  std::vector<DistanceShape> shapes;
  std::vector<std::pair<int, int>> pairs;  // indices into shapes (bodies differ)
};

class Constraint {
 public:
  /// An empty constraint over `graph` (which must outlive it).
  Constraint(std::string name, const ExpressionGraph& graph);

  const std::string& name() const { return name_; }
  const ExpressionGraph& graph() const { return *graph_; }
  const std::vector<ConstraintRow>& rows() const { return rows_; }
  const std::optional<DistanceRowSet>& distance_rows() const { return distance_rows_; }

  /// Position-level rows. A vector gives three rows, NAME.x, NAME.y, NAME.z.
  /// Throws UsageError for a handle of another graph, NaN bounds, lower >
  /// upper, or both bounds infinite.
  Constraint& add_row(std::string name, ScalarExpr x, Bounds bounds);
  Constraint& add_rows(const std::string& name, VectorExpr x, Bounds bounds);
  /// Velocity-level rows (a twist gives NAME.vx ... NAME.wz).
  Constraint& add_row(std::string name, ScalarRateExpr v, Bounds bounds);
  Constraint& add_rows(const std::string& name, VectorRateExpr v, Bounds bounds);
  Constraint& add_rows(const std::string& name, TwistExpr v, Bounds bounds);
  /// Component `component` of any node (either level), the general form.
  Constraint& add_row(std::string name, int node, int component, RowLevel level, Bounds bounds);
  /// Distance rows (at most one set per constraint; UsageError otherwise,
  /// and for activation < margin, non-finite values, bad shape indices).
  Constraint& set_distance_rows(DistanceRowSet rows);

 private:
  std::string name_;
  const ExpressionGraph* graph_;
  std::vector<ConstraintRow> rows_;
  std::optional<DistanceRowSet> distance_rows_;
};

}  // namespace foliate
