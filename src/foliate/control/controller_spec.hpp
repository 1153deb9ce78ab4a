#pragma once
// A controller as a value (seed ch. 4.2): what it steers to and with which
// parameters, by the names of the dynamic constraint graph's modes, so that
// a plan can store it and an executor rebuild it against the same graph
// (controller.hpp). Two kinds:
//   mode change   σ → σ': the current mode's constraints hard, the target
//                 mode's entering constraints soft (seed eq. 4.5, 4.6);
//   joint target  within σ: drive the controllable coordinates to q'
//                 (seed 4.2.2), the mode's constraints hard.
// JSON (docs/controllers.md):
//   {"kind": "mode_change", "mode": "cube@lower_table/bottom",
//    "target_mode": "cube@hand/top", "alternative": 2, "parameters": {...}}
//   {"kind": "joint_target", "mode": "...", "target": [q'_0, ...], "parameters": {...}}
#include <nlohmann/json.hpp>
#include <string>

#include "foliate/core/types.hpp"

namespace foliate {

enum class ControllerKind { kModeChange, kJointTarget };

/// "mode_change", "joint_target": the names of the JSON format.
const char* to_string(ControllerKind kind);

/// The parameters of seed 4.3.3, its values the defaults. Every constraint
/// row shares one gain and damping (the rows are unit-free: m, rad,
/// quaternion components, s).
struct ControllerParameters {
  double gain = 20.0;                  // K of g̈ = −K g − D ġ [1/s²], > 0
  double damping_ratio = 1.1;          // ζ, D = 2 ζ √K [1/s]; velocity rows v̇ = −D v; > 0
  double control_weight = 1e-3;        // H entry of every control u (joint acceleration), > 0
  double zero_velocity_weight = 1e-3;  // weight of the soft rows q̈_i = −D q̇_i per controllable axis, >= 0
  double slack_weight = 1.0;           // H entry of the slack of every target row, > 0
  /// H entry of the slack each current-mode row gets in the fallback QP, the
  /// one solved when the QP with those rows hard is infeasible (seed 4.2.3:
  /// "relax the constraints of the current mode with high weights"), > 0.
  double fallback_weight = 1e4;
  double tolerance = 1e-3;  // position rows [row unit] and joint targets [rad | m]: reached within, > 0
  double velocity_tolerance = 1e-2;  // velocity rows [row unit / s] and |q̇| at a joint target, > 0
  double timeout = 10.0;             // [s] of simulated time after which the controller is stuck, > 0
  double rate_hz = 200.0;            // control rate in execution [Hz], > 0
  double simulation_rate_hz = 40.0;  // control rate when simulated for planning [Hz], > 0

  /// D = 2 ζ √K.
  double damping() const;
};

/// Throws InputError(source, "parameters.FIELD", reason) for a parameter
/// outside its range (NaN and infinities included).
void check_parameters(const ControllerParameters& parameters, const std::string& source);

struct ControllerSpec {
  ControllerKind kind = ControllerKind::kModeChange;
  std::string mode;         // σ: the mode the controller runs in (graph mode name)
  std::string target_mode;  // σ' (mode change only): a neighbour of σ
  /// Mode change into a mode with alternatives (a grasp at one of several
  /// discrete angles): which one, 0-based; -1 for a mode without.
  int alternative = -1;
  VecX target;  // joint target only: q' of the graph's controllable coordinates, in their order
  ControllerParameters parameters;

  static ControllerSpec mode_change(std::string mode, std::string target_mode, int alternative = -1,
                                    const ControllerParameters& parameters = {});
  static ControllerSpec joint_target(std::string mode, VecX target,
                                     const ControllerParameters& parameters = {});
};

/// Every field, parameters included (all of them, so a stored spec does not
/// change meaning when a default does).
nlohmann::json controller_spec_to_json(const ControllerSpec& spec);
/// Reads a spec; missing parameters take their defaults, unknown keys are
/// errors. Throws InputError(source, "PATH.FIELD", reason) for a bad field,
/// PATH being `path` (e.g. "controllers[2]", empty at the top level).
/// Names are not resolved here: Controller's constructor checks them
/// against a graph.
ControllerSpec controller_spec_from_json(const nlohmann::json& json, const std::string& source,
                                         const std::string& path = "");

}  // namespace foliate
