#pragma once
// Evaluates a set of expression-graph nodes (and everything below them) in
// forward mode: one pass in topological order, each node's value and its
// derivative block from its inputs'. The evaluator is immutable (the plan);
// ExpressionData is its per-thread workspace, made once: evaluate()
// allocates nothing.
//
// Derivative block of a node with tangent size m: an m x (dof + 3) row-major
// matrix; columns [0, dof) hold ∂x/∂q (∂v/∂q̇ at velocity level), then
// ∂x/∂t, the velocity ẋ (the value v at velocity level) and the bias ẍ at
// q̈ = 0 (v̇ at q̈ = 0). The first three are pushed through each operation by
// its derivative (a linear map); the bias gets the same push plus the
// operation's second-order term in the input velocities, which is what makes
// it exact.
#include <cstdint>
#include <vector>

#include "foliate/core/types.hpp"
#include "foliate/expr/expression_graph.hpp"
#include "foliate/expr/kinematic_state.hpp"

namespace foliate {

class ExpressionEvaluator;

/// Workspace of one ExpressionEvaluator.
class ExpressionData {
 public:
  explicit ExpressionData(const ExpressionEvaluator& evaluator);

 private:
  friend class ExpressionEvaluator;
  std::vector<double> scalars_;                           // values of scalar and vector nodes
  std::vector<Iso3> frames_;                              // values of frame nodes
  std::vector<double> blocks_;                            // derivative blocks, row-major, concatenated
  std::vector<std::uint64_t> value_stamp_, block_stamp_;  // lazy leaves: cycle of the last evaluation
  std::uint64_t cycle_ = 0;
  const ExpressionEvaluator* owner_ = nullptr;
};

/// Value and derivatives of one node, copied out (tests, inspection).
struct ExprDerivatives {
  MatX jacobian;      // m x dof: ∂x/∂q (velocity level: ∂v/∂q̇)
  VecX time_partial;  // m: ∂x/∂t (velocity level: unused)
  VecX velocity;      // m: ẋ (velocity level: the value v)
  VecX bias;          // m: ẍ at q̈ = 0 (velocity level: v̇ at q̈ = 0)
};

class ExpressionEvaluator {
 public:
  /// Plan for `nodes` and everything they depend on, evaluated on every
  /// call. `lazy_leaves` (frame leaves only: collision bodies) get a slot but
  /// are evaluated only when asked (leaf_pose, leaf_block), at most once per
  /// evaluate(). Throws UsageError for nodes not in `graph` or a lazy node
  /// that is not a frame leaf. The graph must outlive the evaluator.
  ExpressionEvaluator(const ExpressionGraph& graph, const std::vector<int>& nodes,
                      const std::vector<int>& lazy_leaves = {});

  const ExpressionGraph& graph() const { return graph_; }
  int dof() const { return dof_; }
  /// Columns of a derivative block: dof + 3.
  int columns() const { return dof_ + 3; }
  int time_column() const { return dof_; }
  int velocity_column() const { return dof_ + 1; }
  int bias_column() const { return dof_ + 2; }
  /// Nodes evaluated on every call, in evaluation order.
  const std::vector<int>& order() const { return order_; }

  /// Evaluates every planned node for `state` (compute_kinematic_state for
  /// the same scene). Throws UsageError for a state that is not valid or made
  /// for another scene, or data made for another evaluator. No allocation.
  void evaluate(const KinematicState& state, ExpressionData& data) const;

  /// Slot of a planned node (-1 when not planned).
  int slot(int node) const {
    return node >= 0 && node < static_cast<int>(slot_of_.size()) ? slot_of_[static_cast<std::size_t>(node)]
                                                                 : -1;
  }

  // ---- results of the last evaluate() (UsageError for unplanned nodes) -----
  double value(const ExpressionData& data, ScalarExpr x) const;
  Vec3 value(const ExpressionData& data, VectorExpr x) const;
  Iso3 value(const ExpressionData& data, FrameExpr x) const;
  double value(const ExpressionData& data, ScalarRateExpr x) const;
  Vec3 value(const ExpressionData& data, VectorRateExpr x) const;
  Vec6 value(const ExpressionData& data, TwistExpr x) const;
  ExprDerivatives derivatives(const ExpressionData& data, int node) const;

  // ---- direct access (the batch evaluator) -------------------------------
  /// Row-major m x columns() block of a planned node after evaluate().
  const double* block(const ExpressionData& data, int slot) const;
  /// Value storage of a planned scalar or vector node.
  const double* scalar_value(const ExpressionData& data, int slot) const;
  /// T_world_body of a lazy (or planned) frame leaf, evaluated on demand.
  const Iso3& leaf_pose(const KinematicState& state, ExpressionData& data, int slot) const;
  /// Derivative block of a lazy (or planned) frame leaf, evaluated on demand.
  const double* leaf_block(const KinematicState& state, ExpressionData& data, int slot) const;

 private:
  friend class ExpressionData;
  struct Slot {
    int node = -1;
    int value = -1;  // offset into scalars_ or index into frames_
    int block = -1;  // offset into blocks_
  };
  void check(const KinematicState& state, const ExpressionData& data) const;
  void evaluate_node(const KinematicState& state, ExpressionData& data, int slot) const;
  void evaluate_leaf_value(const KinematicState& state, ExpressionData& data, int slot) const;
  int planned_slot(int node, const char* function) const;

  const ExpressionGraph& graph_;
  int dof_ = 0;
  std::vector<int> slot_of_;  // per graph node (up to the largest planned one)
  std::vector<Slot> slots_;
  std::vector<int> order_;        // eager nodes in evaluation order
  std::vector<int> eager_slots_;  // their slots
  std::size_t scalar_count_ = 0, frame_count_ = 0, block_size_ = 0;
};

}  // namespace foliate
