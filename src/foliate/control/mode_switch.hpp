#pragma once
// A mode switch (seed 4.2.1: instantaneous, an explicit decision): the
// objects whose discrete attachment changes get their new attachment with
// the relative pose taken from where they are now, so that no object jumps.
#include <vector>

#include "foliate/model/robot_data.hpp"
#include "foliate/scene/scene.hpp"

namespace foliate {

/// The attachments after switching from `current` to the discrete parts of
/// `target` at time t: for every object whose discrete part differs, the
/// target's kind, parent and feature with T_parent_object = T_world_parent⁻¹
/// T_world_object (both at q, t); the others keep their current attachment.
/// `data` must hold the kinematics of the current q (compute_kinematics).
/// Throws UsageError when the lists' sizes differ from the scene's objects.
std::vector<Attachment> switched_attachments(const Scene& scene, const RobotData& data, double t,
                                             const std::vector<Attachment>& current,
                                             const std::vector<Attachment>& target);

}  // namespace foliate
