// Modes and constraints declared in the scene file's `constraint_graph`
// section (tests/data/scenes/graph_declared.yaml): the loader keeps the
// section with its lines and hashes it, the graph reads one constraint of
// every type, a shared one, constraints added to a generated mode and a new
// mode; a declared-only graph (generate: false); and every bad field is an
// InputError naming the file, the line and the field.
#include "foliate/graph/scene_declarations.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "foliate/core/error.hpp"
#include "graph_test_support.hpp"

namespace foliate {
namespace {

using testing::test_scene_path;
using testing::worst_violation;

const std::string& scene_path() {
  static const std::string path = test_scene_path("graph_declared.yaml");
  return path;
}

// The test scene's text up to its constraint_graph section.
const std::string& base_text() {
  static const std::string text = [] {
    std::ifstream in(scene_path());
    std::stringstream s;
    s << in.rdbuf();
    const std::string all = s.str();
    return all.substr(0, all.find("\nconstraint_graph:") + 1);
  }();
  return text;
}

Scene with_section(const std::string& section) {
  return load_scene_string(base_text() + section, scene_path());
}

const Scene& declared_scene() {
  static const Scene scene = load_scene(scene_path());
  return scene;
}

int row_index(const Constraint& c, const std::string& name) {
  for (std::size_t i = 0; i < c.rows().size(); ++i) {
    if (c.rows()[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

TEST(SceneDeclarations, LoaderKeepsTheSectionWithLinesAndHashesIt) {
  const Scene& scene = declared_scene();
  ASSERT_TRUE(scene.constraint_graph.has_value());
  const DocumentNode& section = *scene.constraint_graph;
  ASSERT_EQ(section.type, DocumentNode::Type::kMap);
  EXPECT_EQ(section.keys, (std::vector<std::string>{"constraints", "shared", "modes"}));
  // Lines as in the file.
  std::ifstream in(scene_path());
  std::string line;
  int number = 0, modes_line = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line == "  modes:") modes_line = number;
  }
  EXPECT_EQ(section.key_lines[2], modes_line);
  EXPECT_EQ(section.items[2].type, DocumentNode::Type::kSequence);
  EXPECT_EQ(section.items[2].items.size(), 2u);
  EXPECT_EQ(section.items[2].line, modes_line + 1);

  // The hash covers the section: one character changes it.
  const Scene a = with_section("constraint_graph:\n  shared: []\n");
  const Scene b = with_section("constraint_graph:\n  shared: [ ]\n");
  const Scene none = load_scene_string(base_text(), scene_path());
  EXPECT_NE(a.hash, b.hash);
  EXPECT_NE(a.hash, none.hash);
  EXPECT_FALSE(none.constraint_graph.has_value());
  // A scene without the section gives the generated graph only.
  EXPECT_EQ(build_pick_place_graph(none).modes().size(), 24u);
  EXPECT_TRUE(scene_declares_generated_graph(none));
}

TEST(SceneDeclarations, DeclaredConstraintsSharedAndModes) {
  const Scene& scene = declared_scene();
  const ConstraintGraph graph = build_pick_place_graph(scene);
  // 24 generated modes (2 tables x 6 faces, 2 hands x 6 grasps) and the fixture.
  ASSERT_EQ(graph.modes().size(), 25u);
  const int look = graph.constraint_index("look_at_cube");
  const int apart = graph.constraint_index("elbows_apart");
  const int together = graph.constraint_index("hands_together");
  const int wrist = graph.constraint_index("wrist_range");
  for (int c : {look, apart, together, wrist}) EXPECT_EQ(graph.subject(c), -1);
  EXPECT_EQ(graph.shared().size(), 4u);
  EXPECT_EQ(graph.shared().back(), apart);

  // Rows of each type.
  EXPECT_EQ(graph.constraint(look).rows().size(), 1u);
  EXPECT_NEAR(graph.constraint(look).rows()[0].upper, 20.0 * std::numbers::pi / 180.0, 1e-15);
  ASSERT_TRUE(graph.constraint(apart).distance_rows().has_value());
  EXPECT_EQ(graph.constraint(apart).distance_rows()->margin, 0.05);
  EXPECT_EQ(graph.constraint(apart).distance_rows()->activation, 0.2);
  EXPECT_EQ(graph.constraint(together).rows().size(), 6u);
  const Constraint& range = graph.constraint(wrist);
  ASSERT_EQ(range.rows().size(), 2u);
  EXPECT_EQ(range.rows()[0].name, "right_iiwa_joint_7");
  EXPECT_EQ(range.rows()[0].lower, -1.5);
  EXPECT_EQ(range.rows()[1].lower, -std::numbers::pi / 2);
  EXPECT_EQ(range.rows()[1].upper, 1.8);

  // The generated mode holds the declared constraints, enters with them.
  const int top = graph.mode_index("cube@right_hand/top");
  const int resting = graph.find_mode(scene.find_task("start")->start.attachments);
  EXPECT_EQ(graph.holding(top), (std::vector<int>{look, wrist}));
  const std::vector<int> pick = graph.entering(resting, top, 2);
  EXPECT_EQ(pick, (std::vector<int>{look, wrist, graph.mode(top).alternatives[2][0]}));
  EXPECT_EQ(graph.entering(top, resting), graph.mode(resting).constraints);

  // The new mode: fixed in the world, neighbouring two grasps both ways.
  const int fixture = graph.mode_index("cube@fixture");
  const GraphMode& f = graph.mode(fixture);
  EXPECT_EQ(f.attachments[0].kind, AttachmentKind::kFixed);
  EXPECT_EQ(f.attachments[0].parent, -1);
  EXPECT_EQ(f.constraints, std::vector<int>{together});
  EXPECT_TRUE(f.alternatives.empty());
  EXPECT_EQ(f.neighbours, (std::vector<int>{graph.mode_index("cube@left_hand/top"),
                                            graph.mode_index("cube@right_hand/bottom")}));
  for (int n : f.neighbours) {
    const auto& back = graph.mode(n).neighbours;
    EXPECT_NE(std::find(back.begin(), back.end(), fixture), back.end());
  }
  Attachment clamped;
  clamped.kind = AttachmentKind::kFixed;
  EXPECT_EQ(graph.find_mode({clamped}), fixture);
}

// The declared rows against direct computations at the task's start.
TEST(SceneDeclarations, DeclaredRowsMatchDirectComputation) {
  const Scene& scene = declared_scene();
  const ConstraintGraph graph = build_pick_place_graph(scene);
  const Task& task = *scene.find_task("start");
  VecX q = task.start.q;
  q[scene.model.joint(*scene.model.find_joint("right_iiwa_joint_7")).q_index] = 1.7;  // outside [-1.5, 1.5]
  const VecX dq = VecX::Zero(scene.model.dof());
  RobotData data(scene.model);
  compute_kinematics(scene.model, q, data);

  // Pointing: angle between the camera's z and the direction to the cube.
  const Iso3 camera = data.link_poses[static_cast<std::size_t>(*scene.model.find_link("left_camera_frame"))];
  const Iso3 cube = object_pose(scene, data, task.start.attachments[0], 0.0);
  const Vec3 to_cube = cube.translation() - camera.translation();
  const double angle = std::acos(camera.linear().col(2).dot(to_cube.normalized()));
  const double look =
      worst_violation(graph, {graph.constraint_index("look_at_cube")}, q, dq, 0.0, task.start.attachments);
  EXPECT_NEAR(look, std::max(0.0, angle - 20.0 * std::numbers::pi / 180.0), 1e-12);
  // The joint range: 1.7 is 0.2 above its upper bound.
  EXPECT_NEAR(
      worst_violation(graph, {graph.constraint_index("wrist_range")}, q, dq, 0.0, task.start.attachments),
      0.2, 1e-12);
  // Hands together: the right grasp frame (turned, 10 cm out) in the left one.
  const Iso3 left = gripper_pose(scene, data, *scene.find_gripper("left_hand"));
  const Iso3 right = gripper_pose(scene, data, *scene.find_gripper("right_hand")) *
                     Iso3(Eigen::Translation3d(0, 0, 0.1)) * AngleAxis(std::numbers::pi, Vec3::UnitY());
  const Vec3 offset = left.inverse() * right.translation();
  const Constraint& together = graph.constraint(graph.constraint_index("hands_together"));
  std::vector<Constraint> list = {together};
  ConstraintSet set(graph.expressions(), list, graph.controllable(), task.start.attachments);
  ConstraintData rows(set);
  evaluate(set, q, dq, 0.0, task.start.attachments, rows);
  for (int k = 0; k < 3; ++k) {
    const int i = row_index(together, std::string("position.") + "xyz"[k]);
    ASSERT_GE(i, 0);
    EXPECT_NEAR(rows.rows.value[i], offset[k], 1e-12);
  }
}

TEST(SceneDeclarations, DeclaredOnlyGraph) {
  const Scene scene = with_section(R"(constraint_graph:
  generate: false
  modes:
    - name: resting
      attachments:
        cube: {placed: {surface: right_table, face: bottom, region: start}}
      neighbours: [held, held_any]
    - name: held
      attachments:
        cube: {grasped: {gripper: right_hand, grasp: top, angle_deg: 90}}
    - name: held_any
      attachments:
        cube: {grasped: {gripper: left_hand, grasp: top}}
)");
  EXPECT_FALSE(scene_declares_generated_graph(scene));
  const ConstraintGraph graph = build_pick_place_graph(scene);
  ASSERT_EQ(graph.modes().size(), 3u);
  const GraphMode& resting = graph.mode(graph.mode_index("resting"));
  ASSERT_EQ(resting.constraints.size(), 1u);
  EXPECT_EQ(graph.constraint(resting.constraints[0]).name(), "placement.cube.bottom@right_table.start");
  EXPECT_EQ(graph.subject(resting.constraints[0]), 0);
  const GraphMode& held = graph.mode(graph.mode_index("held"));
  ASSERT_EQ(held.constraints.size(), 1u);
  EXPECT_EQ(graph.constraint(held.constraints[0]).name(), "grasp.right_hand.cube.top@90deg");
  EXPECT_TRUE(held.alternatives.empty());
  EXPECT_EQ(graph.mode(graph.mode_index("held_any")).alternatives.size(), 4u);
  EXPECT_EQ(resting.neighbours.size(), 2u);
  EXPECT_EQ(held.neighbours, std::vector<int>{graph.mode_index("resting")});
  EXPECT_EQ(graph.find_mode(scene.find_task("start")->start.attachments), graph.mode_index("resting"));
  // The region rows of the named region.
  const Constraint& placement = graph.constraint(resting.constraints[0]);
  const int x = row_index(placement, "region.x");
  ASSERT_GE(x, 0);
  EXPECT_EQ(placement.rows()[static_cast<std::size_t>(x)].lower, -0.1);
  EXPECT_EQ(placement.rows()[static_cast<std::size_t>(x)].upper, 0.04);
}

TEST(SceneDeclarations, LoaderLimitsTheNesting) {
  const std::string deep = std::string(40, '[') + std::string(40, ']');
  try {
    with_section("constraint_graph:\n  modes: " + deep + "\n");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("nested deeper than 32 levels"), std::string::npos) << e.what();
    EXPECT_EQ(e.field().rfind("constraint_graph.modes[0]", 0), 0u) << e.what();
  }
}

struct BadCase {
  const char* section;  // the constraint_graph section
  const char* field;    // the field the error names
  const char* marker;   // text on the line the error names
  const char* reason;   // part of the reason
};

std::ostream& operator<<(std::ostream& out, const BadCase& c) { return out << c.field; }

class SceneDeclarationsBad : public ::testing::TestWithParam<BadCase> {};

TEST_P(SceneDeclarationsBad, IsAnInputErrorNamingFileLineAndField) {
  const BadCase& c = GetParam();
  const std::string text = base_text() + c.section;
  const std::size_t at = text.find(c.marker, base_text().size());
  ASSERT_NE(at, std::string::npos) << c.marker;
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  try {
    const Scene scene = load_scene_string(text, scene_path());
    build_pick_place_graph(scene);
    FAIL() << "no error for " << c.field;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), scene_path());
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Fields, SceneDeclarationsBad,
    ::testing::Values(
        BadCase{"constraint_graph: [1]\n", "constraint_graph", "[1]", "expected a map"},
        BadCase{"constraint_graph:\n  mode: []\n", "constraint_graph.mode", "mode:", "unknown key 'mode'"},
        BadCase{"constraint_graph:\n  generate: maybe\n", "constraint_graph.generate", "maybe",
                "true or false"},
        BadCase{"constraint_graph:\n  constraints: [a]\n", "constraint_graph.constraints", "[a]",
                "expected a map"},
        BadCase{"constraint_graph:\n  constraints:\n    c: {type: spring}\n",
                "constraint_graph.constraints.c.type", "{type", "unknown constraint type 'spring'"},
        BadCase{"constraint_graph:\n  constraints:\n    c: {frame: world}\n",
                "constraint_graph.constraints.c.type", "{frame", "missing required key 'type'"},
        BadCase{"constraint_graph:\n  constraints:\n    collision: {type: joint_range, joints: "
                "{left_iiwa_joint_1: "
                "[0, 1]}}\n",
                "constraint_graph.constraints.collision", "collision:", "exists already"},
        // pointing
        BadCase{"constraint_graph:\n  constraints:\n    c:\n      type: pointing\n      frame: {link: "
                "nose}\n      "
                "axis: [0, 0, 1]\n      target: {object: cube}\n      max_angle: 0.1\n",
                "constraint_graph.constraints.c.frame.link", "{link: nose}", "unknown link 'nose'"},
        BadCase{"constraint_graph:\n  constraints:\n    c:\n      type: pointing\n      frame: {link: "
                "left_camera_frame}\n"
                "      axis: [0, 0, 2]\n      target: {object: cube}\n      max_angle: 0.1\n",
                "constraint_graph.constraints.c.axis", "[0, 0, 2]", "unit vector"},
        BadCase{"constraint_graph:\n  constraints:\n    c:\n      type: pointing\n      frame: {link: "
                "left_camera_frame}\n"
                "      axis: [0, 0, 1]\n      target: {object: cube}\n      max_angle_deg: 0\n",
                "constraint_graph.constraints.c.max_angle_deg", "max_angle_deg", "(0, pi]"},
        BadCase{"constraint_graph:\n  constraints:\n    c:\n      type: pointing\n      frame: {link: "
                "left_camera_frame}\n"
                "      target: {object: cube}\n      max_angle: 0.1\n",
                "constraint_graph.constraints.c.axis", "type: pointing", "missing required key 'axis'"},
        BadCase{"constraint_graph:\n  constraints:\n    c:\n      type: pointing\n      frame: {link: "
                "left_camera_frame, "
                "gripper: left_hand}\n      axis: [0, 0, 1]\n      target: {object: cube}\n      max_angle: "
                "0.1\n",
                "constraint_graph.constraints.c.frame.gripper", "{link: left_camera_frame",
                "give only one of"},
        BadCase{"constraint_graph:\n  constraints:\n    c:\n      type: pointing\n      frame: {link: "
                "left_camera_frame}\n"
                "      axis: [0, 0, 1]\n      target: {surface: right_table, pose: {rpy: [0, 0, x]}}\n      "
                "max_angle: "
                "0.1\n",
                "constraint_graph.constraints.c.target.pose.rpy[2]", "{surface", "multiple of pi"},
        // a pointing between frames no controllable joint moves
        BadCase{"constraint_graph:\n  constraints:\n    c:\n      type: pointing\n      frame: {surface: "
                "right_table}\n"
                "      axis: [0, 0, 1]\n      target: {obstacle: left_table}\n      max_angle: 0.1\n",
                "constraint_graph.constraints.c", "c:", "depends on no controllable coordinate in any mode"},
        // distance
        BadCase{"constraint_graph:\n  constraints:\n    d: {type: distance, bodies: [left_iiwa_link_4, "
                "wall], margin: "
                "0.1}\n",
                "constraint_graph.constraints.d.bodies[1]", "d: {",
                "unknown body (link, obstacle or object) 'wall'"},
        BadCase{
            "constraint_graph:\n  constraints:\n    d: {type: distance, bodies: [cube, cube], margin: 0.1}\n",
            "constraint_graph.constraints.d.bodies", "d: {", "to itself"},
        BadCase{"constraint_graph:\n  constraints:\n    d: {type: distance, bodies: cube, margin: 0.1}\n",
                "constraint_graph.constraints.d.bodies", "d: {", "expected a list"},
        BadCase{
            "constraint_graph:\n  constraints:\n    d: {type: distance, bodies: [cube, floor], margin: -1}\n",
            "constraint_graph.constraints.d.margin", "d: {", "must be >= 0"},
        BadCase{
            "constraint_graph:\n  constraints:\n    d: {type: distance, bodies: [cube, floor], margin: 0.2, "
            "activation: 0.1}\n",
            "constraint_graph.constraints.d.activation", "d: {", "must be >= margin"},
        BadCase{"constraint_graph:\n  constraints:\n    d: {type: distance, bodies: [left_table, "
                "right_table], margin: "
                "0.1}\n",
                "constraint_graph.constraints.d", "d: {",
                "depends on no controllable coordinate in any mode"},
        // shared in every mode, but the cube does not move while it rests
        BadCase{"constraint_graph:\n  constraints:\n    d: {type: distance, bodies: [cube, floor], margin: "
                "0.1}\n  "
                "shared: [d]\n",
                "constraint_graph.constraints.d", "d: {", "in mode 'cube@right_table/bottom'"},
        // loop closure
        BadCase{"constraint_graph:\n  constraints:\n    l: {type: loop_closure, closure: delta}\n",
                "constraint_graph.constraints.l.closure", "l: {",
                "unknown loop closure 'delta'; known: none"},
        BadCase{
            "constraint_graph:\n  constraints:\n    l: {type: loop_closure, closure: delta, frames: [world, "
            "world]}\n",
            "constraint_graph.constraints.l.frames", "l: {", "give only one of"},
        BadCase{"constraint_graph:\n  constraints:\n    l: {type: loop_closure, frames: [world]}\n",
                "constraint_graph.constraints.l.frames", "l: {", "expected two frames"},
        BadCase{"constraint_graph:\n  constraints:\n    l: {type: loop_closure, frames: [world, {gripper: "
                "foot}]}\n",
                "constraint_graph.constraints.l.frames[1].gripper", "l: {", "unknown gripper 'foot'"},
        // joint range
        BadCase{"constraint_graph:\n  constraints:\n    j:\n      type: joint_range\n      joints: "
                "{left_iiwa_joint_9: "
                "[0, 1]}\n",
                "constraint_graph.constraints.j.joints.left_iiwa_joint_9",
                "joints:", "unknown movable joint"},
        BadCase{"constraint_graph:\n  constraints:\n    j:\n      type: joint_range\n      joints: "
                "{left_arm_mount: "
                "[0, 1]}\n",
                "constraint_graph.constraints.j.joints.left_arm_mount", "joints:", "unknown movable joint"},
        BadCase{"constraint_graph:\n  constraints:\n    j:\n      type: joint_range\n      joints:\n        "
                "left_iiwa_joint_1: [1, 0]\n",
                "constraint_graph.constraints.j.joints.left_iiwa_joint_1", "[1, 0]",
                "min is larger than max"},
        BadCase{"constraint_graph:\n  constraints:\n    j:\n      type: joint_range\n      joints:\n        "
                "left_iiwa_joint_1: [4, 5]\n",
                "constraint_graph.constraints.j.joints.left_iiwa_joint_1", "[4, 5]",
                "outside the joint's limits"},
        BadCase{"constraint_graph:\n  constraints:\n    j:\n      type: joint_range\n      joints:\n        "
                "left_iiwa_joint_1: [0, one]\n",
                "constraint_graph.constraints.j.joints.left_iiwa_joint_1[1]", "[0, one]",
                "expected a number"},
        BadCase{"constraint_graph:\n  constraints:\n    j: {type: joint_range, joints: {}}\n",
                "constraint_graph.constraints.j.joints", "j: {", "at least one joint"},
        // shared
        BadCase{"constraint_graph:\n  shared: [elbows]\n", "constraint_graph.shared[0]", "[elbows]",
                "unknown declared constraint 'elbows'"},
        BadCase{"constraint_graph:\n  shared: [collision]\n", "constraint_graph.shared[0]", "[collision]",
                "unknown declared constraint 'collision'"},
        BadCase{"constraint_graph:\n  constraints:\n    j: {type: joint_range, joints: {left_iiwa_joint_1: "
                "[-1, 1]}}\n"
                "  shared: [j, j]\n",
                "constraint_graph.shared[1]", "[j, j]", "listed twice"},
        // modes
        BadCase{"constraint_graph:\n  modes: {a: 1}\n", "constraint_graph.modes", "{a: 1}",
                "expected a list"},
        BadCase{"constraint_graph:\n  modes:\n    - {name: cube@nowhere, constraints: []}\n",
                "constraint_graph.modes[0].name", "- {name", "unknown mode 'cube@nowhere'"},
        BadCase{"constraint_graph:\n  modes:\n    - {name: cube@left_hand/top, neighbours: "
                "[cube@left_hand/tpo]}\n",
                "constraint_graph.modes[0].neighbours[0]", "- {name", "unknown mode 'cube@left_hand/tpo'"},
        BadCase{"constraint_graph:\n  modes:\n    - {name: cube@left_hand/top, neighbours: "
                "cube@left_table/top}\n",
                "constraint_graph.modes[0].neighbours", "- {name", "expected a list"},
        BadCase{"constraint_graph:\n  modes:\n    - {name: cube@left_hand/top, neighbours: "
                "[cube@left_hand/top]}\n",
                "constraint_graph.modes[0].neighbours[0]", "- {name", "neighbour itself"},
        BadCase{"constraint_graph:\n  modes:\n    - {name: cube@left_hand/top, constraints: [look]}\n",
                "constraint_graph.modes[0].constraints[0]", "- {name", "unknown constraint 'look'"},
        BadCase{"constraint_graph:\n  modes:\n    - {name: cube@left_hand/top, constraints: [collision]}\n",
                "constraint_graph.modes[0].constraints[0]", "- {name", "shared by every mode"},
        BadCase{"constraint_graph:\n  modes:\n    - {name: cube@left_hand/top, constraints: 3}\n",
                "constraint_graph.modes[0].constraints", "- {name", "expected a list"},
        BadCase{
            "constraint_graph:\n  modes:\n    - {name: a, attachments: {cube: {fixed: {}}}}\n    - {name: a, "
            "constraints: []}\n",
            "constraint_graph.modes[1].name", "- {name: a, c", "declared twice"},
        BadCase{"constraint_graph:\n  modes:\n    - name: again\n      attachments:\n        cube: {placed: "
                "{surface: "
                "left_table, face: top}}\n",
                "constraint_graph.modes[0].attachments", "cube: {placed",
                "the attachments of mode 'cube@left_table/top'"},
        BadCase{"constraint_graph:\n  modes:\n    - name: cube@left_table/top\n      attachments: {cube: "
                "{fixed: {}}}\n",
                "constraint_graph.modes[0].name", "cube@left_table/top", "exists already"},
        BadCase{"constraint_graph:\n  modes:\n    - name: m\n      attachments: {}\n",
                "constraint_graph.modes[0].attachments", "{}", "no attachment for object 'cube'"},
        BadCase{"constraint_graph:\n  modes:\n    - name: m\n      attachments:\n        can: {fixed: {}}\n",
                "constraint_graph.modes[0].attachments.can", "can:", "unknown object 'can'"},
        BadCase{"constraint_graph:\n  modes:\n    - name: m\n      attachments:\n        cube: {fixed: "
                "{frame: belt}}\n",
                "constraint_graph.modes[0].attachments.cube.fixed.frame", "cube:", "unknown frame"},
        BadCase{"constraint_graph:\n  modes:\n    - name: m\n      attachments:\n        cube: {held: {}}\n",
                "constraint_graph.modes[0].attachments.cube.held", "cube:", "unknown key 'held'"},
        BadCase{"constraint_graph:\n  generate: false\n  modes:\n    - name: m\n      attachments:\n        "
                "cube: "
                "{grasped: {gripper: left_hand, grasp: top, angle: 0.3}}\n",
                "constraint_graph.modes[0].attachments.cube.grasped", "cube:", "discrete angles"},
        BadCase{"constraint_graph:\n  generate: false\n  modes:\n    - name: m\n      attachments:\n        "
                "cube: "
                "{placed: {surface: left_table, face: side}}\n",
                "constraint_graph.modes[0].attachments.cube.placed.face",
                "cube:", "unknown face of 'cube' 'side'"},
        // a declared constraint held by a mode in which nothing it reads moves
        BadCase{"constraint_graph:\n  constraints:\n    d: {type: distance, bodies: [cube, floor], margin: "
                "0.1}\n  "
                "modes:\n    - {name: cube@left_table/top, constraints: [d]}\n",
                "constraint_graph.constraints.d", "d: {", "in mode 'cube@left_table/top'"}),
    // Unique names: several cases share a field.
    [](const ::testing::TestParamInfo<BadCase>& info) {
      std::string name = "case" + std::to_string(info.index) + "_";
      for (const char c : std::string(info.param.field)) {
        name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      }
      return name;
    });

}  // namespace
}  // namespace foliate
