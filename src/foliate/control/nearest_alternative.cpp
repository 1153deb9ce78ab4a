#include "foliate/control/nearest_alternative.hpp"

#include <algorithm>
#include <limits>
#include <vector>

#include "foliate/expr/constraint_set.hpp"

namespace foliate {

int nearest_alternative(const ConstraintGraph& graph, int from, int to, const WorldState& state) {
  const GraphMode& target = graph.mode(to);
  if (target.alternatives.empty()) {
    graph.entering(from, to);  // the same checks of the indices
    return -1;
  }
  int best = -1;
  double best_error = std::numeric_limits<double>::infinity();
  for (int a = 0; a < static_cast<int>(target.alternatives.size()); ++a) {
    std::vector<Constraint> constraints;
    for (int c : graph.entering(from, to, a)) constraints.push_back(graph.constraint(c));
    const ConstraintSet set(graph.expressions(), std::move(constraints), graph.controllable(),
                            state.attachments);
    ConstraintData data(set);
    evaluate(set, state.q, state.dq, state.time, state.attachments, data);
    double error = 0.0;
    for (int i = 0; i < data.rows.count; ++i) {
      if (data.rows.info[static_cast<std::size_t>(i)].level != RowLevel::kPosition) continue;
      const double v = data.rows.value[i];
      const double violation = std::max({0.0, data.rows.lower[i] - v, v - data.rows.upper[i]});
      error += violation * violation;
    }
    if (error < best_error) {
      best_error = error;
      best = a;
    }
  }
  return best < 0 ? 0 : best;  // every error NaN: the first
}

}  // namespace foliate
