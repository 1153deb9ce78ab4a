// The desired constraint dynamics of seed 4.2 on single rows, against their
// closed forms. The regrasp arm with a hand-made graph: mode A (cube on
// the lower table), its neighbours entered by one robot row each (joint 1
// at 0.3 rad, at least 0.3 rad, at most 0.3 rad, its velocity zero) and a
// mode holding joint 1 below 0.2 rad. Solving the QP of one row exactly: with weights
// w_u (u), w_z (zero-velocity rows) and w_s (slack) the cycle gives
//   u = (w_s a − w_z D q̇) / (w_u + w_z + w_s),   a = −K e − D ė,
// so the row follows ë = −K' e − D' ė with K' = K w_s / W and
// D' = D (w_s + w_z) / W, W = w_u + w_z + w_s: the seed's K = 20 and damping
// ratio 1.1 up to 0.1 %.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "control_test_support.hpp"
#include "foliate/control/simulation.hpp"
#include "foliate/expr/joint_constraints.hpp"

namespace foliate {
namespace {

using testing::shipped_scene;

constexpr double kTarget = 0.3;  // [rad] joint 1

struct SingleRowGraph {
  SingleRowGraph() : scene(shipped_scene("regrasp.yaml")), graph(scene) {
    ExpressionGraph& g = graph.expressions();
    const ScalarExpr q0 = g.joint_position(0);
    auto mode = [&](const std::string& name, Bounds bounds, bool velocity, int grasp_family) {
      Constraint c(name + "_row", g);
      if (velocity) {
        c.add_row("v", g.velocity(q0), bounds);
      } else {
        c.add_row("q", q0, bounds);
      }
      const int index = graph.add_constraint(std::move(c));
      Attachment a;
      a.kind = AttachmentKind::kGrasped;
      a.parent = 0;
      a.feature = grasp_family;
      const int m = graph.add_mode({name, {a}, {index}, {}, {}});
      graph.add_neighbour(start, m);
      return m;
    };
    Attachment placed;
    placed.kind = AttachmentKind::kPlaced;
    placed.parent = 0;
    placed.feature = 0;
    placed.relative = testing::resting_pose(scene, 0, 0, 0.0, -0.2, 0.0);
    start_attachments = {placed};
    start = graph.add_mode({"start", {placed}, {}, {}, {}});
    equal = mode("equal", Bounds::equal(kTarget), false, 0);
    at_least = mode("at_least", Bounds::at_least(kTarget), false, 1);
    at_most = mode("at_most", Bounds::at_most(kTarget), false, 2);
    still = mode("still", Bounds::equal(0.0), true, 3);
    // A mode that holds joint 1 below 0.2 rad (the cube on the upper table).
    Constraint below("below_0.2", g);
    below.add_row("q", q0, Bounds::at_most(0.2));
    const int hold = graph.add_constraint(std::move(below));
    Attachment other = placed;
    other.parent = 1;
    capped_attachments = {other};
    capped = graph.add_mode({"capped", {other}, {hold}, {}, {}});
    graph.validate();
  }

  WorldState state(double q0, double dq0, bool in_capped = false) const {
    WorldState s;
    s.q = VecX::Zero(scene.model.dof());
    s.dq = VecX::Zero(scene.model.dof());
    s.q[0] = q0;
    s.dq[0] = dq0;
    s.attachments = in_capped ? capped_attachments : start_attachments;
    return s;
  }

