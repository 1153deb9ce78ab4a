#include "foliate/plan/view_export.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "foliate/core/error.hpp"
#include "foliate/core/pose.hpp"
#include "foliate/model/kinematics.hpp"
#include "foliate/model/robot_data.hpp"
#include "foliate/scene/scene_kinematics.hpp"

namespace foliate {
namespace {

using nlohmann::json;

constexpr int kBundleVersion = 1;
// Exported numbers are rounded to a micrometre / micro-radian: far below what
// a screen shows, and it keeps the page a few times smaller.
constexpr double kRounding = 1e6;

double rounded(double x) { return std::round(x * kRounding) / kRounding; }

json pose_json(const Iso3& pose) {
  const Vec3 t = pose.translation();
  const auto q = wxyz_of(pose);
  return json::array({rounded(t.x()), rounded(t.y()), rounded(t.z()), rounded(q[0]), rounded(q[1]),
                      rounded(q[2]), rounded(q[3])});
}

json vector_json(const VecX& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(rounded(v[i]));
  return out;
}

json shape_json(const CollisionShape& shape) {
  json out{{"type", to_string(shape.type)}, {"origin", pose_json(shape.origin)}};
  switch (shape.type) {
    case ShapeType::kBox:
      out["half_extents"] =
          json::array({shape.half_extents.x(), shape.half_extents.y(), shape.half_extents.z()});
      break;
    case ShapeType::kSphere:
      out["radius"] = shape.radius;
      break;
    case ShapeType::kCylinder:
    case ShapeType::kCapsule:
      out["radius"] = shape.radius;
      out["length"] = shape.length;
      break;
  }
  return out;
}

json shapes_json(const std::vector<CollisionShape>& shapes) {
  json out = json::array();
  for (const auto& shape : shapes) out.push_back(shape_json(shape));
  return out;
}

std::string read_text_file(const std::string& path, const std::string& field) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, field, "cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string indexed(const std::string& name, std::size_t i) { return name + "[" + std::to_string(i) + "]"; }

// Plan coordinate k -> scene q index, for every coordinate of the plan.
std::vector<int> plan_to_scene_coordinates(const Scene& scene, const Plan& plan, const std::string& source) {
  const RobotModel& model = scene.model;
  if (static_cast<int>(plan.coordinates.size()) != model.dof()) {
    throw InputError(source, "coordinates",
                     "plan has " + std::to_string(plan.coordinates.size()) + " coordinates, scene '" +
                         scene.name + "' has " + std::to_string(model.dof()));
  }
  std::vector<int> map(plan.coordinates.size(), -1);
  std::vector<bool> used(static_cast<std::size_t>(model.dof()), false);
  for (std::size_t k = 0; k < plan.coordinates.size(); ++k) {
    const auto joint = model.find_joint(plan.coordinates[k]);
    if (!joint || model.joint(*joint).q_index < 0) {
      throw InputError(source, indexed("coordinates", k),
                       "no moving joint '" + plan.coordinates[k] + "' in scene '" + scene.name + "'");
    }
    const int q_index = model.joint(*joint).q_index;
    if (used[static_cast<std::size_t>(q_index)]) {
      throw InputError(source, indexed("coordinates", k), "joint '" + plan.coordinates[k] + "' listed twice");
    }
    used[static_cast<std::size_t>(q_index)] = true;
    map[k] = q_index;
  }
  return map;
}

// Plan object k -> scene object index.
std::vector<int> plan_to_scene_objects(const Scene& scene, const Plan& plan, const std::string& source) {
  std::vector<int> map;
  for (std::size_t k = 0; k < plan.objects.size(); ++k) {
    const auto index = scene.find_object(plan.objects[k]);
    if (!index) {
      throw InputError(source, indexed("objects", k),
                       "no object '" + plan.objects[k] + "' in scene '" + scene.name + "'");
    }
    if (std::find(map.begin(), map.end(), *index) != map.end()) {
      throw InputError(source, indexed("objects", k), "object '" + plan.objects[k] + "' listed twice");
    }
    map.push_back(*index);
  }
  return map;
}

void check_attachment(const Scene& scene, const Attachment& a, const std::string& source,
                      const std::string& field) {
  int count = 0;
  const char* what = "";
  switch (a.kind) {
    case AttachmentKind::kPlaced:
      count = static_cast<int>(scene.surfaces.size());
      what = "surface";
      break;
    case AttachmentKind::kGrasped:
      count = static_cast<int>(scene.grippers.size());
      what = "gripper";
      break;
    case AttachmentKind::kFixed:
      if (a.parent == -1) return;
      count = static_cast<int>(scene.moving_frames.size());
      what = "moving frame";
      break;
  }
  if (a.parent < 0 || a.parent >= count) {
    throw InputError(source, field + ".parent",
                     std::string("no ") + what + " with index " + std::to_string(a.parent) + " in scene '" +
                         scene.name + "' (it has " + std::to_string(count) + ")");
  }
}

VecX scene_configuration(const VecX& plan_q, const std::vector<int>& coordinate_map, int dof) {
  VecX q = VecX::Zero(dof);
  for (std::size_t k = 0; k < coordinate_map.size(); ++k)
    q[coordinate_map[k]] = plan_q[static_cast<Eigen::Index>(k)];
  return q;
}

std::string attachment_words(const Scene& scene, const std::string& object, const Attachment& a) {
  const auto at = [](const auto& items, int i) { return items.at(static_cast<std::size_t>(i)).name; };
  switch (a.kind) {
    case AttachmentKind::kPlaced:
      return object + " on " + at(scene.surfaces, a.parent);
    case AttachmentKind::kGrasped:
      return object + " in " + at(scene.grippers, a.parent);
    case AttachmentKind::kFixed:
      if (a.parent < 0) return object + " fixed";
      return object + " on " + at(scene.moving_frames, a.parent);
  }
  return object;
}

// "grasp cube (right_gripper)", "place cube on table", "hand over cube
// (left_gripper → right_gripper)".
std::string change_words(const Scene& scene, const std::string& object, const Attachment& from,
                         const Attachment& to) {
  const auto at = [](const auto& items, int i) { return items.at(static_cast<std::size_t>(i)).name; };
  if (to.kind == AttachmentKind::kGrasped && from.kind == AttachmentKind::kGrasped) {
    return "hand over " + object + " (" + at(scene.grippers, from.parent) + " → " +
           at(scene.grippers, to.parent) + ")";
  }
  if (to.kind == AttachmentKind::kGrasped)
    return "grasp " + object + " (" + at(scene.grippers, to.parent) + ")";
  if (to.kind == AttachmentKind::kPlaced) return "place " + object + " on " + at(scene.surfaces, to.parent);
  return "release " + attachment_words(scene, object, to);
}

// Pose of a sampled track at time t: piecewise linear, clamped at the ends.
Iso3 track_pose_at(const ObstacleTrack& track, double t) {
  const auto& times = track.times;
  if (t <= times.front()) return track.poses.front();
  if (t >= times.back()) return track.poses.back();
  const auto upper = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t b = static_cast<std::size_t>(upper - times.begin());
  const std::size_t a = b - 1;
  const double span = times[b] - times[a];
  const double w = span > 0.0 ? (t - times[a]) / span : 1.0;
  Iso3 out = Iso3::Identity();
  out.translation() = (1.0 - w) * track.poses[a].translation() + w * track.poses[b].translation();
  out.linear() = Quat(track.poses[a].linear()).slerp(w, Quat(track.poses[b].linear())).toRotationMatrix();
  return out;
}

void check_track(const ObstacleTrack& track, std::size_t index) {
  const std::string source = "obstacle track '" + track.name + "'";
  const std::string field = indexed("extra_obstacles", index);
  if (track.times.empty()) throw InputError(source, field + ".times", "no samples");
  if (track.times.size() != track.poses.size()) {
    throw InputError(
        source, field + ".poses",
        std::to_string(track.poses.size()) + " poses for " + std::to_string(track.times.size()) + " times");
  }
  for (std::size_t i = 0; i < track.times.size(); ++i) {
    if (!std::isfinite(track.times[i])) throw InputError(source, indexed(field + ".times", i), "not finite");
    if (i > 0 && track.times[i] < track.times[i - 1]) {
      throw InputError(source, indexed(field + ".times", i), "times decrease");
    }
  }
}

}  // namespace

void check_plan_fits_scene(const Scene& scene, const Plan& plan, const std::string& plan_source) {
  if (plan.scene_hash != scene.hash) {
    throw InputError(plan_source, "scene_hash",
                     "plan was made for scene '" + plan.scene + "' with hash " + plan.scene_hash +
                         ", but scene '" + scene.name + "' (" + scene.source_path + ") has hash " +
                         scene.hash);
  }
  plan_to_scene_coordinates(scene, plan, plan_source);
  plan_to_scene_objects(scene, plan, plan_source);
  if (plan.segments.empty()) throw InputError(plan_source, "segments", "the plan has no segments");
  double last_t = -INFINITY;
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const Segment& segment = plan.segments[i];
    const std::string field = indexed("segments", i);
    if (segment.attachments.size() != plan.objects.size()) {
      throw InputError(plan_source, field + ".attachments",
                       std::to_string(segment.attachments.size()) + " attachments for " +
                           std::to_string(plan.objects.size()) + " objects");
    }
    for (std::size_t k = 0; k < segment.attachments.size(); ++k) {
      check_attachment(scene, segment.attachments[k], plan_source, indexed(field + ".attachments", k));
    }
    if (segment.samples.empty()) throw InputError(plan_source, field + ".samples", "no samples");
    for (std::size_t j = 0; j < segment.samples.size(); ++j) {
      const PlanSample& sample = segment.samples[j];
      const std::string sample_field = indexed(field + ".samples", j);
      if (sample.q.size() != static_cast<Eigen::Index>(plan.coordinates.size())) {
        throw InputError(plan_source, sample_field + ".q",
                         "expected " + std::to_string(plan.coordinates.size()) + " values, got " +
                             std::to_string(sample.q.size()));
      }
      if (!std::isfinite(sample.t) || !sample.q.allFinite()) {
        throw InputError(plan_source, sample_field, "not finite");
      }
      if (sample.t < last_t) {
        throw InputError(
            plan_source, sample_field + ".t",
            "time " + std::to_string(sample.t) + " before the previous sample's " + std::to_string(last_t));
      }
      last_t = sample.t;
    }
  }
}

