#include "foliate/control/mode_switch.hpp"

#include <string>

#include "foliate/core/error.hpp"
#include "foliate/scene/scene_kinematics.hpp"

namespace foliate {

std::vector<Attachment> switched_attachments(const Scene& scene, const RobotData& data, double t,
                                             const std::vector<Attachment>& current,
                                             const std::vector<Attachment>& target) {
  if (current.size() != scene.objects.size() || target.size() != scene.objects.size()) {
    throw UsageError("switched_attachments: " + std::to_string(current.size()) + " current and " +
                     std::to_string(target.size()) + " target attachments for " +
                     std::to_string(scene.objects.size()) + " objects");
  }
  std::vector<Attachment> out = current;
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (current[k].same_mode(target[k])) continue;
    const Iso3 T_world_object = object_pose(scene, data, current[k], t);
    Attachment next = target[k];
    next.relative = attachment_parent_pose(scene, data, next, t).inverse() * T_world_object;
    out[k] = next;
  }
  return out;
}

}  // namespace foliate
