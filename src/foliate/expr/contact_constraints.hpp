#pragma once
// Ready-made contact constraints of the pick-and-place domain (seed 4.1):
// an object resting on a surface, and a gripper holding an object.
//
// Placement of object O with stable face F on surface S (region R), rows
// in the surface frame:
//   height       z of O's origin − F.offset = 0                  [m]
//   normal.x/.y  swing components of O's inward face normal
//                (−F.normal) against S's +z: anti-parallel normals  [quaternion components]
//   region.x/.y  R.min <= x, y of O's origin <= R.max             [m]
//   velocity.*   twist of O relative to S, in S, = 0 (velocity level) [m/s, rad/s]
// Two translations and the turn about the normal stay free (3 DOF).
//
// Grasp of object O by gripper G in grasp family K: with the family's base
// frame B = T_world_O · K.base (grasp frame at θ = 0):
//   position.x/y/z  G's grasp-frame origin in B = 0                 [m]
//   approach.x/.y   swing components of G's z axis in B = 0          [quaternion components]
//   angle           θ (G's x axis turned about B's z) within the family's range,
//                   only when the range is not a full turn          [rad]
//   velocity.*      twist of O relative to G's grasp frame, in it, = 0 (velocity level)
// leaving θ free: 5 DOF for a continuous family. With `angle` given (or
// for families that allow only discrete angles, which need it), the three
// approach/angle rows become rotation.x/y/z, the quaternion vector of the
// rotation from the grasp at that angle to G: 6 DOF.
#include <optional>
#include <string>
#include <string_view>

#include "foliate/expr/constraint.hpp"

namespace foliate {

struct ContactRowsSettings {
  bool velocity_rows = true;  // add the zero-relative-twist rows (velocity level)
};

/// Placement by indices into the scene; region -1: no region rows (the whole
/// plane). UsageError for an index out of range.
Constraint placement_constraint(ExpressionGraph& graph, int object, int face, int surface, int region,
                                const ContactRowsSettings& settings = {}, std::string name = "");
/// Placement by names (region empty: no region rows); InputError naming the
/// unknown object, face, surface or region. Default name
/// "placement.OBJECT.FACE@SURFACE[.REGION]".
Constraint placement_constraint(ExpressionGraph& graph, std::string_view object, std::string_view face,
                                std::string_view surface, std::string_view region,
                                const ContactRowsSettings& settings = {}, std::string name = "");

/// Grasp by indices; `angle` [rad] fixes θ (it must lie in the family's
/// range and on its grid for discrete families: InputError otherwise).
Constraint grasp_constraint(ExpressionGraph& graph, int gripper, int object, int family,
                            std::optional<double> angle = std::nullopt,
                            const ContactRowsSettings& settings = {}, std::string name = "");
/// Grasp by names; default name "grasp.GRIPPER.OBJECT.FAMILY".
Constraint grasp_constraint(ExpressionGraph& graph, std::string_view gripper, std::string_view object,
                            std::string_view family, std::optional<double> angle = std::nullopt,
                            const ContactRowsSettings& settings = {}, std::string name = "");

}  // namespace foliate