  const Scene& scene;
  ConstraintGraph graph;
  std::vector<Attachment> start_attachments, capped_attachments;
  int start = -1, equal = -1, at_least = -1, at_most = -1, still = -1, capped = -1;
};

const SingleRowGraph& rows() {
  static const SingleRowGraph r;
  return r;
}

struct Effective {
  double K, D;
};
Effective effective(const ControllerParameters& p) {
  const double W = p.control_weight + p.zero_velocity_weight + p.slack_weight;
  return {p.gain * p.slack_weight / W, p.damping() * (p.slack_weight + p.zero_velocity_weight) / W};
}

// e(t) of ë = −K e − D ė from (e0, 0), overdamped.
double overdamped(const Effective& c, double e0, double t) {
  const double root = std::sqrt(c.D * c.D - 4.0 * c.K);
  const double s1 = (-c.D + root) / 2.0, s2 = (-c.D - root) / 2.0;
  return e0 * (s2 * std::exp(s1 * t) - s1 * std::exp(s2 * t)) / (s2 - s1);
}

TEST(DesiredDynamics, EqualityRowConvergesOverdamped) {
  const SingleRowGraph& r = rows();
  const ControllerParameters p;
  const Effective c = effective(p);
  EXPECT_NEAR(c.D / (2.0 * std::sqrt(c.K)), 1.1, 2e-3);  // the seed's damping ratio
  const Controller controller(r.graph, ControllerSpec::mode_change("start", "equal", -1, p));
  const double e0 = 0.0 - kTarget;
  // Largest deviation from the closed form [rad] at a control rate; u is
  // held over each cycle, so it shrinks with the cycle time.
  auto deviation = [&](double rate_hz) {
    const SimulationResult result = simulate(controller, r.state(0.0, 0.0), rate_hz, 10.0, true);
    EXPECT_EQ(result.status, ControlStatus::kReached);
    EXPECT_EQ(result.mode, r.equal);
    EXPECT_EQ(result.fallbacks, 0);
    const SimulatedTrajectory& t = result.trajectory;
    double worst = 0.0;
    for (std::size_t k = 0; k < t.times.size(); ++k) {
      const double e = t.q[k][0] - kTarget;
      worst = std::max(worst, std::abs(e - overdamped(c, e0, t.times[k])));
      EXPECT_LE(e, 1e-12) << "overshoot at t = " << t.times[k];  // damping ratio > 1: no overshoot
      if (k > 0) {
        EXPECT_GE(t.q[k][0], t.q[k - 1][0] - 1e-12) << "not monotone at t = " << t.times[k];
      }
      for (int i = 1; i < 7; ++i) EXPECT_EQ(t.q[k][i], 0.0);  // the other joints stay (zero-velocity rows)
    }
    // Reached as soon as |e| <= tolerance, i.e. at the closed form's time.
    double t_closed = 0.0;
    while (std::abs(overdamped(c, e0, t_closed)) > p.tolerance) t_closed += 1e-4;
    EXPECT_NEAR(result.state.time, t_closed, 1.0 / rate_hz + 2e-3);  // within a cycle
    return worst;
  };
  const double at_1khz = deviation(1000.0);
  const double at_2khz = deviation(2000.0);
  EXPECT_LT(at_1khz, 3e-4);                   // of e0 = 0.3 rad
  EXPECT_NEAR(at_2khz / at_1khz, 0.5, 0.05);  // first order in the cycle time
  EXPECT_LT(deviation(40.0), 0.01);           // the planning rate
}

TEST(DesiredDynamics, VelocityRowDecaysWithTheDamping) {
  const SingleRowGraph& r = rows();
  const ControllerParameters p;
  const double W = p.control_weight + p.zero_velocity_weight + p.slack_weight;
  const double rate = p.damping() * (p.slack_weight + p.zero_velocity_weight) / W;  // v̇ = −D'' v
  const Controller controller(r.graph, ControllerSpec::mode_change("start", "still", -1, p));
  const double v0 = 0.5;
  const SimulationResult result = simulate(controller, r.state(-0.5, v0), 1000.0, 10.0, true);
  ASSERT_EQ(result.status, ControlStatus::kReached);
  const SimulatedTrajectory& t = result.trajectory;
  for (std::size_t k = 0; k < t.times.size(); ++k) {
    EXPECT_NEAR(t.dq[k][0], v0 * std::exp(-rate * t.times[k]), 3e-3 * v0) << t.times[k];
  }
  EXPECT_NEAR(result.state.time, std::log(v0 / p.velocity_tolerance) / rate, 2e-3);
}

TEST(DesiredDynamics, InequalitiesActOnlyWhenNeeded) {
  const SingleRowGraph& r = rows();
  // Already within q <= 0.3: reached on the first cycle, nothing moves.
  const Controller below(r.graph, ControllerSpec::mode_change("start", "at_most", -1));
  const SimulationResult held = simulate(below, r.state(0.0, 0.0), 40.0, 10.0);
  EXPECT_EQ(held.status, ControlStatus::kReached);
  EXPECT_EQ(held.cycles, 1);
  EXPECT_EQ(held.state.q[0], 0.0);
  // q >= 0.3 from 0: the equality's motion until the bound is within tolerance.
  const Controller above(r.graph, ControllerSpec::mode_change("start", "at_least", -1));
  const Controller equal(r.graph, ControllerSpec::mode_change("start", "equal", -1));
  const SimulationResult a = simulate(above, r.state(0.0, 0.0), 200.0, 10.0, true);
  const SimulationResult e = simulate(equal, r.state(0.0, 0.0), 200.0, 10.0, true);
  ASSERT_EQ(a.status, ControlStatus::kReached);
  ASSERT_EQ(a.trajectory.times.size(), e.trajectory.times.size());
  for (std::size_t k = 0; k < a.trajectory.times.size(); ++k) {
    EXPECT_NEAR(a.trajectory.q[k][0], e.trajectory.q[k][0], 1e-12);
  }
}

TEST(DesiredDynamics, HardInequalityStopsAtItsBound) {
  // Holding q <= 0.2 (a row of mode "capped") while a joint target asks for
  // 0.3: the joint approaches 0.2 from below and stays there; the target is
  // never reached, so the controller is stuck at its time-out.
  const SingleRowGraph& r = rows();
  VecX target = VecX::Zero(7);
  target[0] = kTarget;
  const Controller controller(r.graph, ControllerSpec::joint_target("capped", target));
  const SimulationResult result = simulate(controller, r.state(-0.4, 0.0, true), 200.0, 10.0, true);
  EXPECT_EQ(result.status, ControlStatus::kStuck);
  EXPECT_NEAR(result.state.time, 10.0, 1e-9);
  EXPECT_EQ(result.cycles, 2001);  // 2000 control cycles, then the time-out
  EXPECT_EQ(result.fallbacks, 0);
  double highest = -1.0;
  for (const VecX& q : result.trajectory.q) highest = std::max(highest, q[0]);
  EXPECT_LE(highest, 0.2 + 1e-9);
  EXPECT_NEAR(result.state.q[0], 0.2, 1e-3);
  // Without the holding row the same target is reached.
  const Controller free(r.graph, ControllerSpec::joint_target("start", target));
  const SimulationResult reached = simulate(free, r.state(-0.4, 0.0), 200.0, 10.0);
  EXPECT_EQ(reached.status, ControlStatus::kReached);
  EXPECT_NEAR(reached.state.q[0], kTarget, ControllerParameters{}.tolerance);
}

}  // namespace
}  // namespace foliate
