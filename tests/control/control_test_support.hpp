#pragma once
// Shared by the controller tests: the shipped scenes and their generated
// constraint graphs, random valid start states, and the check of a
// simulated trajectory against the safety constraints (every sample).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "foliate/control/simulation.hpp"
#include "foliate/core/random.hpp"
#include "foliate/expr/constraint_set.hpp"
#include "foliate/graph/constraint_graph.hpp"
#include "foliate/model/analytic_ik.hpp"
#include "foliate/model/kinematics.hpp"
#include "foliate/scene/collision_checker.hpp"
#include "foliate/scene/scene_loader.hpp"

namespace foliate::testing {

inline const Scene& shipped_scene(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Scene>> cache;
  auto& slot = cache[name];
  if (!slot) slot = std::make_unique<Scene>(load_scene(std::string(FOLIATE_SOURCE_DIR) + "/scenes/" + name));
  return *slot;
}

/// Activation distance of the distance rows [m]: a row that appears at
/// distance A to a pair approaching at speed v follows the desired dynamics
/// without crossing the margin only if v <= s A, s = √K (ζ + √(ζ² − 1)) =
/// 6.97/s for the seed's gains; the arms reach about 2 m/s, so 0.3 m, not
/// the expression default of 0.1 m (docs/controllers.md).
constexpr double kActivation = 0.3;

/// How far below its margin (0) a distance row may end [m]. The desired
/// dynamics approach a contact asymptotically, so a controller pressing into
/// one (a stuck grasp) sits on it, and then: u is held over a cycle while
/// the bias changes; the distance rows' bias is a model (the frozen contact,
/// corrected by what the row did over the last cycle); and a shape pair has
/// one row, its closest points, so a second part of a long shape (a capsule
/// lying on a table, rolling) approaching unseen becomes the closest with a
/// velocity. Measured worst over 150 stuck grasps from random starts at 40
/// and 200 Hz (seeds 1, 7, 11): 1.4e-3 m, the rolling capsule; joint
/// targets: a few 1e-6 m.
constexpr double kDistanceTolerance = 2e-3;
/// Joint position and velocity limits are linear rows: no tolerance beyond rounding.
constexpr double kLimitTolerance = 1e-9;  // [rad | m], [rad/s | m/s]

/// The generated pick/place graph of a shipped scene (built once), with
/// kActivation.
inline const ConstraintGraph& shipped_graph(const std::string& name) {
  static std::map<std::string, std::unique_ptr<ConstraintGraph>> cache;
  auto& slot = cache[name];
  if (!slot) {
    PickPlaceGraphSettings settings;
    settings.collision.activation = kActivation;
    slot = std::make_unique<ConstraintGraph>(build_pick_place_graph(shipped_scene(name), settings));
  }
  return *slot;
}

/// Count from the environment (FOLIATE_TEST_COUNT), else `fallback`.
inline int test_count(int fallback) {
  const char* text = std::getenv("FOLIATE_TEST_COUNT");
  return text != nullptr && std::atoi(text) > 0 ? std::atoi(text) : fallback;
}
inline std::uint64_t test_seed(std::uint64_t fallback) {
  const char* text = std::getenv("FOLIATE_TEST_SEED");
  return text != nullptr ? std::strtoull(text, nullptr, 10) : fallback;
}

/// T_surface_object of a cube-like object resting with face `face` down at
/// (x, y), turned by yaw about the surface normal.
inline Iso3 resting_pose(const Scene& scene, int object, int face, double x, double y, double yaw) {
  const StableFace& f = scene.objects[static_cast<std::size_t>(object)].faces[static_cast<std::size_t>(face)];
  Iso3 t = Iso3::Identity();
  t.linear() = AngleAxis(yaw, Vec3::UnitZ()).toRotationMatrix() *
               Quat::FromTwoVectors(f.normal, -Vec3::UnitZ()).toRotationMatrix();
  t.translation() = Vec3(x, y, f.offset);
  return t;
}

/// A configuration drawn by `draw` until it lies within the limits and is
/// collision free with `attachments` (at most `tries` draws).
template <typename Draw>
std::optional<VecX> valid_configuration(const Scene& scene, const CollisionChecker& checker,
                                        const std::vector<Attachment>& attachments, Draw&& draw,
                                        int tries = 1000) {
  const CollisionWorkspacePtr ws = checker.make_workspace();
  for (int i = 0; i < tries; ++i) {
    VecX q = draw();
    q = q.cwiseMax(scene.model.lower_limits()).cwiseMin(scene.model.upper_limits());
    if (checker.is_valid(q, attachments, 0.0, *ws)) return q;
  }
  return std::nullopt;
}

/// The analytic IK of the seven-axis arm that carries a gripper.
class ArmIk {
 public:
  ArmIk(const Scene& scene, int gripper)
      : scene_(scene), gripper_(scene.grippers[static_cast<std::size_t>(gripper)]) {
    const RobotModel& model = scene.model;
    const auto& support = model.support(gripper_.link);
    const int first = model.joint_of_coordinate(support[support.size() - 7]);
    ik_ = std::make_unique<AnalyticIk>(model, model.link(model.joint(first).parent_link).name,
                                       model.link(gripper_.link).name);
  }

