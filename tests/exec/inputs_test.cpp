// The executor's inputs: disturbance files (values, sphere motion, measured
// poses, and every bad input naming file, line and field), controller
// sequence files, the plan format's obstacle_tracks (round trip, old files,
// bad tracks), and where a dropped object comes to rest.
#include <gtest/gtest.h>

#include <fstream>

#include "exec_test_support.hpp"
#include "foliate/core/error.hpp"
#include "foliate/core/pose.hpp"
#include "foliate/exec/controller_sequence.hpp"
#include "foliate/exec/disturbances.hpp"
#include "foliate/exec/resting_pose.hpp"
#include "foliate/plan/plan_json.hpp"
#include "foliate/scene/scene_kinematics.hpp"

namespace foliate {
namespace {

using testing::ch4_1;

// The InputError of parsing `yaml`, or a failure when none is thrown.
InputError disturbance_error(const std::string& yaml) {
  try {
    parse_disturbances(yaml, "d.yaml", ch4_1());
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << yaml;
  return InputError("", "", "");
}

TEST(Disturbances, ReadsSpheresMeasurementsAndDrops) {
  const Disturbances d = parse_disturbances(R"(
spheres:
  - name: arm
    radius: 0.08
    profile: linear
    path:
      - {t: 1.0, xyz: [0.5, -0.8, 0.4]}
      - {t: 3.0, xyz: [0.5, 0.2, 0.4]}
      - {t: 4.0, xyz: [0.5, 0.2, 1.4]}
measured_poses:
  - {object: cube, t: 2.0, pose: {xyz: [0.5, -0.2, 0.275], rpy: [0, 0, 0.3]}}
  - {object: cube, t: 0.5, offset: {xyz: [0.03, -0.01, 0], yaw: 0.2}}
drops:
  - {object: cube, t: 6.5}
)",
                                            "d.yaml", ch4_1());
  EXPECT_EQ(d.source, "d.yaml");
  ASSERT_EQ(d.spheres.size(), 1u);
  const MovingSphere& s = d.spheres[0];
  EXPECT_EQ(s.name, "arm");
  EXPECT_DOUBLE_EQ(s.radius, 0.08);
  ASSERT_EQ(s.path.size(), 3u);
  // Waits at the first waypoint, moves at constant speed, stays at the last.
  EXPECT_TRUE(s.position_at(0.0).isApprox(Vec3(0.5, -0.8, 0.4)));
  EXPECT_TRUE(s.velocity_at(0.5).isZero());
  EXPECT_TRUE(s.position_at(2.0).isApprox(Vec3(0.5, -0.3, 0.4)));
  EXPECT_TRUE(s.velocity_at(2.0).isApprox(Vec3(0.0, 0.5, 0.0)));
  EXPECT_TRUE(s.velocity_at(3.0).isApprox(Vec3(0.0, 0.0, 1.0)));  // the piece that starts there
  EXPECT_TRUE(s.position_at(3.5).isApprox(Vec3(0.5, 0.2, 0.9)));
  EXPECT_TRUE(s.position_at(9.0).isApprox(Vec3(0.5, 0.2, 1.4)));
  EXPECT_TRUE(s.velocity_at(4.0).isZero());
  // The default profile: from rest to rest on every piece, minimum jerk.
  const Disturbances smooth = parse_disturbances(
      "spheres:\n  - {radius: 0.1, path: [{t: 1, xyz: [0, 0, 0]}, {t: 3, xyz: [1, 0, 0]}, {t: 4, xyz: [1, 0, "
      "1]}]}\n",
      "smooth.yaml", ch4_1());
  const MovingSphere& m = smooth.spheres.at(0);
  EXPECT_EQ(m.name, "sphere");
  EXPECT_EQ(m.profile, SphereProfile::kMinimumJerk);
  EXPECT_TRUE(m.position_at(2.0).isApprox(Vec3(0.5, 0, 0)));
  EXPECT_TRUE(m.velocity_at(2.0).isApprox(Vec3(1.875 * 0.5, 0, 0)));  // peak: 15/8 of the mean speed
  EXPECT_LT(m.velocity_at(1.0).norm(), 1e-12);
  EXPECT_LT(m.velocity_at(3.0).norm(), 1e-12);
  EXPECT_LT(m.acceleration_at(2.0).norm(), 1e-12);
  for (const double t : {1.3, 2.2, 2.9, 3.4}) {
    const double h = 1e-5;
    EXPECT_TRUE(m.velocity_at(t).isApprox((m.position_at(t + h) - m.position_at(t - h)) / (2 * h), 1e-7))
        << t;
    EXPECT_TRUE(m.acceleration_at(t).isApprox((m.velocity_at(t + h) - m.velocity_at(t - h)) / (2 * h), 1e-6))
        << t;
  }
  // Measurements sorted by time; the offset moves and turns the object about
  // the world z through its origin, the pose replaces it.
  ASSERT_EQ(d.measurements.size(), 2u);
  EXPECT_DOUBLE_EQ(d.measurements[0].time, 0.5);
  EXPECT_EQ(d.measurements[0].object_index, 0);
  const Iso3 planned = pose_from_xyz_rpy(Vec3(0.55, -0.15, 0.275), Vec3(0.0, 0.0, 0.1));
  const Iso3 moved = d.measurements[0].measured(planned);
  EXPECT_TRUE(moved.translation().isApprox(Vec3(0.58, -0.16, 0.275)));
  EXPECT_NEAR(rpy_from_rotation(moved.linear()).z(), 0.3, 1e-12);
  EXPECT_TRUE(d.measurements[1].measured(planned).isApprox(
      pose_from_xyz_rpy(Vec3(0.5, -0.2, 0.275), Vec3(0, 0, 0.3))));
  ASSERT_EQ(d.drops.size(), 1u);
  EXPECT_EQ(d.drops[0].object, "cube");
  EXPECT_DOUBLE_EQ(d.drops[0].time, 6.5);
  EXPECT_FALSE(d.empty());
  EXPECT_TRUE(parse_disturbances("", "empty.yaml", ch4_1()).empty());
}

TEST(Disturbances, BadInputNamesFileLineAndField) {
  struct Case {
    const char* yaml;
    const char* field;
    const char* reason;  // a part of the reason
    int line;
  };
  const Case cases[] = {
      {"spheres:\n  - {radius: 0.1, path: [{t: 0, xyz: [0, 0, 1]}]}\nwind: 3\n", "wind", "unknown key", 3},
      {"measured_poses:\n  - {object: ball, t: 1, offset: {xyz: [0, 0, 0]}}\n", "measured_poses[0].object",
       "unknown object 'ball'", 2},
      {"drops:\n  - {object: bowl, t: 1}\n", "drops[0].object", "unknown object", 2},
      {"spheres:\n  - {radius: -0.1, path: [{t: 0, xyz: [0, 0, 1]}]}\n", "spheres[0].radius", "positive", 2},
      {"spheres:\n  - {radius: 0, path: [{t: 0, xyz: [0, 0, 1]}]}\n", "spheres[0].radius", "positive", 2},
      {"spheres:\n  - radius: 0.1\n    path:\n      - {t: 2, xyz: [0, 0, 1]}\n      - {t: 1, xyz: [0, 0, "
       "2]}\n",
       "spheres[0].path[1].t", "must increase", 5},
      {"spheres:\n  - {radius: 0.1, path: []}\n", "spheres[0].path", "waypoints", 2},
      {"spheres:\n  - {radius: 0.1}\n", "spheres[0].path", "missing", 2},
      {"spheres:\n  - {radius: 0.1, path: [{t: 0, xyz: [0, 1]}]}\n", "spheres[0].path[0].xyz", "[x, y, z]",
       2},
      {"spheres:\n  - {radius: 0.1, path: [{t: -1, xyz: [0, 0, 1]}]}\n", "spheres[0].path[0].t", ">= 0", 2},
      {"spheres:\n  - {radius: 0.1, path: [{t: 0, xyz: [0, .nan, 1]}]}\n", "spheres[0].path[0].xyz[1]",
       "finite", 2},
      {"spheres:\n  - {name: left_table, radius: 0.1, path: [{t: 0, xyz: [0, 0, 1]}]}\n", "spheres[0].name",
       "already names a body", 2},
      {"spheres:\n  - {name: cube, radius: 0.1, path: [{t: 0, xyz: [0, 0, 1]}]}\n", "spheres[0].name",
       "already names a body", 2},
      {"spheres:\n  - {name: a, radius: 0.1, path: [{t: 0, xyz: [0, 0, 1]}]}\n"
       "  - {name: a, radius: 0.1, path: [{t: 0, xyz: [0, 0, 1]}]}\n",
       "spheres[1].name", "another sphere", 3},
      {"measured_poses:\n  - {object: cube, t: 1}\n", "measured_poses[0]", "give pose", 2},
      {"measured_poses:\n  - {object: cube, t: 1, pose: {xyz: [0, 0, 0]}, offset: {yaw: 1}}\n",
       "measured_poses[0]", "not both", 2},
      {"measured_poses:\n  - {object: cube, t: 1, pose: {quat_wxyz: [1, 1, 0, 0]}}\n",
       "measured_poses[0].pose.quat_wxyz", "unit quaternion", 2},
      {"drops:\n  - {object: cube}\n", "drops[0].t", "missing", 2},
      {"spheres:\n  - {radius: 0.1, profile: wobbly, path: [{t: 0, xyz: [0, 0, 1]}]}\n", "spheres[0].profile",
       "min_jerk or linear", 2},
      {"drops: {object: cube}\n", "drops", "expected a list", 1},
      {"spheres: [\n", "<document>", "malformed YAML", 2},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.yaml);
    const InputError e = disturbance_error(c.yaml);
    EXPECT_EQ(e.file(), "d.yaml");
    EXPECT_EQ(e.field(), c.field);
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
  }
  try {
    load_disturbances("/nonexistent/d.yaml", ch4_1());
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/d.yaml");
  }
}

TEST(ControllerSequence, ListOrObjectAndBadInput) {
  const nlohmann::json spec = {{"kind", "joint_target"}, {"mode", "m"}, {"target", {0.0, 1.0}}};
  const auto list = controller_sequence_from_json(nlohmann::json::array({spec, spec}), "s.json");
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].mode, "m");
  EXPECT_EQ(controller_sequence_from_json({{"controllers", {spec}}}, "s.json").size(), 1u);
  // Round trip through the writer.
  const auto again = controller_sequence_from_json(controller_sequence_to_json(list), "s.json");
  ASSERT_EQ(again.size(), 2u);
  EXPECT_EQ(again[0].target, list[0].target);

  auto field_of = [](const nlohmann::json& j) {
    try {
      controller_sequence_from_json(j, "s.json");
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "s.json");
      return e.field();
    }
    return std::string("no error");
  };
  EXPECT_EQ(field_of(nlohmann::json::array()), "controllers");
  EXPECT_EQ(field_of({{"controllers", spec}}), "controllers");
  EXPECT_EQ(field_of({{"controllers", {spec}}, {"extra", 1}}), "extra");
  EXPECT_EQ(field_of(nlohmann::json::array({spec, {{"kind", "fly"}, {"mode", "m"}}})), "controllers[1].kind");
  EXPECT_EQ(field_of(nlohmann::json::array({{{"kind", "mode_change"}}})), "controllers[0].mode");

  const std::string path = std::string(FOLIATE_BINARY_DIR) + "/exec_inputs_bad_sequence.json";
  std::ofstream(path) << "[\n  {\"kind\": \"joint_target\",\n  oops\n]\n";
  try {
    read_controller_sequence(path);
    ADD_FAILURE() << "no error for malformed JSON";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 3);
  }
  // The suite's sequence reads.
  EXPECT_EQ(testing::pick_place_sequence().size(), 6u);
}

