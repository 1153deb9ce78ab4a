// The ConstraintGraph container: the shared constraints and control bounds
// it makes, modes and neighbours added by hand, find_mode, entering and
// holding (which rows a mode change drives to, which rows a mode keeps),
// and validate()'s misuse checks.
#include "foliate/graph/constraint_graph.hpp"

#include <gtest/gtest.h>

#include <string>

#include "foliate/core/error.hpp"
#include "foliate/expr/contact_constraints.hpp"
#include "foliate/expr/joint_constraints.hpp"
#include "foliate/scene/scene_loader.hpp"

namespace foliate {
namespace {

const Scene& regrasp() {
  static const Scene scene = load_scene(std::string(FOLIATE_SOURCE_DIR) + "/scenes/regrasp.yaml");
  return scene;
}

Attachment placed(int surface, int face) {
  Attachment a;
  a.kind = AttachmentKind::kPlaced;
  a.parent = surface;
  a.feature = face;
  return a;
}

Attachment grasped(int gripper, int family) {
  Attachment a;
  a.kind = AttachmentKind::kGrasped;
  a.parent = gripper;
  a.feature = family;
  return a;
}

TEST(ConstraintGraph, SharedConstraintsControllableAndBounds) {
  const Scene& scene = regrasp();
  const ConstraintGraph graph(scene);
  EXPECT_EQ(&graph.scene(), &scene);
  EXPECT_EQ(&graph.checker().scene(), &scene);
  ASSERT_EQ(graph.shared().size(), 3u);
  EXPECT_EQ(graph.constraint(graph.shared()[0]).name(), "joint_limits");
  EXPECT_EQ(graph.constraint(graph.shared()[1]).name(), "joint_velocity_limits");
  EXPECT_EQ(graph.constraint(graph.shared()[2]).name(), "collision");
  // The iiwa: seven actuated revolute joints with finite limits, one row each.
  EXPECT_EQ(graph.controllable(), actuated_coordinates(scene.model));
  ASSERT_EQ(graph.controllable().size(), 7u);
  EXPECT_EQ(graph.constraint(graph.shared()[0]).rows().size(), 7u);
  EXPECT_EQ(graph.constraint(graph.shared()[1]).rows().size(), 7u);
  EXPECT_TRUE(graph.constraint(graph.shared()[2]).distance_rows().has_value());
  for (int c : graph.shared()) EXPECT_EQ(graph.subject(c), -1);

  const ControlBounds& b = graph.control_bounds();
  const VecX limits = scene.model.acceleration_limits();
  ASSERT_EQ(b.k.size(), 7);
  EXPECT_TRUE(b.c.isZero());
  EXPECT_TRUE(b.D.isIdentity());
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(b.k[i], limits[graph.controllable()[static_cast<std::size_t>(i)]]);
    EXPECT_GT(b.k[i], 0.0);
  }
  EXPECT_EQ(graph.constraint_index("collision"), graph.shared()[2]);
  EXPECT_TRUE(graph.modes().empty());
  EXPECT_NO_THROW(graph.validate());
}

TEST(ConstraintGraph, ModesNeighboursEnteringAndHolding) {
  const Scene& scene = regrasp();
  ConstraintGraph graph(scene);
  ExpressionGraph& g = graph.expressions();
  const int place = graph.add_constraint(placement_constraint(g, 0, 0, 0, -1), 0);
  const int grasp = graph.add_constraint(grasp_constraint(g, 0, 0, 0, 0.0), 0);
  const int wrist = graph.add_constraint(joint_position_limits(g, {6}, "wrist_range"));
  const int a = graph.add_mode({"cube@lower_table/bottom", {placed(0, 0)}, {place}, {}, {}});
  const int b = graph.add_mode({"cube@hand/bottom", {grasped(0, 0)}, {grasp}, {}, {}});
  graph.add_mode_constraint(b, wrist);
  graph.add_neighbour(a, b);
  graph.add_neighbour(b, a);
  graph.add_neighbour(b, a);  // once only
  EXPECT_NO_THROW(graph.validate());

  EXPECT_EQ(graph.modes().size(), 2u);
  EXPECT_EQ(graph.mode(b).neighbours, std::vector<int>{a});
  EXPECT_EQ(graph.mode_index("cube@hand/bottom"), b);
  EXPECT_EQ(graph.subject(place), 0);
  EXPECT_EQ(graph.subject(wrist), -1);

  Attachment with_pose = placed(0, 0);
  with_pose.relative.translation() << 0.1, 0.2, 0.025;  // the continuous part does not matter
  EXPECT_EQ(graph.find_mode({with_pose}), a);
  EXPECT_EQ(graph.find_mode({grasped(0, 0)}), b);
  EXPECT_EQ(graph.find_mode({grasped(0, 1)}), -1);
  EXPECT_EQ(graph.find_mode({}), -1);

  // Picking drives to the grasp and the mode's robot constraint; placing to
  // the placement; holding b keeps the robot constraint only (the grasp is
  // kept by the dynamics).
  EXPECT_EQ(graph.entering(a, b), (std::vector<int>{grasp, wrist}));
  EXPECT_EQ(graph.entering(b, a), std::vector<int>{place});
  EXPECT_EQ(graph.entering(-1, b), (std::vector<int>{grasp, wrist}));
  EXPECT_EQ(graph.holding(b), std::vector<int>{wrist});
  EXPECT_TRUE(graph.holding(a).empty());
  EXPECT_THROW(graph.entering(a, a), UsageError);     // not a neighbour
  EXPECT_THROW(graph.entering(a, b, 0), UsageError);  // no alternatives
  EXPECT_THROW(graph.entering(a, 7), UsageError);
}

TEST(ConstraintGraph, AlternativesAreChosenOneAtATime) {
  const Scene& scene = regrasp();
  ConstraintGraph graph(scene);
  ExpressionGraph& g = graph.expressions();
  const int place = graph.add_constraint(placement_constraint(g, 0, 0, 0, -1), 0);
  const int at0 = graph.add_constraint(grasp_constraint(g, 0, 0, 0, 0.0, {}, "grasp@0"), 0);
  const int at90 = graph.add_constraint(grasp_constraint(g, 0, 0, 0, 1.5707963267948966, {}, "grasp@90"), 0);
  const int a = graph.add_mode({"placed", {placed(0, 0)}, {place}, {}, {}});
  const int b = graph.add_mode({"grasped", {grasped(0, 0)}, {}, {{at0}, {at90}}, {}});
  graph.add_neighbour(a, b);
  EXPECT_NO_THROW(graph.validate());
  EXPECT_EQ(graph.entering(a, b, 0), std::vector<int>{at0});
  EXPECT_EQ(graph.entering(a, b, 1), std::vector<int>{at90});
  EXPECT_THROW(graph.entering(a, b), UsageError);
  EXPECT_THROW(graph.entering(a, b, 2), UsageError);
}

TEST(ConstraintGraph, ValidateRejectsMisuse) {
  const Scene& scene = regrasp();
  auto with = [&](auto&& edit) {
    ConstraintGraph graph(scene);
    edit(graph);
    return graph;
  };
  EXPECT_THROW(with([](ConstraintGraph& g) {
                 g.add_mode({"a", {placed(0, 0)}, {}, {}, {3}});
               }).validate(),
               UsageError);  // dangling neighbour
  EXPECT_THROW(with([](ConstraintGraph& g) {
                 g.add_mode({"a", {placed(0, 0)}, {}, {}, {0}});
               }).validate(),
               UsageError);  // neighbours itself
  EXPECT_THROW(with([](ConstraintGraph& g) {
                 g.add_mode({"a", {placed(0, 0)}, {}, {}, {}});
                 g.add_mode({"a", {placed(0, 1)}, {}, {}, {}});
               }).validate(),
               UsageError);  // duplicate name
  EXPECT_THROW(with([](ConstraintGraph& g) {
                 g.add_mode({"a", {placed(0, 0)}, {}, {}, {}});
                 g.add_mode({"b", {placed(0, 0)}, {}, {}, {}});
               }).validate(),
               UsageError);  // duplicate discrete part
  EXPECT_THROW(with([](ConstraintGraph& g) {
                 g.add_mode({"a", {}, {}, {}, {}});
               }).validate(),
               UsageError);  // no attachment for the cube
  EXPECT_THROW(with([](ConstraintGraph& g) {
                 g.add_mode({"a", {placed(9, 0)}, {}, {}, {}});
               }).validate(),
               UsageError);  // no surface 9
  EXPECT_THROW(with([](ConstraintGraph& g) {
                 g.add_mode({"a", {placed(0, 0)}, {99}, {}, {}});
               }).validate(),
               UsageError);  // dangling constraint
  EXPECT_THROW(with([](ConstraintGraph& g) {
                 g.add_mode({"a", {placed(0, 0)}, {0}, {}, {}});
               }).validate(),
               UsageError);  // a shared constraint listed by a mode
  EXPECT_THROW(with([](ConstraintGraph& g) {
                 g.add_mode({"a", {placed(0, 0)}, {}, {{}}, {}});
               }).validate(),
               UsageError);  // empty alternative

  ConstraintGraph graph(scene);
  EXPECT_THROW(graph.add_constraint(joint_position_limits(graph.expressions(), {0}, "collision")),
               UsageError);
  EXPECT_THROW(graph.add_constraint(joint_position_limits(graph.expressions(), {0}, "x"), 1), UsageError);
  EXPECT_THROW(graph.add_shared(42), UsageError);
  EXPECT_THROW(graph.add_shared(0), UsageError);  // shared already
  EXPECT_THROW(graph.add_neighbour(0, 1), UsageError);
  EXPECT_THROW(graph.mode(0), UsageError);
  EXPECT_THROW(graph.mode_index("nothing"), InputError);
  EXPECT_THROW(graph.constraint_index("nothing"), InputError);
  ExpressionGraph other(scene);
  EXPECT_THROW(graph.add_constraint(joint_position_limits(other, {0})), UsageError);
}

}  // namespace
}  // namespace foliate
