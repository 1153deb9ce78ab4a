// The batch evaluator: row layout and identities, bounds, one kinematic
// state shared by several sets, culling statistics, evaluation without
// heap allocation, and misuse.
#include "foliate/expr/constraint_set.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "expr_test_support.hpp"
#include "foliate/core/error.hpp"
#include "foliate/expr/contact_constraints.hpp"
#include "foliate/expr/distance_constraints.hpp"
#include "foliate/expr/joint_constraints.hpp"
#include "model/allocation_counter.hpp"

namespace foliate {
namespace {

using testing::dual_scene;
using testing::random_state;

struct DualArmSet {
  explicit DualArmSet(const Scene& scene) : graph(scene), checker(scene) {}
  std::vector<Constraint> constraints(double activation) {
    const std::vector<int> coords = actuated_coordinates(graph.scene().model);
    CollisionAvoidanceSettings settings;
    settings.margin = 0.01;
    settings.activation = activation;
    return {joint_position_limits(graph, coords), joint_velocity_limits(graph, coords),
            collision_avoidance(graph, checker, settings),
            grasp_constraint(graph, "right_hand", "cube", "top", std::numbers::pi / 2)};
  }
  ExpressionGraph graph;
  CollisionChecker checker;
};

TEST(ConstraintSet, LaysOutRowsInConstraintOrder) {
  const Scene& scene = dual_scene();
  DualArmSet d(scene);
  const std::vector<int> coords = actuated_coordinates(scene.model);
  Rng rng(testing::test_seed());
  const testing::TestState s = random_state(scene, rng, "holding");
  const ConstraintSet set(d.graph, d.constraints(0.1), coords, s.attachments);
  EXPECT_EQ(set.fixed_rows(), 14 + 14 + 12);
  EXPECT_EQ(set.max_rows(),
            set.fixed_rows() + static_cast<int>(set.constraints()[2].distance_rows()->pairs.size()));
  ConstraintData data(set);
  evaluate(set, s.q, s.dq, s.t, s.attachments, data);
  const ConstraintRows& r = data.rows;
  ASSERT_GE(r.count, set.fixed_rows());
  int previous = -1;
  for (int i = 0; i < r.count; ++i) {
    const RowInfo& info = r.info[static_cast<std::size_t>(i)];
    EXPECT_GE(info.constraint, previous);
    previous = info.constraint;
    EXPECT_EQ(info.distance, info.constraint == 2);
    if (info.distance) {
      EXPECT_EQ(info.kind, RowKind::kInequality);
      EXPECT_EQ(info.level, RowLevel::kPosition);
      EXPECT_NE(set.row_name(info).find('~'), std::string::npos);
    }
    EXPECT_LE(r.lower[i], r.upper[i]);
    EXPECT_EQ(info.kind == RowKind::kEquality, r.lower[i] == r.upper[i]);
    if (info.level == RowLevel::kVelocity) {
      EXPECT_EQ(r.velocity[i], 0.0);
      EXPECT_EQ(r.time_partial[i], 0.0);
    }
  }
  // The grasp's rows come last, after the distance rows.
  const RowInfo& last = r.info[static_cast<std::size_t>(r.count - 1)];
  EXPECT_EQ(last.constraint, 3);
  EXPECT_EQ(set.row_name(last), "grasp.right_hand.cube.top/velocity.wz");
  EXPECT_EQ(r.distance_rows, r.count - set.fixed_rows());
}

TEST(ConstraintSet, SharesOneKinematicStateAcrossSets) {
  const Scene& scene = dual_scene();
  DualArmSet d(scene);
  const std::vector<int> coords = actuated_coordinates(scene.model);
  Rng rng(testing::test_seed() + 1);
  const testing::TestState s = random_state(scene, rng, "carried");
  std::vector<Constraint> all = d.constraints(0.2);
  const ConstraintSet safety(d.graph, {all[0], all[1], all[2]}, coords, s.attachments);
  const ConstraintSet task(d.graph, {all[3]}, coords, s.attachments);
  const ConstraintSet both(d.graph, all, coords, s.attachments);
  KinematicState ks(scene);
  compute_kinematic_state(scene, s.q, s.dq, s.t, s.attachments, ks);
  ConstraintData a(safety), b(task), c(both);
  evaluate(safety, ks, a);
  evaluate(task, ks, b);
  evaluate(both, s.q, s.dq, s.t, s.attachments, c);
  ASSERT_EQ(a.rows.count + b.rows.count, c.rows.count);
  for (int i = 0; i < c.rows.count; ++i) {
    const bool first = i < a.rows.count;
    const ConstraintRows& part = first ? a.rows : b.rows;
    const int k = first ? i : i - a.rows.count;
    EXPECT_EQ(part.value[k], c.rows.value[i]);
    EXPECT_EQ(part.bias[k], c.rows.bias[i]);
    EXPECT_EQ(part.velocity[k], c.rows.velocity[i]);
    EXPECT_EQ(part.jacobian.row(k), c.rows.jacobian.row(i));
  }
}

TEST(ConstraintSet, CullsFarPairs) {
  const Scene& scene = dual_scene();
  DualArmSet d(scene);
  const std::vector<int> coords = actuated_coordinates(scene.model);
  Rng rng(testing::test_seed() + 2);
  const testing::TestState s = random_state(scene, rng, "resting");
  int previous_rows = -1;
  for (double activation : {0.02, 0.1, 0.3, 10.0}) {
    const ConstraintSet set(d.graph, {d.constraints(activation)[2]}, coords, s.attachments);
    ConstraintData data(set);
    evaluate(set, s.q, s.dq, s.t, s.attachments, data);
    const ConstraintRows& r = data.rows;
    EXPECT_LE(r.distance_rows, r.distance_narrow);
    EXPECT_LE(r.distance_narrow, r.distance_pairs);
    EXPECT_GE(r.distance_rows, previous_rows);
    previous_rows = r.distance_rows;
    if (activation == 10.0) {
      // Everything is near: every pair the attachment rules leave has a row.
      EXPECT_EQ(r.distance_rows, r.distance_pairs);
    }
    if (activation == 0.02) {
      EXPECT_LT(r.distance_narrow, r.distance_pairs / 4);  // most pairs stop at the sphere test
    }
  }
}

TEST(ConstraintSet, EvaluatesWithoutAllocating) {
  const Scene& scene = dual_scene();
  DualArmSet d(scene);
  const std::vector<int> coords = actuated_coordinates(scene.model);
  Rng rng(testing::test_seed() + 3);
  const testing::TestState s = random_state(scene, rng, "holding");
  const ConstraintSet set(d.graph, d.constraints(0.2), coords, s.attachments);
  ConstraintData data(set);
  evaluate(set, s.q, s.dq, s.t, s.attachments, data);
  // libccd's EPA allocates when a cylinder overlaps a capsule, box or
  // cylinder (docs/signed-distance.md): states with such an overlap are left
  // out.
  auto cylinder_overlap = [&] {
    for (int i = 0; i < data.rows.count; ++i) {
      const RowInfo& info = data.rows.info[static_cast<std::size_t>(i)];
      if (!info.distance || data.rows.value[i] >= 0.0) continue;
      const DistanceRowSet& rows =
          *set.constraints()[static_cast<std::size_t>(info.constraint)].distance_rows();
      const auto& [a, b] = rows.pairs[static_cast<std::size_t>(info.row)];
      if (rows.shapes[static_cast<std::size_t>(a)].geometry.type == ShapeType::kCylinder ||
          rows.shapes[static_cast<std::size_t>(b)].geometry.type == ShapeType::kCylinder) {
        return true;
      }
    }
    return false;
  };
  std::vector<testing::TestState> states;
  while (states.size() < 20) {
    testing::TestState st = random_state(scene, rng, "holding");
    evaluate(set, st.q, st.dq, st.t, st.attachments, data);
    if (!cylinder_overlap()) states.push_back(std::move(st));
  }
  int rows = 0;
  g_allocations = 0;
  g_counting = true;
  for (const auto& st : states) {
    evaluate(set, st.q, st.dq, st.t, st.attachments, data);
    rows += data.rows.distance_rows;
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(rows, 0);
}

TEST(ConstraintSet, RejectsMisuse) {
  const Scene& scene = dual_scene();
  DualArmSet d(scene);
  ExpressionGraph other(scene);
  const std::vector<int> coords = actuated_coordinates(scene.model);
  const auto& mode = scene.tasks.front().start.attachments;
  const Constraint foreign = joint_position_limits(other, coords);
  EXPECT_THROW(ConstraintSet(d.graph, {foreign}, coords, mode), UsageError);
  const Constraint limits = joint_position_limits(d.graph, coords);
  EXPECT_THROW(ConstraintSet(d.graph, {limits}, {0, 14}, mode), UsageError);
  EXPECT_THROW(ConstraintSet(d.graph, {limits}, coords, {}), UsageError);
  // Only the right arm is controllable: the left arm's limits are fine as
  // part of a constraint that covers both, but not on their own.
  EXPECT_NO_THROW(ConstraintSet(d.graph, {limits}, {7, 8}, mode));
  EXPECT_THROW(ConstraintSet(d.graph, {joint_position_limits(d.graph, {0, 1})}, {7, 8}, mode), InputError);
  EXPECT_THROW(ConstraintSet(d.graph, {Constraint("empty", d.graph)}, coords, mode), InputError);
  const ConstraintSet a(d.graph, {limits}, coords, mode), b(d.graph, {limits}, coords, mode);
  ConstraintData data(a);
  KinematicState ks(scene);
  EXPECT_THROW(evaluate(b, ks, data), UsageError);
  EXPECT_THROW(evaluate(a, ks, data), UsageError);  // state not computed
  // Bounds and distance sets.
  Constraint c("c", d.graph);
  EXPECT_THROW(c.add_row("r", d.graph.time(), Bounds::between(1.0, 0.0)), UsageError);
  EXPECT_THROW(c.add_row("r", d.graph.time(), Bounds::between(-INFINITY, INFINITY)), UsageError);
  EXPECT_THROW(c.add_row("r", d.graph.time(), Bounds::equal(NAN)), UsageError);
  DistanceRowSet rows;
  rows.margin = 0.2;
  rows.activation = 0.1;
  EXPECT_THROW(c.set_distance_rows(rows), UsageError);
  rows.margin = 0.0;
  rows.shapes.push_back(
      {{BodyKind::kLink, 3}, 0, d.graph.link_frame(3).node, CollisionShape::sphere(0.1), 0.1});
  rows.pairs.push_back({0, 0});
  EXPECT_THROW(c.set_distance_rows(rows), UsageError);  // a body against itself
  rows.pairs = {{0, 1}};
  EXPECT_THROW(c.set_distance_rows(rows), UsageError);  // index out of range
}

}  // namespace
}  // namespace foliate
