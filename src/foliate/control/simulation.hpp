#pragma once
// Fixed-rate simulation of a controller (seed 4.3.1, simulateController):
// every cycle step() gives u, and q̈ = u is integrated exactly over the
// cycle (a double integrator with u held: q += q̇ dt + ½ u dt², q̇ += u dt)
// for the controllable coordinates; the others keep their velocity. Objects
// follow their attachments (their poses are functions of q, t and the
// attachments). The run ends when the controller reaches its target (a mode
// change switches the attachments) or is stuck after its time-out; CR-EST
// uses it as its steering function, the executor runs the same step() at
// 200 Hz.
#include <vector>

#include "foliate/control/controller.hpp"

namespace foliate {

struct SimulationOptions {
  double rate_hz = 0.0;  // control rate [Hz]; <= 0: the controller's simulation_rate_hz (seed: 40 Hz)
  double timeout = 0.0;  // [s] simulated; <= 0: the controller's timeout (seed: 10 s)
  bool record = false;   // keep the sampled trajectory
};

/// The states at the start of every cycle, then the final state.
struct SimulatedTrajectory {
  std::vector<double> times;  // [s]
  std::vector<VecX> q, dq;
  std::vector<int> modes;  // graph mode index of each sample (the target mode after a switch)
};

struct SimulationResult {
  WorldState state;                              // final state (attachments switched when reached)
  ControlStatus status = ControlStatus::kStuck;  // kReached or kStuck
  int mode = -1;                                 // graph mode of the final state
  long cycles = 0;                               // control cycles (steps)
  long fallbacks = 0;                            // cycles that used the fallback QP
  long failures = 0;                             // cycles in which neither QP gave u
  SimulatedTrajectory trajectory;                // when options.record
};

/// Runs `controller` from `start` (in its mode) with the workspace `data`
/// (restarted first). Throws UsageError for a start state not in the
/// controller's mode, InputError for a non-finite rate or time-out.
SimulationResult simulate(const Controller& controller, ControllerData& data, const WorldState& start,
                          const SimulationOptions& options = {});

/// The same with a fresh workspace (rate_hz, timeout <= 0: the controller's).
SimulationResult simulate(const Controller& controller, const WorldState& start, double rate_hz,
                          double timeout, bool record = false);

}  // namespace foliate
