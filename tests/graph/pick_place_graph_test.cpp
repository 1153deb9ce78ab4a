// The generated pick / place / hand-over graph of the shipped scenes: modes
// and neighbours counted by hand, names, find_mode of the tasks' starts,
// and every mode's entering constraints at states that satisfy them (the
// object resting on its surface, a gripper at a grasp found by analytic IK).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "foliate/core/error.hpp"
#include "graph_test_support.hpp"

namespace foliate {
namespace {

using testing::grasped_at;
using testing::GripperArms;
using testing::region_centre;
using testing::resting_pose;
using testing::shipped_scene;
using testing::worst_violation;

constexpr double kTolerance = 1e-9;  // rows at a state built to satisfy them [row units]

int count_kind(const ConstraintGraph& graph, AttachmentKind kind) {
  return static_cast<int>(std::count_if(graph.modes().begin(), graph.modes().end(),
                                        [&](const GraphMode& m) { return m.attachments[0].kind == kind; }));
}

std::set<std::string> neighbour_names(const ConstraintGraph& graph, const std::string& mode) {
  std::set<std::string> out;
  for (int n : graph.mode(graph.mode_index(mode)).neighbours) out.insert(graph.mode(n).name);
  return out;
}

void expect_symmetric(const ConstraintGraph& graph) {
  for (std::size_t i = 0; i < graph.modes().size(); ++i) {
    for (int n : graph.modes()[i].neighbours) {
      const auto& back = graph.mode(n).neighbours;
      EXPECT_NE(std::find(back.begin(), back.end(), static_cast<int>(i)), back.end())
          << graph.modes()[i].name << " -> " << graph.mode(n).name;
    }
  }
}

// regrasp: one arm, four surfaces (lower and upper table, stand, box), a
// cube with six faces and six discrete grasp families (quarter turns).
// Placed: 4 x 6 = 24 modes, each with the 5 grasps that do not approach
// through the resting face. Grasped: 6 modes, each placing on 4 surfaces
// with the 5 faces other than the one the grasp approaches through.
TEST(PickPlaceGraph, RegraspCounts) {
  const Scene& scene = shipped_scene("regrasp.yaml");
  const ConstraintGraph graph = build_pick_place_graph(scene);
  ASSERT_EQ(graph.modes().size(), 30u);
  EXPECT_EQ(count_kind(graph, AttachmentKind::kPlaced), 24);
  EXPECT_EQ(count_kind(graph, AttachmentKind::kGrasped), 6);
  int edges = 0;
  for (const GraphMode& m : graph.modes()) {
    edges += static_cast<int>(m.neighbours.size());
    if (m.attachments[0].kind == AttachmentKind::kPlaced) {
      EXPECT_EQ(m.neighbours.size(), 5u) << m.name;
      ASSERT_EQ(m.constraints.size(), 1u);
      EXPECT_TRUE(m.alternatives.empty());
    } else {
      EXPECT_EQ(m.neighbours.size(), 20u) << m.name;
      EXPECT_TRUE(m.constraints.empty());
      ASSERT_EQ(m.alternatives.size(), 4u) << m.name;  // -180, -90, 0, 90 degrees
      for (const auto& alternative : m.alternatives) EXPECT_EQ(alternative.size(), 1u);
    }
  }
  EXPECT_EQ(edges, 24 * 5 + 6 * 20);
  expect_symmetric(graph);

  // Resting on the bottom face, every grasp but the one from below.
  EXPECT_EQ(neighbour_names(graph, "cube@lower_table/bottom"),
            (std::set<std::string>{"cube@hand/top", "cube@hand/front", "cube@hand/back", "cube@hand/left",
                                   "cube@hand/right"}));
  const auto from_top = neighbour_names(graph, "cube@hand/top");
  EXPECT_EQ(from_top.count("cube@box/top"), 0u);  // the grasp from the top cannot put it down on its top
  EXPECT_EQ(from_top.count("cube@box/bottom"), 1u);
  EXPECT_EQ(from_top.count("cube@stand/front"), 1u);

  // Shared: limits, velocity limits, collision; 24 placements and 6 x 4
  // discrete grasps.
  EXPECT_EQ(graph.shared().size(), 3u);
  EXPECT_EQ(graph.constraints().size(), 3u + 24u + 24u);
  const Constraint& placement =
      graph.constraint(graph.mode(graph.mode_index("cube@box/bottom")).constraints[0]);
  EXPECT_EQ(placement.name(), "placement.cube.bottom@box");
  EXPECT_EQ(graph.constraint_index("grasp.hand.cube.top@90deg"),
            graph.mode(graph.mode_index("cube@hand/top")).alternatives[3][0]);
  for (const std::string task : {"ch3-1", "ch3-3", "ch3-5", "ch3-7", "reach"}) {
    const int start = graph.find_mode(scene.find_task(task)->start.attachments);
    ASSERT_GE(start, 0) << task;
    EXPECT_EQ(graph.mode(start).name,
              task == "ch3-5" || task == "ch3-7" ? "cube@box/bottom" : "cube@lower_table/bottom");
  }
}

// ch4-2 (seed Fig. 4.2 without the conveyor): two arms, two tables, the
// cube's six faces and six grasp families. Placed: 2 x 6 = 12 modes with
// 2 grippers x 5 grasps = 10 neighbours; grasped: 2 x 6 = 12 modes with
// 2 tables x 5 faces = 10 placements and 5 hand-overs (the other hand's
// grasps but the one along the same approach axis).
TEST(PickPlaceGraph, DualArmCounts) {
  const Scene& scene = shipped_scene("ch4-2.yaml");
  const ConstraintGraph graph = build_pick_place_graph(scene);
  ASSERT_EQ(graph.modes().size(), 24u);
  EXPECT_EQ(count_kind(graph, AttachmentKind::kPlaced), 12);
  EXPECT_EQ(count_kind(graph, AttachmentKind::kGrasped), 12);
  int edges = 0;
  for (const GraphMode& m : graph.modes()) {
    edges += static_cast<int>(m.neighbours.size());
    EXPECT_EQ(m.neighbours.size(), m.attachments[0].kind == AttachmentKind::kPlaced ? 10u : 15u) << m.name;
  }
  EXPECT_EQ(edges, 12 * 10 + 12 * 15);  // 120 pick/place and 30 hand-over edges, both directions
  expect_symmetric(graph);
  const auto handover = neighbour_names(graph, "cube@right_hand/top");
  EXPECT_EQ(handover.count("cube@left_hand/bottom"), 1u);
  EXPECT_EQ(handover.count("cube@left_hand/front"), 1u);
  EXPECT_EQ(handover.count("cube@left_hand/top"), 0u);     // both hands at one place
  EXPECT_EQ(handover.count("cube@right_hand/front"), 0u);  // no regrasp within one hand
  EXPECT_EQ(handover.count("cube@left_table/bottom"), 1u);
  EXPECT_EQ(handover.count("cube@left_table/top"), 0u);

  const int start = graph.find_mode(scene.find_task("ch4-2")->start.attachments);
  ASSERT_GE(start, 0);
  EXPECT_EQ(graph.mode(start).name, "cube@right_table/bottom");
  // Both arms' 14 axes, bounded by their acceleration limits.
  EXPECT_EQ(graph.controllable().size(), 14u);
  EXPECT_EQ(graph.control_bounds().k.size(), 14);
  EXPECT_NO_THROW(graph.validate());
}

TEST(PickPlaceGraph, SettingsChangeTheEdges) {
  const Scene& scene = shipped_scene("ch4-2.yaml");
  PickPlaceGraphSettings no_handovers;
  no_handovers.handovers = false;
  const ConstraintGraph a = build_pick_place_graph(scene, no_handovers);
  for (const GraphMode& m : a.modes()) EXPECT_EQ(m.neighbours.size(), 10u) << m.name;
  PickPlaceGraphSettings every_edge;
  every_edge.skip_blocked_grasps = false;
  const ConstraintGraph b = build_pick_place_graph(scene, every_edge);
  for (const GraphMode& m : b.modes()) {
    // Placed: 2 x 6 grasps; grasped: 2 x 6 placements and 6 hand-overs.
    EXPECT_EQ(m.neighbours.size(), m.attachments[0].kind == AttachmentKind::kPlaced ? 12u : 18u) << m.name;
  }
  PickPlaceGraphSettings small;
  small.max_modes = 23;
  EXPECT_THROW(build_pick_place_graph(scene, small), InputError);
  small.max_modes = 0;
  EXPECT_THROW(build_pick_place_graph(scene, small), UsageError);
}

// ch4-5: the conveyor is a third surface, on a moving frame.
TEST(PickPlaceGraph, ConveyorSurfaceGivesModes) {
  const Scene& scene = shipped_scene("ch4-5.yaml");
  const ConstraintGraph graph = build_pick_place_graph(scene);
  EXPECT_EQ(graph.modes().size(), 3u * 6u + 2u * 6u);
  for (const GraphMode& m : graph.modes()) {
    // Placed: 2 grippers x 5 grasps; grasped: 3 surfaces x 5 faces and 5 hand-overs.
    EXPECT_EQ(m.neighbours.size(), m.attachments[0].kind == AttachmentKind::kPlaced ? 10u : 20u) << m.name;
  }
  EXPECT_EQ(graph.scene().surfaces[2].frame, "belt");
  const int start = graph.find_mode(scene.find_task("ch4-5")->start.attachments);
  ASSERT_GE(start, 0);
  EXPECT_EQ(graph.mode(start).name, "cube@conveyor/bottom");
}

// Two objects (tests/data/scenes/expr_dual_arm.yaml): the cube has 3
// surfaces x 6 faces + 2 hands x 6 grasps = 30 attachments, the can 3 x 2
// + 2 x 2 = 10 and its fixed start on the shuttle (task `holding`) = 11.
// Of the 330 combinations, 2 hands x 6 x 2 hold both objects in one hand:
// 306 modes. A mode change changes one object's attachment.
TEST(PickPlaceGraph, TwoObjectsMakeProductModes) {
  const Scene scene = load_scene(testing::test_scene_path("expr_dual_arm.yaml"));
  const ConstraintGraph graph = build_pick_place_graph(scene);
  EXPECT_EQ(graph.modes().size(), 306u);
  auto neighbours = [&](const std::string& name) {
    return graph.mode(graph.mode_index(name)).neighbours.size();
  };
  // Both resting: the cube's 2 x 5 grasps, the can's 2 x 2 (neither can
  // grasp approaches through its bottom face).
  EXPECT_EQ(neighbours("cube@table/bottom+can@plate/bottom"), 14u);
  // Both held, one per hand: each can be put down (3 x 5 and 3 x 2), no
  // hand-over (the other hand is busy).
  EXPECT_EQ(neighbours("cube@left_hand/top+can@right_hand/side"), 21u);
  // The can fixed to the shuttle never changes; the cube: 15 placements and
  // 5 hand-overs.
  EXPECT_EQ(neighbours("cube@left_hand/top+can@fixed:shuttle"), 20u);
  EXPECT_EQ(graph.mode(graph.find_mode(scene.find_task("holding")->start.attachments)).name,
            "cube@left_hand/top+can@fixed:shuttle");
  EXPECT_EQ(graph.mode(graph.find_mode(scene.find_task("carried")->start.attachments)).name,
            "cube@tray/bottom+can@right_hand/side");
  expect_symmetric(graph);

  // Entering a mode drives to the rows of the object that changes only:
  // the can stays in the right hand while the left one picks the cube.
  const int from = graph.mode_index("cube@table/bottom+can@right_hand/side");
  const int to = graph.mode_index("cube@left_hand/top+can@right_hand/side");
  const GraphMode& target = graph.mode(to);
  ASSERT_EQ(target.constraints.size(), 1u);
  EXPECT_EQ(graph.constraint(target.constraints[0]).name(), "grasp.right_hand.can.side");
  ASSERT_EQ(target.alternatives.size(), 4u);
  EXPECT_EQ(graph.entering(from, to, 1), target.alternatives[1]);
  EXPECT_EQ(graph.subject(target.alternatives[1][0]), 0);
  EXPECT_EQ(graph.subject(target.constraints[0]), 1);
  // Both objects changing at once is no mode change; one hand holding both is no mode.
  EXPECT_THROW(graph.entering(from, graph.mode_index("cube@left_hand/top+can@table/bottom")), UsageError);
  EXPECT_THROW(graph.mode_index("cube@left_hand/top+can@left_hand/side"), InputError);

  PickPlaceGraphSettings small;
  small.max_modes = 305;
  EXPECT_THROW(build_pick_place_graph(scene, small), InputError);
}

// Every mode's entering constraints hold at a state built to satisfy them:
// the cube resting on a surface at its regions' centre with some face down
// (the placed mode) and a gripper at a grasp of it by analytic IK (the
// grasped mode, with the alternative of that angle). The placement rows are
// evaluated with the grasped attachment and the grasp rows with the placed
// one, as a mode-change controller evaluates them (with the current mode's
// attachments). Every mode is covered by at least one such state.
void expect_entering_constraints_hold(const Scene& scene, double t) {
  const ConstraintGraph graph = build_pick_place_graph(scene);
  GripperArms arms(scene);
  const VecX q0 = scene.tasks.front().start.q;
  std::set<int> covered;
  int states = 0;
  for (int placed = 0; placed < static_cast<int>(graph.modes().size()); ++placed) {
    const GraphMode& p = graph.mode(placed);
    if (p.attachments[0].kind != AttachmentKind::kPlaced) continue;
    const Surface& surface = scene.surfaces[static_cast<std::size_t>(p.attachments[0].parent)];
    const Eigen::Vector2d xy = region_centre(surface);
    Attachment rest = p.attachments[0];
    rest.relative = resting_pose(scene, 0, rest.feature, xy.x(), xy.y(), 0.3);
    const Iso3 T_world_object = surface_pose(scene, rest.parent, t) * rest.relative;
    for (int grasped : p.neighbours) {
      const GraphMode& g = graph.mode(grasped);
      const Attachment& key = g.attachments[0];
      const GraspFamily& family = scene.objects[0].grasps[static_cast<std::size_t>(key.feature)];
      for (int j = 0; j < static_cast<int>(g.alternatives.size()); ++j) {
        const double angle = family.angle_min + j * family.angle_step;
        const auto q = arms.reach(key.parent, q0, T_world_object * family.grasp_at(angle));
        if (!q) continue;
        const Attachment hold = grasped_at(scene, 0, key.parent, key.feature, angle);
        // On a moving surface the gripper moves with it (zero relative twist).
        Vec6 carried = Vec6::Zero();
        if (const auto frame = scene.find_moving_frame(surface.frame)) {
          carried.head<3>() = scene.moving_frames[static_cast<std::size_t>(*frame)].linear_velocity;
        }
        const VecX dq = testing::gripper_velocity(scene, key.parent, *q, carried);
        std::string worst;
        const double pick =
            worst_violation(graph, graph.entering(placed, grasped, j), *q, dq, t, {rest}, &worst);
        EXPECT_LT(pick, kTolerance) << p.name << " -> " << g.name << " at " << angle << ": " << worst;
        const double place =
            worst_violation(graph, graph.entering(grasped, placed), *q, dq, t, {hold}, &worst);
        EXPECT_LT(place, kTolerance) << g.name << " -> " << p.name << ": " << worst;
        covered.insert(placed);
        covered.insert(grasped);
        ++states;
        break;
      }
    }
  }
  EXPECT_EQ(covered.size(), graph.modes().size()) << states << " states";
  EXPECT_GE(states, static_cast<int>(graph.modes().size()) / 2);
}

TEST(PickPlaceGraph, EnteringConstraintsHoldAtSatisfyingStatesRegrasp) {
  expect_entering_constraints_hold(shipped_scene("regrasp.yaml"), 0.0);
}

TEST(PickPlaceGraph, EnteringConstraintsHoldAtSatisfyingStatesDualArm) {
  expect_entering_constraints_hold(shipped_scene("ch4-2.yaml"), 0.0);
}

TEST(PickPlaceGraph, EnteringConstraintsHoldOnTheMovingConveyor) {
  expect_entering_constraints_hold(shipped_scene("ch4-5.yaml"), 1.5);
}

// The task's start state: the cube on the right table as ch4-2 declares it;
// picking it with the right hand from above at the start pose, and the
// rows are not satisfied a centimetre away.
TEST(PickPlaceGraph, TaskStartPlacementAndItsGrasp) {
  const Scene& scene = shipped_scene("ch4-2.yaml");
  const ConstraintGraph graph = build_pick_place_graph(scene);
  const Task& task = *scene.find_task("ch4-2");
  const int placed = graph.find_mode(task.start.attachments);
  const int grasped = graph.mode_index("cube@right_hand/top");
  const int right = *scene.find_gripper("right_hand");
  const int top = 1;  // cube_faces order: bottom, top, front, back, left, right
  ASSERT_EQ(scene.objects[0].grasps[top].name, "top");
  RobotData data(scene.model);
  compute_kinematics(scene.model, task.start.q, data);
  const Iso3 T_world_object = object_pose(scene, data, task.start.attachments[0], task.start.time);
  const GraspFamily& family = scene.objects[0].grasps[top];
  GripperArms arms(scene);
  const VecX dq = VecX::Zero(scene.model.dof());
  for (int j = 0; j < family.angle_count(); ++j) {
    const double angle = family.angle_min + j * family.angle_step;
    const auto q = arms.reach(right, task.start.q, T_world_object * family.grasp_at(angle));
    ASSERT_TRUE(q.has_value()) << angle;
    const Attachment hold = grasped_at(scene, 0, right, top, angle);
    EXPECT_LT(worst_violation(graph, graph.entering(placed, grasped, j), *q, dq, 0.0, task.start.attachments),
              kTolerance);
    EXPECT_LT(worst_violation(graph, graph.entering(grasped, placed), *q, dq, 0.0, {hold}), kTolerance);
    // Another angle's grasp does not hold there (a quarter turn: 0.707 in
    // quaternion components).
    const int other = (j + 1) % family.angle_count();
    EXPECT_GT(
        worst_violation(graph, graph.entering(placed, grasped, other), *q, dq, 0.0, task.start.attachments),
        0.5);
    // A centimetre higher misses the grasp and lifts the cube off the table.
    const auto off =
        arms.reach(right, task.start.q,
                   Iso3(Eigen::Translation3d(0, 0, 0.01)) * T_world_object * family.grasp_at(angle));
    ASSERT_TRUE(off.has_value());
    EXPECT_NEAR(
        worst_violation(graph, graph.entering(placed, grasped, j), *off, dq, 0.0, task.start.attachments),
        0.01, 1e-9);
    EXPECT_NEAR(worst_violation(graph, graph.entering(grasped, placed), *off, dq, 0.0, {hold}), 0.01, 1e-9);
  }
  // Moving with the gripper while grasping: the velocity rows are not zero.
  const double angle = family.angle_min;
  const auto q = arms.reach(right, task.start.q, T_world_object * family.grasp_at(angle));
  VecX moving = dq;
  const int axis = *scene.model.find_joint("right_iiwa_joint_4");
  moving[scene.model.joint(axis).q_index] = 0.2;  // [rad/s]
  EXPECT_GT(
      worst_violation(graph, graph.entering(placed, grasped, 0), *q, moving, 0.0, task.start.attachments),
      1e-3);
}

}  // namespace
}  // namespace foliate