TEST(PlanFormat, ObstacleTracksRoundTripAndOldPlansStayValid) {
  Plan plan = testing::nominal_run().log;
  ASSERT_TRUE(plan.obstacle_tracks.empty());
  EXPECT_FALSE(plan_to_json(plan).contains("obstacle_tracks"));  // unchanged format without tracks
  ObstacleTrack track;
  track.name = "arm";
  track.shapes = {CollisionShape::sphere(0.08),
                  CollisionShape::box(Vec3(0.1, 0.2, 0.3), pose_from_xyz_rpy(Vec3(0, 0, 0.1), Vec3(0, 0, 1))),
                  CollisionShape::capsule(0.02, 0.3)};
  track.times = {0.0, 1.5, 1.5, 3.0};
  for (double y : {-0.5, 0.0, 0.1, 0.5})
    track.poses.push_back(pose_from_xyz_rpy(Vec3(0.6, y, 0.4), Vec3(0, 0, y)));
  plan.obstacle_tracks.push_back(track);
  const Plan back = plan_from_json(plan_to_json(plan), "log.json");
  ASSERT_EQ(back.obstacle_tracks.size(), 1u);
  const ObstacleTrack& t = back.obstacle_tracks[0];
  EXPECT_EQ(t.name, "arm");
  ASSERT_EQ(t.shapes.size(), 3u);
  EXPECT_EQ(t.shapes[1].type, ShapeType::kBox);
  EXPECT_TRUE(t.shapes[1].half_extents.isApprox(Vec3(0.1, 0.2, 0.3)));
  EXPECT_TRUE(t.shapes[1].origin.isApprox(track.shapes[1].origin));
  EXPECT_DOUBLE_EQ(t.shapes[2].length, 0.3);
  EXPECT_EQ(t.times, track.times);
  for (std::size_t i = 0; i < t.poses.size(); ++i) EXPECT_TRUE(t.poses[i].isApprox(track.poses[i], 1e-12));

  auto field_of = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = plan_to_json(plan);
    edit(j["obstacle_tracks"][0]);
    try {
      plan_from_json(j, "log.json");
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("no error");
  };
  EXPECT_EQ(field_of([](nlohmann::json& x) { x["samples"][2]["t"] = 1.0; }),
            "obstacle_tracks[0].samples[2].t");
  EXPECT_EQ(field_of([](nlohmann::json& x) { x["samples"] = nlohmann::json::array(); }),
            "obstacle_tracks[0].samples");
  EXPECT_EQ(field_of([](nlohmann::json& x) { x["shapes"][0]["radius"] = -1; }),
            "obstacle_tracks[0].shapes[0].radius");
  EXPECT_EQ(field_of([](nlohmann::json& x) { x["shapes"][0]["type"] = "cone"; }),
            "obstacle_tracks[0].shapes[0].type");
  EXPECT_EQ(field_of([](nlohmann::json& x) { x.erase("name"); }), "obstacle_tracks[0].name");
  EXPECT_EQ(field_of([](nlohmann::json& x) {
              x["samples"][0]["pose"]["quat_wxyz"] = {2, 0, 0, 0};
            }),
            "obstacle_tracks[0].samples[0].pose.quat_wxyz");
}

