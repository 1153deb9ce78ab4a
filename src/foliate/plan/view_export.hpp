#pragma once
// The view bundle: everything the web viewer (viewer/) needs to show a plan in
// its scene, as one JSON value embedded in a self-contained HTML page. The
// format is docs/viewer.md. All kinematics happen here, not in the browser:
// every exported sample carries the world pose of every object and of every
// moving body, so the page only sets joint values and poses and interpolates
// linearly between samples.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "foliate/core/types.hpp"
#include "foliate/model/collision_shape.hpp"
#include "foliate/plan/plan.hpp"
#include "foliate/scene/scene.hpp"

namespace foliate {

struct ViewSettings {
  /// Largest change of any coordinate between two exported samples [rad or
  /// m]: sparse geometric paths are resampled (linearly in q) so that held
  /// objects, whose poses the page interpolates, stay on the gripper.
  double max_joint_step = 0.02;
  /// Most samples exported (> 1); the step grows uniformly to fit.
  int max_samples = 20000;
};

/// Checks that `plan` was made in `scene`: same scene hash, coordinates and
/// objects known to the scene, attachments that name existing parents,
/// samples of the right size with non-decreasing times. Throws
/// InputError(plan_source, field, reason) otherwise.
void check_plan_fits_scene(const Scene& scene, const Plan& plan, const std::string& plan_source);

/// The view bundle of `plan` in `scene` (docs/viewer.md). Reads every robot's
/// URDF text from RobotInfo::urdf_path. `extra_obstacles` (ObstacleTrack,
/// plan.hpp; `foliate view` passes the plan's obstacle_tracks) are drawn as
/// obstacles moving along their samples. Throws InputError for a plan that
/// does not fit the scene (check_plan_fits_scene), an unreadable URDF or a
/// malformed track.
nlohmann::json make_view_bundle(const Scene& scene, const Plan& plan, const std::string& plan_source,
                                const ViewSettings& settings = {},
                                const std::vector<ObstacleTrack>& extra_obstacles = {});

/// "cube in right_gripper, box on lower_table": the discrete mode of a
/// segment in words, one entry per object (names from plan.objects).
std::string describe_mode(const Scene& scene, const std::vector<std::string>& objects,
                          const std::vector<Attachment>& attachments);

/// The marker in the page template (viewer/dist/viewer.html) that the bundle
/// replaces.
inline constexpr const char* kViewBundlePlaceholder = "@FOLIATE_VIEW_BUNDLE@";

/// The page: `page_template` with its first kViewBundlePlaceholder replaced by
/// the bundle's JSON, escaped so that it cannot end the enclosing <script>
/// element. Throws InputError(template_source, "template", ...) when the
/// template has no placeholder.
std::string render_view_page(const std::string& page_template, const std::string& template_source,
                             const nlohmann::json& bundle);

}  // namespace foliate
