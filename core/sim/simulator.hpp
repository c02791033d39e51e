#pragma once
// Single-process closed loop: the plant (RK4, substeps), the actuator and sensor
// channels, the observer and one controller, all at the control period dt.
//
// Per control step k (t_k = k·dt):
//   1. y_k = θ(t_k − h(t_k)) + f_s(t_k)                      (sensor channel)
//   2. ξ̂_k = observer.step(y_k, u_s,k−1 or u_τ(t_k−1))         (ptftc only; observer.input)
//   3. u_k = controller.step(r(t_k), ξ̂_k or y_k)
//   4. the plant stage (core/loop/plant_stage.hpp) takes u_k — or, for a command
//      lost by sim.command_loss_s or while held, the plant guard's fallback — into
//      the actuator channel and integrates over [t_k, t_k + dt] with
//      F(t) = sat(u(t − τ(t))) + f_a(t) + ω(t)
//   5. record row k (TraceRowBuilder, the rule the recorder of `ptsurg run` uses)
//   6. the supervisor stage (ptftc only, safety.enabled) watches ξ̂_k, u_k, r_k, the
//      delays h(t_k), τ(t_k) and the lost commands (deadline misses of
//      ActuatorCommand); its raised alarms go to Metrics::alarms, and its HOLD
//      (safety interlock) reaches the plant stage at the start of step k + 1.
// A non-finite value anywhere stops the run with SimulationDiverged.

#include "core/controller/controller.hpp"
#include "core/loop/plant_stage.hpp"
#include "core/safety/supervisor.hpp"
#include "core/sim/metrics.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/trace.hpp"

#include <memory>
#include <stdexcept>

namespace ptsurg::core::sim {

class SimulationDiverged : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SimResult {
  Trace trace;
  Metrics metrics;
};

/// The controller scenario.controller names, built from the scenario's nominal model.
/// The metrics' record of one alarm transition (the same in `ptsurg sim` and `ptsurg run`).
AlarmRecord alarm_record(const safety::AlarmTransition& transition);

std::unique_ptr<controller::Controller> make_controller(const Scenario& scenario);

/// What the supervisor watches in this scenario: T_p of observer and controller, the
/// nominal output delay h, and the timed topics JointMeasurement (d_max = max h),
/// ActuatorCommand (d_max = max τ) and StateEstimate (untimed); no services.
safety::SupervisorSetup supervisor_setup(const Scenario& scenario);

/// The plant stage of the scenario: its true plant, channels and initial state; the
/// plant guard's hold law on the nominal model, and the loop clock's command
/// deadline of half a period (a step without its command holds the plant).
loop::PlantStageConfig plant_stage_config(const Scenario& scenario);

/// The plant's holds from a trace's plant_mode column, in time order (the same in
/// `ptsurg sim` and `ptsurg run`).
std::vector<HoldRecord> hold_records(const Trace& trace);

/// Runs the scenario with scenario.controller. Throws SimulationDiverged.
SimResult simulate(const Scenario& scenario);

/// The trace's column names, in order:
///   t_s, r_1, r_2, theta_1, theta_2, theta_dot_1, theta_dot_2, y_1, y_2,
///   theta_hat_1, theta_hat_2, theta_dot_hat_1, theta_dot_hat_2, fs_hat_1, fs_hat_2,
///   fs_true_1, fs_true_2 (ξ_fs = y − θ), f_s_1, f_s_2, f_a_1, f_a_2,
///   fa_hat_1, fa_hat_2 (estimated actuator fault), tau_1, tau_2,
///   h_1, h_2, u_1, u_2, u_s_1, u_s_2, force_1, force_2 (applied generalised force),
///   e_1, e_2 (θ − r), e_y_norm, rho_o, rho_c, delta_1, delta_2, tip_x, tip_z,
///   plant_mode (the JointMeasurement's: 0 run, 1 held by the supervisor, 2 held on
///   the command deadline), command_held (1: the step applied not the controller's
///   command but the last valid or the hold command), dnn_out_norm (‖φ̂‖ as applied),
///   dnn_weight_norm (the DNN weights' Frobenius norm).
/// Baselines have no observer: their theta_hat is the measurement, their
/// theta_dot_hat the filtered difference, fs_hat, fa_hat, e_y_norm, rho_o are 0.
std::vector<std::string> trace_columns();

}  // namespace ptsurg::core::sim
