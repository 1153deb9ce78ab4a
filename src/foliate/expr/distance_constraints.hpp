#pragma once
// Ready-made distance constraints: signed distance >= margin [m] between
// collision-shape pairs, one row per pair closer than the activation
// distance (constraint_set.hpp culls the others with bounding spheres).
//
// Which pairs: those the collision checker checks. Robot link pairs minus the
// checker's excluded pairs (adjacent, rigidly joined, always touching,
// allowed), links against obstacles and objects against links, obstacles
// and each other, minus the scene's allowed pairs and `excluded`. At
// evaluation, with the current attachments, a held object is not kept away
// from its gripper's link and touch links, and a pair gives no row when
// neither body moves with a controllable coordinate (a placed object
// against its table).
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "foliate/expr/constraint.hpp"
#include "foliate/scene/collision_checker.hpp"

namespace foliate {

struct CollisionAvoidanceSettings {
  double margin = 0.0;      // [m] rows: distance >= margin (seed 4.1: penetration must stay negative)
  double activation = 0.1;  // [m] >= margin: farther pairs give no row
  bool self = true;         // robot links against robot links
  bool obstacles = true;    // robot links against obstacles
  bool objects = true;      // objects against links, obstacles and other objects
  /// Body pairs (link, obstacle or object names) that never get rows; an
  /// unknown name is an InputError.
  std::vector<std::pair<std::string, std::string>> excluded;
};

/// Collision avoidance for the whole scene (`checker` must be built for
/// graph.scene()). Throws InputError for unknown names in `excluded` and
/// UsageError for margin > activation or a checker of another scene.
Constraint collision_avoidance(ExpressionGraph& graph, const CollisionChecker& checker,
                               const CollisionAvoidanceSettings& settings = {},
                               std::string name = "collision");

/// distance >= margin between every shape of body `a` and every shape of
/// body `b` (names of links, obstacles or objects; InputError when unknown,
/// equal or without shapes).
Constraint distance_constraint(ExpressionGraph& graph, std::string_view a, std::string_view b, double margin,
                               double activation, std::string name = "distance");

}  // namespace foliate