TEST(RestingPose, FallsOnTheSurfaceBelowFaceDown) {
  const Scene& scene = ch4_1();
  const int left = *scene.find_surface("left_table");
  // Held tilted 0.1 m above the left table's goal region, turned: lands on
  // the face pointing most downward, at the same x, y.
  const Iso3 held = pose_from_xyz_rpy(Vec3(0.55, 0.2, 0.40), Vec3(0.2, -0.1, 0.7));
  const std::optional<Attachment> rest = resting_attachment(scene, 0, held, 0.0);
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->kind, AttachmentKind::kPlaced);
  EXPECT_EQ(rest->parent, left);
  const StableFace& face = scene.objects[0].faces[static_cast<std::size_t>(rest->feature)];
  // The chosen face pointed most downward before the fall.
  for (const StableFace& other : scene.objects[0].faces) {
    EXPECT_LE((held.linear() * face.normal).z(), (held.linear() * other.normal).z() + 1e-12);
  }
  const Iso3 world = surface_pose(scene, left, 0.0) * rest->relative;
  EXPECT_NEAR(world.translation().x(), 0.55, 1e-12);
  EXPECT_NEAR(world.translation().y(), 0.2, 1e-12);
  EXPECT_NEAR((world.linear() * face.normal).dot(-Vec3::UnitZ()), 1.0, 1e-12);
  EXPECT_NEAR(rest->relative.translation().z(), face.offset, 1e-12);
  // Over the gap between the tables, or below them: nothing holds it.
  EXPECT_FALSE(resting_attachment(scene, 0, pose_from_xyz_rpy(Vec3(0.55, 0.0, 0.4), Vec3::Zero()), 0.0));
  EXPECT_FALSE(resting_attachment(scene, 0, pose_from_xyz_rpy(Vec3(0.55, 0.2, 0.1), Vec3::Zero()), 0.0));
  EXPECT_FALSE(resting_attachment(scene, 0, pose_from_xyz_rpy(Vec3(1.5, 0.2, 0.4), Vec3::Zero()), 0.0));
  EXPECT_THROW(resting_attachment(scene, 3, held, 0.0), UsageError);
}

}  // namespace
}  // namespace foliate
