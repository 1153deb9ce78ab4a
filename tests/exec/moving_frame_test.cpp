// The override of moving-frame motion in expr's KinematicState
// (set_moving_frame_motion), which the executor uses to track a disturbance
// sphere: the frame's pose and twist are what was set, whatever the time;
// a distance row to an obstacle on that frame has the signed distance as
// its value and the sphere's motion in its time partial and velocity
// (against central differences), the frame's acceleration is in the bias; clearing returns to the scene's
// motion; bad frames and values are UsageErrors; nothing allocates per cycle.
#include <gtest/gtest.h>

#include <cmath>

#include "exec_test_support.hpp"
#include "foliate/core/error.hpp"
#include "foliate/core/random.hpp"
#include "foliate/expr/constraint_set.hpp"
#include "foliate/expr/distance_constraints.hpp"
#include "foliate/model/kinematics.hpp"
#include "foliate/scene/signed_distance.hpp"
#include "model/allocation_counter.hpp"

namespace foliate {
namespace {

constexpr const char* kLink = "left_iiwa_link_7";

// ch4-1 with a sphere "probe" on a moving frame of its own, whose scene
// motion (constant velocity) differs from the one the tests set.
Scene probe_scene() {
  Scene scene = testing::ch4_1();
  MovingFrame frame;
  frame.name = "probe_frame";
  frame.initial_pose.translation() = Vec3(0.2, 0.3, 1.5);
  frame.linear_velocity = Vec3(0.0, 0.1, 0.0);
  scene.moving_frames.push_back(frame);
  Obstacle probe;
  probe.name = "probe";
  probe.frame = frame.name;
  probe.shapes.push_back(CollisionShape::sphere(0.05));
  scene.obstacles.push_back(probe);
  return scene;
}

std::vector<int> left_arm(const Scene& scene) {
  return scene.robots.front().q_indices.size() >= 7
             ? std::vector<int>(scene.robots.front().q_indices.begin(),
                                scene.robots.front().q_indices.begin() + 7)
             : std::vector<int>{};
}

Iso3 at(const Vec3& p) {
  Iso3 pose = Iso3::Identity();
  pose.translation() = p;
  return pose;
}

// The signed distance between the link's shapes and the probe at p.
double direct_distance(const Scene& scene, const VecX& q, const Vec3& p) {
  RobotData data(scene.model);
  compute_kinematics(scene.model, q, data);
  const int link = *scene.model.find_link(kLink);
  double d = INFINITY;
  for (const CollisionShape& shape : scene.model.link(link).collision) {
    d = std::min(d, signed_distance(shape, data.link_poses[static_cast<std::size_t>(link)],
                                    CollisionShape::sphere(0.05), at(p))
                        .distance);
  }
  return d;
}

class MovingFrameOverride : public ::testing::Test {
 protected:
  MovingFrameOverride()
      : scene_(probe_scene()),
        graph_(scene_),
        frame_(static_cast<int>(scene_.moving_frames.size()) - 1),
        set_(graph_, {distance_constraint(graph_, kLink, "probe", 0.0, 10.0)}, left_arm(scene_),
             testing::ch4_1_problem().start.attachments),
        data_(set_),
        state_(scene_) {}

  // Value, time partial and velocity of the one distance row with the probe
  // at p moving at v, the robot at (q, dq).
  struct Row {
    double value, time_partial, velocity;
  };
  Row row(const VecX& q, const VecX& dq, double t, const Vec3& p, const Vec3& v) {
    set_moving_frame_motion(state_, frame_, at(p), v);
    compute_kinematic_state(scene_, q, dq, t, testing::ch4_1_problem().start.attachments, state_);
    evaluate(set_, state_, data_);
    EXPECT_EQ(data_.rows.count, 1);
    return {data_.rows.value[0], data_.rows.time_partial[0], data_.rows.velocity[0]};
  }

