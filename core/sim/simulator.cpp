#include "core/sim/simulator.hpp"

#include "core/controller/baseline_controllers.hpp"
#include "core/controller/ptftc_controller.hpp"
#include "core/loop/plant_stage.hpp"
#include "core/loop/supervisor_stage.hpp"
#include "core/observer/pt_observer.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

namespace ptsurg::core::sim {

std::vector<std::string> trace_columns() {
  return {"t_s",       "r_1",        "r_2",        "theta_1",    "theta_2",   "theta_dot_1",
          "theta_dot_2", "y_1",      "y_2",        "theta_hat_1", "theta_hat_2", "theta_dot_hat_1",
          "theta_dot_hat_2", "fs_hat_1", "fs_hat_2", "fs_true_1", "fs_true_2", "f_s_1",
          "f_s_2",     "f_a_1",      "f_a_2",      "fa_hat_1",   "fa_hat_2",      "tau_1",      "tau_2",     "h_1",
          "h_2",       "u_1",        "u_2",        "u_s_1",      "u_s_2",     "force_1",
          "force_2",   "e_1",        "e_2",        "e_y_norm",   "rho_o",     "rho_c",
          "delta_1",   "delta_2",    "tip_x",      "tip_z",     "plant_mode", "command_held",
          "dnn_out_norm", "dnn_weight_norm"};
}

std::unique_ptr<controller::Controller> make_controller(const Scenario& s) {
  switch (s.controller) {
    case controller::ControllerKind::kPtftc:
      return std::make_unique<controller::PtftcController>(s.ptftc, s.robot, s.channels.u_max_nm);
    case controller::ControllerKind::kSmc:
      return std::make_unique<controller::SmcController>(s.smc, s.robot, s.channels.u_max_nm);
    case controller::ControllerKind::kPid:
      return std::make_unique<controller::PidController>(s.pid, s.robot, s.channels.u_max_nm);
  }
  throw std::logic_error("unknown controller kind");
}

safety::SupervisorSetup supervisor_setup(const Scenario& s) {
  safety::SupervisorSetup setup;
  setup.observer_tp_s = s.observer.timebase.tp_s;
  setup.controller_tp_s = s.ptftc.timebase.tp_s;
  for (int j = 0; j < 2; ++j)
    setup.output_delay_nominal_s(j) = s.channels.output_delay_s[static_cast<std::size_t>(j)].offset;
  setup.topics = {{"JointMeasurement", s.channels.max_output_delay_s()},
                  {"ActuatorCommand", s.channels.max_input_delay_s()},
                  {"StateEstimate", std::numeric_limits<double>::infinity()}};
  return setup;
}

AlarmRecord alarm_record(const safety::AlarmTransition& tr) {
  const safety::Alarm& a = tr.alarm;
  return {tr.t_s,
          a.onset_s,
          a.id,
          std::string(safety::to_string(a.code)),
          std::string(a.channel.view()),
          std::string(safety::to_string(a.priority)),
          std::string(safety::to_string(a.kind)),
          std::string(a.message.view())};
}

namespace {

[[noreturn]] void diverged(long k, double t, const std::string& what) {
  std::ostringstream os;
  os << "non-finite " << what << " at step " << k << " (t = " << t
     << " s); the loop is unstable for this scenario — reduce gains or delays";
  throw SimulationDiverged(os.str());
}

}  // namespace

std::vector<HoldRecord> hold_records(const Trace& trace) {
  std::vector<HoldRecord> holds;
  const std::size_t mode_col = trace.column("plant_mode"), t_col = trace.column("t_s");
  double mode = 0.0;
  for (std::size_t r = 0; r < trace.rows(); ++r) {
    const double m = trace.at(r, mode_col);
    if (m == mode) continue;
    const double t = trace.at(r, t_col);
    if (!holds.empty() && std::isnan(holds.back().end_s)) holds.back().end_s = t;
    if (m != 0.0)
      holds.push_back({t, std::string(loop::to_string(static_cast<loop::PlantMode>(static_cast<int>(m)))),
                       std::numeric_limits<double>::quiet_NaN()});
    mode = m;
  }
  return holds;
}

loop::PlantStageConfig plant_stage_config(const Scenario& s) {
  loop::PlantStageConfig c;
  c.plant = s.plant_params();
  c.substeps = s.sim.plant_substeps;
  c.channels = s.channels;
  c.dt_s = s.sim.dt_s;
  c.theta0_rad = s.initial_theta_rad;
  c.theta_dot0_rad_s = s.initial_theta_dot_rad_s;
  c.guard.nominal = s.robot;
  c.guard.u_max_nm = s.channels.u_max_nm;
  // The loop clock's deadline: a step without its command is past it (the rule of a
  // lockstep plant, which waits for the command of each step).
  c.guard.command_deadline_s = 0.5 * s.sim.dt_s;
  return c;
}

SimResult simulate(const Scenario& s) {
  s.validate();
  const double dt = s.sim.dt_s;
  const long n = std::lround(s.sim.duration_s / dt);
  const bool use_observer = s.uses_observer();

  loop::PlantStage plant(plant_stage_config(s));
  observer::PtObserver obs(s.observer, s.robot);
  auto ctrl = make_controller(s);
  std::optional<loop::SupervisorStage> supervisor;
  if (s.controller == controller::ControllerKind::kPtftc && s.safety.enabled) supervisor.emplace(s.safety, supervisor_setup(s));
  std::vector<AlarmRecord> alarms;

  Trace trace(trace_columns());
  trace.reserve_rows(static_cast<std::size_t>(n));
  const TraceRowBuilder row_builder(trace.columns());
  std::vector<double> row(trace.cols());
  TraceSample sample;

  const std::vector<double> events = s.reference.event_times();
  std::size_t next_event = 0;
  const bool observer_applied = s.observer.input == observer::ObserverInputSource::kApplied;
  loop::SafetyAction safety = loop::SafetyAction::kNone;  // the supervisor's action, taken at the next step
  std::uint64_t commands_lost = 0;  // deadline misses of the plant's ActuatorCommand reader

  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const loop::PlantStage::Measurement& m = plant.measure(t, safety);
    safety = loop::SafetyAction::kNone;
    const Vec2 y = m.y_rad;
    if (k == 0) {
      obs.reset(t, y);  // observer.initial_estimate
      ctrl->reset(t, y);
    }
    bool reference_step = false;
    while (next_event < events.size() && events[next_event] <= t + 0.5 * dt) {
      ctrl->on_event(t);
      if (s.observer.restart_at_reference_steps && k > 0) obs.restart_timebase(t);
      ++next_event;
      reference_step = true;
    }

    controller::ControlInput in;
    in.t_s = t;
    in.r_rad = s.reference.value(t);
    in.r_dot_rad_s = s.reference.velocity(t);
    in.r_ddot_rad_s2 = s.reference.acceleration(t);
    in.y_rad = y;
    observer::ObserverOutput o;
    if (use_observer) {
      // The observer's input of step k − 1, as the plant reports it with measurement k.
      const Vec2 u_obs_prev = observer_applied ? m.u_applied_nm : m.u_s_nm;
      o = obs.step({t, y, u_obs_prev}, k == 0 ? 0.0 : dt);
      in.xi_hat = o.xi_hat;
      in.fs_hat = o.fs_hat;
      in.fa_hat = o.fa_hat;
      in.e_y = o.e_y;
    }
    const controller::ControlOutput& c = ctrl->step(in, dt);
    if (!c.u_nm.allFinite()) diverged(k, t, "control input u");

    sample.t_s = t;
    sample.y_rad = y;
    sample.plant_mode = static_cast<int>(m.mode);
    sample.observer_active = use_observer;
    sample.xi_hat = o.xi_hat;
    sample.fs_hat_rad = o.fs_hat;
    sample.fa_hat_nm = o.fa_hat;
    sample.e_y_rad = o.e_y;
    sample.rho_o = o.rho_o;
    sample.r_rad = in.r_rad;
    sample.u_nm = c.u_nm;
    sample.u_s_nm = c.u_s_nm;
    sample.theta_hat_rad = c.theta_hat_rad;
    sample.theta_dot_hat_rad_s = c.theta_dot_hat_rad_s;
    sample.delta = c.delta;
    sample.rho = c.rho;
    sample.dnn_output_norm = c.dnn_output_norm;
    sample.dnn_weight_norm = c.dnn_weight_norm;

    const bool lost = s.sim.command_lost(t);
    if (lost) ++commands_lost;
    const loop::PlantStage::Command command{c.u_nm, c.u_s_nm};
    // Integrates over [t, t + dt]: the truth of step k is taken before.
    const loop::PlantStage::Truth& g = plant.step(lost ? nullptr : &command, dt);
    sample.theta_rad = g.theta_rad;
    sample.theta_dot_rad_s = g.theta_dot_rad_s;
    sample.f_s_rad = g.f_s_rad;
    sample.f_a_nm = g.f_a_nm;
    sample.tau_s = g.tau_s;
    sample.h_s = g.h_s;
    sample.force_nm = g.force_nm;
    sample.tip_m = g.tip_m;
    sample.command_held = g.command_held;
    row_builder.fill(sample, row);
    for (std::size_t i = 0; i < row.size(); ++i)
      if (!std::isfinite(row[i])) diverged(k, t, "value of trace column '" + trace.columns()[i] + "'");
    trace.append(row.begin(), row.end());

    if (supervisor) {
      safety::SupervisorInput si;
      si.has_estimate = true;
      si.xi_hat = o.xi_hat;
      si.fs_hat = o.fs_hat;
      si.fa_hat = o.fa_hat;
      si.e_y = o.e_y;
      si.has_reference = true;
      si.r_rad = in.r_rad;
      si.has_command = true;
      si.u_nm = c.u_nm;
      si.saturated = c.saturated;
      si.reference_step = reference_step;
      si.timebase_restart = k == 0;
      const safety::TopicHealth health[] = {{g.h_s.maxCoeff(), 0, 0}, {g.tau_s.maxCoeff(), commands_lost, 0}, {}};
      si.topics = health;
      const loop::SupervisorStage::Output out = supervisor->step(si, t);
      for (const auto& tr : out.transitions)
        if (tr.what == safety::TransitionKind::kRaised) alarms.push_back(alarm_record(tr));
      safety = out.action;
    }

    if (plant.diverged()) diverged(k, t, "plant state (|θ| beyond 4π or NaN)");
  }

  SimResult result{std::move(trace), {}};
  result.metrics = compute_metrics(s, result.trace, std::move(alarms));
  result.metrics.holds = hold_records(result.trace);
  return result;
}

}  // namespace ptsurg::core::sim
