// KinematicState: link poses equal forward kinematics; link twists and bias
// accelerations against differences of forward kinematics along
// q(s) = q + s q̇ (q̈ = 0), on the dual-arm scene and on a synthetic tree with
// prismatic, continuous, oblique and rotated joints; object carriers
// against scene_kinematics; bad input; no allocation.
#include "foliate/expr/kinematic_state.hpp"

#include <gtest/gtest.h>

#include "expr_test_support.hpp"
#include "foliate/core/error.hpp"
#include "foliate/model/kinematics.hpp"
#include "foliate/scene/scene_kinematics.hpp"
#include "model/allocation_counter.hpp"

namespace foliate {
namespace {

using testing::dual_scene;
using testing::random_state;
using testing::rotation_log;

// Oblique and axis-aligned revolute joints, prismatic joints (one after a
// revolute joint, one carrying a revolute joint), a continuous joint,
// rotated joint frames and two branches.
const char* kTreeUrdf = R"(<?xml version="1.0"?>
<robot name="tree">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/>
  <link name="f"/>
  <joint name="j_a" type="revolute">
    <parent link="base"/><child link="a"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.5 1.1"/><axis xyz="1 2 3"/>
    <limit lower="-2" upper="2.5" velocity="1" effort="10"/>
  </joint>
  <joint name="j_b" type="prismatic">
    <parent link="a"/><child link="b"/>
    <origin xyz="0 0.1 0.2" rpy="1.2 0.1 -0.4"/><axis xyz="1 1 0"/>
    <limit lower="-0.2" upper="0.5" velocity="0.5" effort="100"/>
  </joint>
  <joint name="j_c" type="continuous">
    <parent link="b"/><child link="c"/>
    <origin xyz="0.05 0 0.1" rpy="0 0.7 0"/><axis xyz="0 0 -1"/>
    <limit velocity="2" effort="5"/>
  </joint>
  <joint name="j_d" type="fixed">
    <parent link="c"/><child link="d"/><origin xyz="0.2 0.1 0" rpy="-0.3 0.2 0.9"/>
  </joint>
  <joint name="j_e" type="revolute">
    <parent link="d"/><child link="e"/>
    <origin xyz="0 0 0.15" rpy="0.4 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <joint name="j_f" type="prismatic">
    <parent link="a"/><child link="f"/>
    <origin xyz="0 -0.3 0" rpy="0 0 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-0.3" upper="0.3" velocity="1" effort="1"/>
  </joint>
</robot>)";

Scene tree_scene() {
  Scene scene;
  scene.name = "tree";
  UrdfOptions options;
  options.default_acceleration = 10.0;
  options.base_pose.translation() = Vec3(0.1, 0.2, 0.05);
  scene.model.add_urdf_string(kTreeUrdf, options);
  return scene;
}

// Twist and bias of every link against differences of forward kinematics.
void check_links(const Scene& scene, const testing::TestState& s) {
  const RobotModel& model = scene.model;
  KinematicState ks(scene);
  compute_kinematic_state(scene, s.q, s.dq, s.t, s.attachments, ks);
  RobotData plus(model), minus(model), zero(model);
  compute_kinematics(model, s.q, zero);
  const double h = 1e-6, h2 = 1e-4;
  for (std::size_t l = 0; l < model.links().size(); ++l) {
    SCOPED_TRACE(model.links()[l].name);
    EXPECT_TRUE(ks.robot.link_poses[l].isApprox(zero.link_poses[l], 1e-15));
    compute_kinematics(model, s.q + h * s.dq, plus);
    compute_kinematics(model, s.q - h * s.dq, minus);
    const Vec3 v = (plus.link_poses[l].translation() - minus.link_poses[l].translation()) / (2 * h);
    const Vec3 w =
        rotation_log(plus.link_poses[l].linear() * minus.link_poses[l].linear().transpose()) / (2 * h);
    EXPECT_LT((ks.link_velocity[l] - v).norm(), 1e-8);
    EXPECT_LT((ks.link_angular_velocity[l] - w).norm(), 1e-8);
    compute_kinematics(model, s.q + h2 * s.dq, plus);
    compute_kinematics(model, s.q - h2 * s.dq, minus);
    const Iso3& p0 = zero.link_poses[l];
    const Vec3 a =
        (plus.link_poses[l].translation() - 2 * p0.translation() + minus.link_poses[l].translation()) /
        (h2 * h2);
    const Vec3 alpha = (rotation_log(plus.link_poses[l].linear() * p0.linear().transpose()) +
                        rotation_log(minus.link_poses[l].linear() * p0.linear().transpose())) /
                       (h2 * h2);
    EXPECT_LT((ks.link_bias_acceleration[l] - a).norm(), 5e-5 * (1 + a.norm()));
    EXPECT_LT((ks.link_bias_angular_acceleration[l] - alpha).norm(), 5e-5 * (1 + alpha.norm()));
  }
}

TEST(KinematicState, LinkTwistsAndBiasesMatchDifferencesOnTheDualArm) {
  Rng rng(testing::test_seed());
  for (int k = 0; k < testing::test_count(10); ++k)
    check_links(dual_scene(), random_state(dual_scene(), rng));
}

TEST(KinematicState, LinkTwistsAndBiasesMatchDifferencesOnASyntheticTree) {
  const Scene scene = tree_scene();
  Rng rng(testing::test_seed() + 1);
  for (int k = 0; k < testing::test_count(30); ++k) {
    testing::TestState s;
    s.q.resize(scene.model.dof());
    s.dq.resize(scene.model.dof());
    for (int i = 0; i < scene.model.dof(); ++i) {
      s.q[i] = rng.uniform(-0.15, 0.25);
      s.dq[i] = rng.uniform(-1.5, 1.5);
    }
    check_links(scene, s);
  }
}

TEST(KinematicState, ObjectsFollowTheirAttachments) {
  const Scene& scene = dual_scene();
  Rng rng(7);
  RobotData data(scene.model);
  for (const char* task : {"resting", "holding", "carried"}) {
    SCOPED_TRACE(task);
    const testing::TestState s = random_state(scene, rng, task);
    KinematicState ks(scene);
    compute_kinematic_state(scene, s.q, s.dq, s.t, s.attachments, ks);
    compute_kinematics(scene.model, s.q, data);
    for (std::size_t o = 0; o < scene.objects.size(); ++o) {
      const Iso3 want = object_pose(scene, data, s.attachments[o], s.t);
      const Iso3 got = carrier_pose(ks, ks.object_carriers[o]) * ks.object_offsets[o];
      EXPECT_TRUE(got.isApprox(want, 1e-12)) << scene.objects[o].name;
      switch (s.attachments[o].kind) {
        case AttachmentKind::kGrasped:
          EXPECT_EQ(ks.object_carriers[o].kind, CarrierKind::kLink);
          break;
        case AttachmentKind::kPlaced:
          EXPECT_EQ(ks.object_carriers[o].kind,
                    scene.surfaces[static_cast<std::size_t>(s.attachments[o].parent)].frame == "world"
                        ? CarrierKind::kWorld
                        : CarrierKind::kMovingFrame);
          break;
        case AttachmentKind::kFixed:
          EXPECT_EQ(ks.object_carriers[o].kind,
                    s.attachments[o].parent < 0 ? CarrierKind::kWorld : CarrierKind::kMovingFrame);
          break;
      }
    }
    for (std::size_t m = 0; m < scene.moving_frames.size(); ++m) {
      EXPECT_TRUE(ks.moving_frame_poses[m].isApprox(scene.moving_frames[m].pose_at(s.t), 1e-15));
    }
  }
}

TEST(KinematicState, RejectsBadInput) {
  const Scene& scene = dual_scene();
  KinematicState ks(scene);
  const int n = scene.model.dof();
  const auto att = scene.tasks.front().start.attachments;
  EXPECT_THROW(compute_kinematic_state(scene, VecX::Zero(n - 1), VecX::Zero(n), 0.0, att, ks), UsageError);
  EXPECT_THROW(compute_kinematic_state(scene, VecX::Zero(n), VecX::Zero(n + 1), 0.0, att, ks), UsageError);
  EXPECT_THROW(compute_kinematic_state(scene, VecX::Zero(n), VecX::Zero(n), 0.0, {}, ks), UsageError);
  auto bad = att;
  bad[0].kind = AttachmentKind::kGrasped;
  bad[0].parent = 7;
  EXPECT_THROW(compute_kinematic_state(scene, VecX::Zero(n), VecX::Zero(n), 0.0, bad, ks), UsageError);
  bad[0].kind = AttachmentKind::kPlaced;
  bad[0].parent = -1;
  EXPECT_THROW(compute_kinematic_state(scene, VecX::Zero(n), VecX::Zero(n), 0.0, bad, ks), UsageError);
  const Scene other = tree_scene();
  KinematicState wrong(other);
  EXPECT_THROW(compute_kinematic_state(scene, VecX::Zero(n), VecX::Zero(n), 0.0, att, wrong), UsageError);
}

TEST(KinematicState, ComputesWithoutAllocating) {
  const Scene& scene = dual_scene();
  Rng rng(3);
  const testing::TestState s = random_state(scene, rng, "holding");
  KinematicState ks(scene);
  compute_kinematic_state(scene, s.q, s.dq, s.t, s.attachments, ks);
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 10; ++i) compute_kinematic_state(scene, s.q, s.dq, s.t + i, s.attachments, ks);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

}  // namespace
}  // namespace foliate
