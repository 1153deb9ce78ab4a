#pragma once
// Choosing how to enter a mode that can be entered in several discrete ways
// (a cube grasped at one of four quarter turns): the way whose rows are
// nearest to holding now, so that a mode-change controller (its spec's
// `alternative`) steers the shortest way.
#include "foliate/graph/constraint_graph.hpp"
#include "foliate/scene/world_state.hpp"

namespace foliate {

/// The alternative of the change from mode `from` to its neighbour `to`
/// whose entering rows, evaluated at `state` with its attachments, have the
/// smallest sum of squared violations of their bounds (position rows only:
/// they say where the target is; ties go to the lower index). -1 when `to`
/// has no alternatives. Throws UsageError for bad modes or a `to` that is
/// not a neighbour (ConstraintGraph::entering) and for a state of the
/// wrong size. Builds a row set per alternative (allocates: a planner's
/// choice, not a control cycle).
int nearest_alternative(const ConstraintGraph& graph, int from, int to, const WorldState& state);

}  // namespace foliate
