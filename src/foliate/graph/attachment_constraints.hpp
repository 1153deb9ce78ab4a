#pragma once
// The constraints that must hold to enter an object's attachment (seed
// 4.1): a placement's rows (face on surface, inside a region, zero relative
// twist) or a grasp's (gripper at a grasp of the family, zero relative
// twist), made once per graph and found by name afterwards.
#include <optional>
#include <vector>

#include "foliate/graph/constraint_graph.hpp"

namespace foliate {

/// Entering rows of one attachment: `constraints` must all hold, and one of
/// `alternatives` when there are any (a grasp family with discrete angles).
struct AttachmentConstraints {
  std::vector<int> constraints;
  std::vector<std::vector<int>> alternatives;
};

/// The entering constraints of object `object` taking `attachment`'s
/// discrete part, added to `graph` with the object as their subject (or
/// found there by name when added before):
/// - placed (surface s, face f): placement_constraint with region rows for
///   `region` of s, or, with region -1, for the bounding rectangle of all of
///   s's regions (none when s has no regions). Name
///   "placement.OBJECT.FACE@SURFACE[.REGION]".
/// - grasped (gripper, family): with `angle`, the 6-DOF grasp at that angle
///   (name "grasp.GRIPPER.OBJECT.FAMILY@ANGLEdeg"); without, for a family
///   with discrete angles one such grasp per angle, each an alternative; for
///   a continuous family the 5-DOF grasp with the angle free
///   ("grasp.GRIPPER.OBJECT.FAMILY").
/// - fixed: nothing (a fixed object never changes its attachment).
/// UsageError for indices the scene lacks; InputError (from the ready-made
/// constraints) for an angle off the family's range or grid.
AttachmentConstraints attachment_constraints(ConstraintGraph& graph, int object, const Attachment& attachment,
                                             int region = -1, std::optional<double> angle = std::nullopt);

}  // namespace foliate
