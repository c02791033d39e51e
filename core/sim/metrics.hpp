#pragma once
// Metrics of design.md's output contract, computed from a finished trace.

#include "core/common.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/trace.hpp"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace ptsurg::core::sim {

struct EventSettling {
  double t_s = 0.0;               ///< reference-step time
  double settling_time_s = 0.0;   ///< max over joints; the window length if never settled
  bool settled = false;           ///< all joints stayed inside the band before the next event
  double overshoot_rad = 0.0;     ///< max over joints of the excursion past the new reference, in the step's direction
};

struct FaultRecord {
  std::string kind;                 ///< "actuator" | "sensor" | "input_delay" | "output_delay" | "disturbance"
  double onset_s = 0.0;
  double recovery_time_s = 0.0;     ///< NaN if never back in the band before the next event/end
  /// Onset → first alarm of the matching kind raised on every affected channel at or
  /// after the onset (the latest of them); NaN if some channel raised none.
  /// actuator, disturbance → actuator_fault on the joints the fault acts on;
  /// sensor → sensor_fault on its joints; input_delay → delay_bound_exceeded on
  /// ActuatorCommand; output_delay → delay_bound_exceeded on JointMeasurement.
  double detection_latency_s = 0.0;
  double peak_error_rad = 0.0;      ///< max |θ − r| between onset and recovery
};

struct PrescribedTimeRecord {
  double t0_s = 0.0;
  std::string kind;       ///< "start" | "reference_step" | "fault_onset"
  double tp_s = 0.0;
  double error_at_tp = 0.0;  ///< ‖e_y‖ of the observer at t0 + T_p (rad): the residual
  double tracking_error_at_tp = 0.0;  ///< ‖θ − r‖ at t0 + T_p, true (rad)
  double tracking_error_estimated_at_tp = 0.0;  ///< ‖θ̂ − r‖ at t0 + T_p, what the loop sees (rad)
  double theta_error_at_tp = 0.0;      ///< ‖θ̂ − θ‖ at t0 + T_p, true estimation error (rad)
  double theta_dot_error_at_tp = 0.0;  ///< ‖θ̂̇ − θ̇‖ at t0 + T_p (rad/s)
  double fs_error_at_tp = 0.0;         ///< ‖ξ̂_fs − ξ_fs‖ at t0 + T_p (ξ_fs = y − θ, rad)
  double bound_rad = 0.0;              ///< metrics.pt_error_bound_rad
  /// The window's own error within the bound: θ estimation for "start", true tracking
  /// for "reference_step".
  bool within_bound = false;
};

/// One alarm raised by the safety supervisor (a new episode: cleared/latched → active).
struct AlarmRecord {
  double t_s = 0.0;         ///< raise time
  double onset_s = 0.0;     ///< the detector's estimate of the condition's onset
  std::uint32_t id = 0;     ///< stable alarm id (core/safety/alarm.hpp)
  std::string code;         ///< "sensor_fault", "actuator_fault", …
  std::string channel;      ///< "theta_1", "tracking_error", "ActuatorCommand", …
  std::string priority;     ///< "high" | "medium" | "low"
  std::string kind;         ///< "control" | "technical"
  std::string message;
};

/// One stretch of steps the plant spent in one hold mode (trace column plant_mode).
struct HoldRecord {
  double t_s = 0.0;          ///< first step in the mode
  std::string mode;          ///< "hold_supervisor" or "hold_command_deadline"
  double end_s = std::numeric_limits<double>::quiet_NaN();  ///< first step out of it; NaN: held to the end
};

struct Metrics {
  std::string scenario;
  std::string controller;
  double dt_s = 0.0, duration_s = 0.0;
  long steps = 0;
  /// The state left the physical range (metrics.physical_theta_max_rad,
  /// physical_theta_dot_max_rad_s) or the loop went non-finite. A diverged run's
  /// settling, tracking and effort figures are NaN (null in JSON): they are not
  /// averaged with those of a run that stayed in range.
  bool diverged = false;
  double diverged_at_s = 0.0;       ///< first step out of range (NaN if not diverged)
  std::string diverged_reason;      ///< which quantity left which bound
  Vec2 theta_dot_max_abs_rad_s = Vec2::Zero();  ///< max |θ̇_j| over the run (true state)
  double settling_max_s = 0.0, settling_mean_s = 0.0;
  std::vector<EventSettling> settling_per_event;
  Vec2 tracking_rms_rad = Vec2::Zero();
  Vec2 tracking_max_abs_after_transient_rad = Vec2::Zero();
  Vec2 effort_rms = Vec2::Zero();   ///< of u_s (N·m)
  double integral_u2 = 0.0;         ///< ∫ ‖u_s‖² dt
  double observer_state_rms_error = 0.0;  ///< RMS of ‖ξ̂ − ξ‖ (NaN for controllers without observer)
  Vec2 sensor_fault_rms_error = Vec2::Zero();  ///< RMS of ξ̂_fs − ξ_fs per joint
  std::vector<FaultRecord> faults;
  std::vector<PrescribedTimeRecord> prescribed_time;
  std::vector<AlarmRecord> alarms;  ///< in raise order (empty without a supervisor)
  std::vector<HoldRecord> holds;    ///< the plant's safe holds (hold_records of the trace)
  double wall_s = 0.0, us_per_step = 0.0;  ///< filled in by the caller (core reads no clock)
};

/// `alarms` are the supervisor's raised alarms of the run (they give the faults'
/// detection latencies); empty leaves every detection_latency_s NaN.
Metrics compute_metrics(const Scenario& scenario, const Trace& trace,
                        std::vector<AlarmRecord> alarms = {});

/// The metrics of a run that stopped early (SimulationDiverged): diverged, every
/// figure NaN, `reason` the simulator's diagnostic.
Metrics diverged_metrics(const Scenario& scenario, std::string reason);

}  // namespace ptsurg::core::sim