  Scene scene_;
  ExpressionGraph graph_;
  int frame_;
  ConstraintSet set_;
  ConstraintData data_;
  KinematicState state_;
};

TEST_F(MovingFrameOverride, PoseAndTwistAreWhatWasSetWhateverTheTime) {
  const VecX& q = testing::ch4_1_problem().start.q;
  const VecX dq = VecX::Zero(q.size());
  const Vec3 p(0.5, 0.1, 0.7), v(0.2, -0.3, 0.1), w(0.0, 0.0, 0.5);
  set_moving_frame_motion(state_, frame_, at(p), v, w);
  for (const double t : {0.0, 3.0, 17.5}) {
    compute_kinematic_state(scene_, q, dq, t, testing::ch4_1_problem().start.attachments, state_);
    EXPECT_TRUE(state_.moving_frame_poses[static_cast<std::size_t>(frame_)].isApprox(at(p)));
    EXPECT_TRUE(state_.moving_frame_velocities[static_cast<std::size_t>(frame_)].isApprox(v));
    EXPECT_TRUE(state_.moving_frame_angular_velocities[static_cast<std::size_t>(frame_)].isApprox(w));
    EXPECT_TRUE(carrier_pose(state_, {CarrierKind::kMovingFrame, frame_}).isApprox(at(p)));
  }
  // Cleared: the scene's motion again, from the next computation on.
  clear_moving_frame_motion(state_, frame_);
  compute_kinematic_state(scene_, q, dq, 2.0, testing::ch4_1_problem().start.attachments, state_);
  const MovingFrame& f = scene_.moving_frames[static_cast<std::size_t>(frame_)];
  EXPECT_TRUE(state_.moving_frame_poses[static_cast<std::size_t>(frame_)].isApprox(f.pose_at(2.0)));
  EXPECT_TRUE(state_.moving_frame_velocities[static_cast<std::size_t>(frame_)].isApprox(f.linear_velocity));
}

TEST_F(MovingFrameOverride, DistanceRowFollowsTheTrackedSphere) {
  Rng rng(7);
  const VecX& q0 = testing::ch4_1_problem().start.q;
  RobotData data(scene_.model);
  const int link = *scene_.model.find_link(kLink);
  for (int k = 0; k < 20; ++k) {
    VecX q = q0, dq = VecX::Zero(q0.size());
    for (int i : left_arm(scene_)) {
      q[i] += rng.uniform(-0.3, 0.3);
      dq[i] = rng.uniform(-0.5, 0.5);
    }
    compute_kinematics(scene_.model, q, data);
    // The probe 5 to 30 cm from the link origin, moving at up to 0.5 m/s.
    const Vec3 p = data.link_poses[static_cast<std::size_t>(link)].translation() +
                   rng.unit_vector() * rng.uniform(0.15, 0.3);
    const Vec3 v = rng.unit_vector() * rng.uniform(0.0, 0.5);
    const Row r = row(q, dq, 1.0, p, v);
    EXPECT_NEAR(r.value, direct_distance(scene_, q, p), 1e-12);
    // ∂d/∂t: the probe moves, the robot stays.
    const double h = 1e-6;
    const double dt_partial =
        (row(q, dq, 1.0, p + h * v, v).value - row(q, dq, 1.0, p - h * v, v).value) / (2 * h);
    EXPECT_NEAR(r.time_partial, dt_partial, 1e-6);
    // ḋ: both move.
    const double rate =
        (row(q + h * dq, dq, 1.0, p + h * v, v).value - row(q - h * dq, dq, 1.0, p - h * v, v).value) /
        (2 * h);
    EXPECT_NEAR(r.velocity, rate, 1e-6);
  }
}

TEST_F(MovingFrameOverride, FrameAccelerationIsInTheBias) {
  // p_frame − p_link: its bias (q̈ = 0) is the frame's acceleration minus the
  // link origin's bias acceleration; velocity and time partial carry the
  // frame's velocity.
  const int link = *scene_.model.find_link(kLink);
  Constraint offset("offset", graph_);
  offset.add_rows(
      "d", graph_.sub(graph_.position(graph_.moving_frame(frame_)), graph_.position(graph_.link_frame(link))),
      Bounds::equal(0.0));
  const ConstraintSet set(graph_, {offset}, left_arm(scene_), testing::ch4_1_problem().start.attachments);
  ConstraintData data(set);
  VecX q = testing::ch4_1_problem().start.q, dq = VecX::Zero(q.size());
  for (int i : left_arm(scene_)) dq[i] = 0.3;
  const Vec3 v(0.2, -0.1, 0.05), a(0.5, 1.0, -2.0);
  set_moving_frame_motion(state_, frame_, at(Vec3(0.5, 0.1, 0.7)), v, Vec3::Zero(), a);
  compute_kinematic_state(scene_, q, dq, 1.0, testing::ch4_1_problem().start.attachments, state_);
  evaluate(set, state_, data);
  ASSERT_EQ(data.rows.count, 3);
  const std::size_t l = static_cast<std::size_t>(link);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(data.rows.bias[i], a[i] - state_.link_bias_acceleration[l][i], 1e-12);
    EXPECT_NEAR(data.rows.time_partial[i], v[i], 1e-12);
    EXPECT_NEAR(data.rows.velocity[i], v[i] - state_.link_velocity[l][i], 1e-12);
  }
}

TEST_F(MovingFrameOverride, BadFramesAndValuesAreUsageErrors) {
  const Vec3 p(0.5, 0.1, 0.7);
  EXPECT_THROW(set_moving_frame_motion(state_, -1, at(p), Vec3::Zero()), UsageError);
  EXPECT_THROW(set_moving_frame_motion(state_, frame_ + 1, at(p), Vec3::Zero()), UsageError);
  EXPECT_THROW(set_moving_frame_motion(state_, frame_, at(p), Vec3(NAN, 0, 0)), UsageError);
  EXPECT_THROW(
      set_moving_frame_motion(state_, frame_, at(p), Vec3::Zero(), Vec3::Zero(), Vec3(0, 0, INFINITY)),
      UsageError);
  EXPECT_THROW(set_moving_frame_motion(state_, frame_, at(Vec3(0, INFINITY, 0)), Vec3::Zero()), UsageError);
  EXPECT_THROW(clear_moving_frame_motion(state_, frame_ + 1), UsageError);
}

TEST_F(MovingFrameOverride, NoAllocationPerCycle) {
  const VecX& q = testing::ch4_1_problem().start.q;
  const VecX dq = VecX::Zero(q.size());
  const auto& attachments = testing::ch4_1_problem().start.attachments;
  row(q, dq, 0.0, Vec3(0.5, 0.3, 0.8), Vec3::Zero());  // warm up
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 100; ++k) {
    set_moving_frame_motion(state_, frame_, at(Vec3(0.5, 0.3, 0.8 - 0.001 * k)), Vec3(0, 0, -0.2));
    compute_kinematic_state(scene_, q, dq, 0.005 * k, attachments, state_);
    evaluate(set_, state_, data_);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

}  // namespace
}  // namespace foliate