std::string describe_mode(const Scene& scene, const std::vector<std::string>& objects,
                          const std::vector<Attachment>& attachments) {
  std::string out;
  for (std::size_t k = 0; k < attachments.size() && k < objects.size(); ++k) {
    if (!out.empty()) out += ", ";
    out += attachment_words(scene, objects[k], attachments[k]);
  }
  return out;
}

json make_view_bundle(const Scene& scene, const Plan& plan, const std::string& plan_source,
                      const ViewSettings& settings, const std::vector<ObstacleTrack>& extra_obstacles) {
  if (!(settings.max_joint_step > 0.0)) throw UsageError("make_view_bundle: max_joint_step must be > 0");
  if (settings.max_samples < 2) throw UsageError("make_view_bundle: max_samples must be >= 2");
  check_plan_fits_scene(scene, plan, plan_source);
  for (std::size_t i = 0; i < extra_obstacles.size(); ++i) check_track(extra_obstacles[i], i);

  const RobotModel& model = scene.model;
  const std::vector<int> coordinate_map = plan_to_scene_coordinates(scene, plan, plan_source);
  const std::vector<int> object_map = plan_to_scene_objects(scene, plan, plan_source);
  const Task* task = scene.find_task(plan.task);

  json bundle;
  bundle["format"] = "foliate-view-bundle";
  bundle["version"] = kBundleVersion;
  std::string title = plan.scene;
  if (!plan.task.empty()) title += " · " + plan.task;
  if (!plan.planner.empty()) title += " · " + plan.planner;
  bundle["title"] = title;
  bundle["plan"] = {{"source", plan_source},         {"scene", plan.scene},
                    {"scene_hash", plan.scene_hash}, {"task", plan.task},
                    {"planner", plan.planner},       {"seed", plan.seed},
                    {"timed", plan.timed},           {"cost", plan.cost},
                    {"duration", plan.duration()},   {"transitions", plan.transitions()}};

  json coordinates = json::array();
  for (int i = 0; i < model.dof(); ++i) coordinates.push_back(model.joint(model.joint_of_coordinate(i)).name);
  bundle["coordinates"] = coordinates;

  // Robots: URDF text, and the URDF's own joint names for the scene's
  // coordinates (the merged model prefixes them).
  json robots = json::array();
  for (const RobotInfo& robot : scene.robots) {
    json joints = json::array();
    for (int q_index : robot.q_indices) {
      std::string name = model.joint(model.joint_of_coordinate(q_index)).name;
      if (name.compare(0, robot.prefix.size(), robot.prefix) == 0) name.erase(0, robot.prefix.size());
      joints.push_back({{"name", name}, {"q", q_index}});
    }
    robots.push_back({{"name", robot.name},
                      {"prefix", robot.prefix},
                      {"base_pose", pose_json(robot.base_pose)},
                      {"urdf", read_text_file(robot.urdf_path, "robots." + robot.name + ".urdf")},
                      {"joints", joints}});
  }
  bundle["robots"] = robots;

  // Bodies whose pose changes with time get a pose track: sample.tracks[k].
  json tracks = json::array();
  json obstacles = json::array();
  std::vector<int> moving_obstacles;
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const Obstacle& o = scene.obstacles[i];
    int track = -1;
    if (o.frame != "world") {
      track = static_cast<int>(tracks.size());
      tracks.push_back("obstacle:" + o.name);
      moving_obstacles.push_back(static_cast<int>(i));
    }
    obstacles.push_back({{"name", o.name},
                         {"shapes", shapes_json(o.shapes)},
                         {"pose", pose_json(obstacle_pose(scene, static_cast<int>(i), 0.0))},
                         {"track", track}});
  }
  for (const ObstacleTrack& extra : extra_obstacles) {
    const int track = static_cast<int>(tracks.size());
    tracks.push_back("obstacle:" + extra.name);
    obstacles.push_back({{"name", extra.name},
                         {"shapes", shapes_json(extra.shapes)},
                         {"pose", pose_json(extra.poses.front())},
                         {"track", track},
                         {"extra", true}});
  }
  bundle["obstacles"] = obstacles;

  json surfaces = json::array();
  std::vector<int> moving_surfaces;
  for (std::size_t i = 0; i < scene.surfaces.size(); ++i) {
    const Surface& s = scene.surfaces[i];
    int track = -1;
    if (s.frame != "world") {
      track = static_cast<int>(tracks.size());
      tracks.push_back("surface:" + s.name);
      moving_surfaces.push_back(static_cast<int>(i));
    }
    json regions = json::array();
    for (const PlacementRegion& r : s.regions) {
      json goal_for = json::array();
      if (task) {
        for (const ObjectGoal& goal : task->object_goals) {
          const bool named = goal.regions.empty() || std::find(goal.regions.begin(), goal.regions.end(),
                                                               r.name) != goal.regions.end();
          if (goal.surface == s.name && named) goal_for.push_back(goal.object);
        }
      }
      regions.push_back({{"name", r.name},
                         {"min", json::array({r.min.x(), r.min.y()})},
                         {"max", json::array({r.max.x(), r.max.y()})},
                         {"goal", !goal_for.empty()},
                         {"goal_for", goal_for}});
    }
    surfaces.push_back({{"name", s.name},
                        {"obstacle", s.obstacle},
                        {"pose", pose_json(surface_pose(scene, static_cast<int>(i), 0.0))},
                        {"track", track},
                        {"regions", regions}});
  }
  bundle["surfaces"] = surfaces;
  bundle["tracks"] = tracks;

  // Objects the plan moves, then scene objects it does not mention, which
  // stay where the task starts them (or are left out without a task).
  struct ShownObject {
    int scene_index = -1;
    int plan_index = -1;  // -1: not in the plan
    Attachment fixed;     // attachment of an object not in the plan
  };
  std::vector<ShownObject> shown;
  for (std::size_t k = 0; k < object_map.size(); ++k)
    shown.push_back({object_map[k], static_cast<int>(k), {}});
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (std::find(object_map.begin(), object_map.end(), static_cast<int>(i)) != object_map.end()) continue;
    if (task && task->start.attachments.size() == scene.objects.size()) {
      shown.push_back({static_cast<int>(i), -1, task->start.attachments[i]});
    }
  }
  json objects = json::array();
  for (const ShownObject& o : shown) {
    const MovableObject& object = scene.objects[static_cast<std::size_t>(o.scene_index)];
    objects.push_back(
        {{"name", object.name}, {"shapes", shapes_json(object.shapes)}, {"in_plan", o.plan_index >= 0}});
  }
  bundle["objects"] = objects;

  // Segments and transitions.
  json segments = json::array();
  json transitions = json::array();
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const Segment& segment = plan.segments[i];
    const std::string mode = describe_mode(scene, plan.objects, segment.attachments);
    const std::string label = segment.label.empty() ? to_string(segment.kind) : segment.label;
    segments.push_back({{"t0", segment.samples.front().t},
                        {"t1", segment.samples.back().t},
                        {"kind", to_string(segment.kind)},
                        {"label", segment.label},
                        {"mode", mode},
                        {"text", mode.empty() ? label : label + " · " + mode}});
    if (i == 0) continue;
    const Segment& before = plan.segments[i - 1];
    std::string words;
    for (std::size_t k = 0; k < segment.attachments.size(); ++k) {
      if (segment.attachments[k].same_mode(before.attachments[k])) continue;
      if (!words.empty()) words += ", ";
      words += change_words(scene, plan.objects[k], before.attachments[k], segment.attachments[k]);
    }
    if (!words.empty()) {
      transitions.push_back({{"t", segment.samples.front().t},
                             {"from", static_cast<int>(i) - 1},
                             {"to", static_cast<int>(i)},
                             {"text", words}});
    }
  }
  bundle["segments"] = segments;
  bundle["transitions"] = transitions;

  // Timeline: the plan's samples, with sparse steps split so that no
  // coordinate moves more than the step between two exported samples.
  std::vector<std::vector<int>> steps(plan.segments.size());
  long total = 0;
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const auto& samples = plan.segments[i].samples;
    steps[i].assign(samples.size(), 1);
    total += 1;
    for (std::size_t j = 1; j < samples.size(); ++j) {
      const double largest = (samples[j].q - samples[j - 1].q).cwiseAbs().maxCoeff();
      const double parts = std::ceil(largest / settings.max_joint_step);
      steps[i][j] = static_cast<int>(std::clamp(parts, 1.0, static_cast<double>(settings.max_samples)));
      total += steps[i][j];
    }
  }
  if (total > settings.max_samples) {
    // Shrink every split by the same factor; one sample per plan sample stays.
    const double factor = static_cast<double>(settings.max_samples) / static_cast<double>(total);
    for (auto& segment_steps : steps) {
      for (std::size_t j = 1; j < segment_steps.size(); ++j) {
        segment_steps[j] = std::max(1, static_cast<int>(std::floor(segment_steps[j] * factor)));
      }
    }
  }

  RobotData data(model);
  json samples = json::array();
  const auto emit = [&](std::size_t segment_index, double t, const VecX& plan_q) {
    const Segment& segment = plan.segments[segment_index];
    const VecX q = scene_configuration(plan_q, coordinate_map, model.dof());
    compute_kinematics(model, q, data);
    json object_poses = json::array();
    for (const ShownObject& o : shown) {
      const Attachment& a =
          o.plan_index >= 0 ? segment.attachments[static_cast<std::size_t>(o.plan_index)] : o.fixed;
      object_poses.push_back(pose_json(object_pose(scene, data, a, t)));
    }
    json track_poses = json::array();
    for (int i : moving_obstacles) track_poses.push_back(pose_json(obstacle_pose(scene, i, t)));
    for (const ObstacleTrack& extra : extra_obstacles)
      track_poses.push_back(pose_json(track_pose_at(extra, t)));
    for (int i : moving_surfaces) track_poses.push_back(pose_json(surface_pose(scene, i, t)));
    samples.push_back({{"t", rounded(t)},
                       {"s", static_cast<int>(segment_index)},
                       {"q", vector_json(q)},
                       {"objects", object_poses},
                       {"tracks", track_poses}});
  };
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const auto& plan_samples = plan.segments[i].samples;
    emit(i, plan_samples.front().t, plan_samples.front().q);
    for (std::size_t j = 1; j < plan_samples.size(); ++j) {
      const PlanSample& a = plan_samples[j - 1];
      const PlanSample& b = plan_samples[j];
      const int parts = steps[i][j];
      for (int p = 1; p <= parts; ++p) {
        const double w = static_cast<double>(p) / parts;
        emit(i, a.t + w * (b.t - a.t), a.q + w * (b.q - a.q));
      }
    }
  }
  const double t0 = plan.segments.front().samples.front().t;
  const double t1 = plan.segments.back().samples.back().t;
  bundle["timeline"] = {{"t0", rounded(t0)}, {"t1", rounded(t1)}, {"samples", samples}};
  return bundle;
}

std::string render_view_page(const std::string& page_template, const std::string& template_source,
                             const json& bundle) {
  const std::string placeholder = kViewBundlePlaceholder;
  const std::size_t at = page_template.find(placeholder);
  if (at == std::string::npos) {
    throw InputError(template_source, "template",
                     "no " + placeholder + " placeholder: not a foliate viewer template");
  }
  // Inside <script type="application/json"> only "</" (which may end the
  // element) and "<!--" matter; "<\/" and "\u003c" are the same JSON string.
  std::string text = bundle.dump(-1, ' ', false, json::error_handler_t::replace);
  std::string escaped;
  escaped.reserve(text.size() + text.size() / 64);
  for (char c : text) {
    if (c == '<') {
      escaped += "\\u003c";
    } else {
      escaped += c;
    }
  }
  std::string page;
  page.reserve(page_template.size() + escaped.size());
  page.append(page_template, 0, at);
  page += escaped;
  page.append(page_template, at + placeholder.size(), std::string::npos);
  return page;
}

}  // namespace foliate