  /// Configurations (q0 with the arm's seven joints replaced) that put the
  /// gripper's grasp frame at T_world_grasp, over `angles` arm angles and
  /// every branch within the limits, nearest to q0 first.
  std::vector<VecX> solutions(const VecX& q0, const Iso3& T_world_grasp, int angles = 24) const {
    RobotData data(scene_.model);
    compute_kinematics(scene_.model, q0, data);
    AnalyticIkSolutions found;
    std::vector<VecX> out;
    for (int a = 0; a < angles; ++a) {
      const double psi = -std::numbers::pi + 2.0 * std::numbers::pi * (a + 0.5) / angles;
      ik_->solve_in_world(data, T_world_grasp * gripper_.grasp_frame.inverse(), psi, found);
      for (int i = 0; i < found.count; ++i) {
        VecX q = q0;
        ik_->set_chain_configuration(found.q[static_cast<std::size_t>(i)], q);
        out.push_back(std::move(q));
      }
    }
    std::sort(out.begin(), out.end(),
              [&](const VecX& a, const VecX& b) { return (a - q0).squaredNorm() < (b - q0).squaredNorm(); });
    return out;
  }

 private:
  const Scene& scene_;
  const Gripper& gripper_;
  std::unique_ptr<AnalyticIk> ik_;
};

/// What a trajectory check found: the largest violation of every safety row
/// (joint position and velocity limits, distance rows) over all samples.
struct SafetyReport {
  double worst_limit = 0.0;     // [rad | m] beyond a position limit
  double worst_velocity = 0.0;  // [rad/s | m/s] beyond a velocity limit
  double min_distance = 1e9;    // [m] smallest distance row value (margin 0)
  int samples = 0;
  std::string closest;  // the row of min_distance and its time
};

/// Checks every sample of a recorded simulation: limits from the model,
/// distances by the graph's collision constraint (every pair nearer than
/// its activation distance gives a row, so no pair nearer than that is
/// missed). `before` and `after`: the attachments of samples in the
/// controller's mode and in the target mode. (The collision checker is not
/// asked: it counts touching contacts, which the margin-0 rows allow.)
inline SafetyReport check_trajectory(const ConstraintGraph& graph, const SimulatedTrajectory& trajectory,
                                     int mode, const std::vector<Attachment>& before,
                                     const std::vector<Attachment>& after) {
  const Scene& scene = graph.scene();
  const VecX lower = scene.model.lower_limits(), upper = scene.model.upper_limits();
  const VecX vmax = scene.model.velocity_limits();
  const Constraint& collision = graph.constraint(graph.constraint_index("collision"));
  const ConstraintSet set_before(graph.expressions(), {collision}, graph.controllable(), before);
  const ConstraintSet set_after(graph.expressions(), {collision}, graph.controllable(), after);
  ConstraintData data_before(set_before), data_after(set_after);
  SafetyReport out;
  for (std::size_t k = 0; k < trajectory.times.size(); ++k) {
    const VecX& q = trajectory.q[k];
    const VecX& dq = trajectory.dq[k];
    const bool switched = trajectory.modes[k] != mode;
    const std::vector<Attachment>& attachments = switched ? after : before;
    for (int i : graph.controllable()) {
      out.worst_limit = std::max({out.worst_limit, lower[i] - q[i], q[i] - upper[i]});
      out.worst_velocity = std::max(out.worst_velocity, std::abs(dq[i]) - vmax[i]);
    }
    ConstraintData& data = switched ? data_after : data_before;
    evaluate(switched ? set_after : set_before, q, dq, trajectory.times[k], attachments, data);
    for (int i = 0; i < data.rows.count; ++i) {
      if (data.rows.value[i] < out.min_distance) {
        out.min_distance = data.rows.value[i];
        out.closest =
            (switched ? set_after : set_before).row_name(data.rows.info[static_cast<std::size_t>(i)]) +
            " at t = " + std::to_string(trajectory.times[k]);
      }
    }
    ++out.samples;
  }
  return out;
}

}  // namespace foliate::testing
