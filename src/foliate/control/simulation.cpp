#include "foliate/control/simulation.hpp"

#include <cmath>
#include <string>

#include "foliate/core/error.hpp"

namespace foliate {
namespace {

void record(SimulatedTrajectory& t, const WorldState& s, int mode) {
  t.times.push_back(s.time);
  t.q.push_back(s.q);
  t.dq.push_back(s.dq);
  t.modes.push_back(mode);
}

}  // namespace

SimulationResult simulate(const Controller& controller, ControllerData& data, const WorldState& start,
                          const SimulationOptions& options) {
  const double rate = options.rate_hz > 0.0 ? options.rate_hz : controller.parameters().simulation_rate_hz;
  if (!std::isfinite(rate) || !std::isfinite(options.timeout)) {
    throw InputError("simulate", !std::isfinite(rate) ? "rate_hz" : "timeout",
                     "must be finite, got " + std::to_string(!std::isfinite(rate) ? rate : options.timeout));
  }
  const double dt = 1.0 / rate;
  const std::vector<int>& columns = controller.graph().controllable();
  data.restart(options.timeout);

  SimulationResult out;
  out.state = start;
  WorldState& x = out.state;
  int mode = controller.mode();
  std::vector<char> driven(static_cast<std::size_t>(x.q.size()), 0);
  for (int i : columns) driven[static_cast<std::size_t>(i)] = 1;
  for (long k = 0;; ++k) {
    x.time = start.time + static_cast<double>(k) * dt;
    if (options.record) record(out.trajectory, x, mode);
    const ControlCycle& cycle = step(controller, x, data);
    if (cycle.status == ControlStatus::kReached) {
      if (controller.kind() == ControllerKind::kModeChange) {
        x.attachments = cycle.attachments;
        mode = controller.target_mode();
        if (options.record) record(out.trajectory, x, mode);
      }
      break;
    }
    if (cycle.status == ControlStatus::kStuck) break;
    // Exact integration of q̈ = u over the cycle.
    for (std::size_t j = 0; j < columns.size(); ++j) {
      const int i = columns[j];
      const double u = cycle.u[static_cast<Eigen::Index>(j)];
      x.q[i] += x.dq[i] * dt + 0.5 * u * dt * dt;
      x.dq[i] += u * dt;
    }
    for (Eigen::Index i = 0; i < x.q.size(); ++i) {
      if (!driven[static_cast<std::size_t>(i)]) x.q[i] += x.dq[i] * dt;
    }
  }
  out.status = data.cycle.status;
  out.mode = mode;
  out.cycles = data.cycles;
  out.fallbacks = data.fallbacks;
  out.failures = data.failures;
  return out;
}

SimulationResult simulate(const Controller& controller, const WorldState& start, double rate_hz,
                          double timeout, bool record_trajectory) {
  ControllerData data(controller);
  return simulate(controller, data, start, {rate_hz, timeout, record_trajectory});
}

}  // namespace foliate
