#include "core/sim/simulator.hpp"

#include "core/channels/channels.hpp"
#include "core/controller/baseline_controllers.hpp"
#include "core/controller/ptftc_controller.hpp"
#include "core/observer/pt_observer.hpp"
#include "core/sim/plant.hpp"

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
          "delta_1",   "delta_2",    "tip_x",      "tip_z"};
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

SimResult simulate(const Scenario& s) {
  s.validate();
  const double dt = s.sim.dt_s;
  const long n = std::lround(s.sim.duration_s / dt);
  const bool use_observer = s.uses_observer();

  Plant plant(s.plant_params(), s.sim.plant_substeps);
  plant.reset(s.initial_theta_rad, s.initial_theta_dot_rad_s);
  channels::ActuatorChannel actuator(s.channels, dt);
  channels::SensorChannel sensor(s.channels, dt, s.initial_theta_rad);
  observer::PtObserver obs(s.observer, s.robot);
  auto ctrl = make_controller(s);
  std::optional<safety::Supervisor> supervisor;
  if (s.controller == controller::ControllerKind::kPtftc && s.safety.enabled) supervisor.emplace(s.safety, supervisor_setup(s));
  std::vector<AlarmRecord> alarms;

  Trace trace(trace_columns());
  trace.reserve_rows(static_cast<std::size_t>(n));
  std::vector<double> row(trace.cols());

  const std::vector<double> events = s.reference.event_times();
  std::size_t next_event = 0;
  Vec2 u_obs_prev = Vec2::Zero();  // the actuator signal of step k−1 the observer is driven with
  const bool observer_applied = s.observer.input == observer::ObserverInputSource::kApplied;

  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    sensor.push_truth(t, plant.theta_rad());
    const Vec2 y = sensor.measure(t);
    if (k == 0) {
      obs.reset(t, y, (Vec4() << y, Vec2::Zero()).finished());
      ctrl->reset(t, y);
    }
    bool reference_step = false;
    while (next_event < events.size() && events[next_event] <= t + 0.5 * dt) {
      ctrl->on_event(t);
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
      o = obs.step({t, y, u_obs_prev}, k == 0 ? 0.0 : dt);
      in.xi_hat = o.xi_hat;
      in.fs_hat = o.fs_hat;
      in.fa_hat = o.fa_hat;
      in.e_y = o.e_y;
    }
    const controller::ControlOutput& c = ctrl->step(in, dt);
    if (!c.u_nm.allFinite()) diverged(k, t, "control input u");
    actuator.push_command(t, c.u_nm);

    const Vec2& th = plant.theta_rad();
    const Vec2& thd = plant.theta_dot_rad_s();
    const Vec2 f_s = sensor.fault(t), f_a = actuator.fault(t);
    const Vec2 tau = actuator.delay(t), h = sensor.delay(t);
    const Vec2 force = actuator.applied_force(t);
    const Vec3 tip = plant.model().tip_position(th);
    const Vec2 fs_true = y - th;
    const Vec2 theta_hat = use_observer ? Vec2(o.xi_hat.head<2>()) : c.theta_hat_rad;
    const Vec2 theta_dot_hat = use_observer ? Vec2(o.xi_hat.tail<2>()) : c.theta_dot_hat_rad_s;
    const Vec2 fs_hat = use_observer ? o.fs_hat : Vec2::Zero();
    const Vec2 fa_hat = use_observer ? o.fa_hat : Vec2::Zero();
    const Vec2 e = th - in.r_rad;
    const double values[] = {t,          in.r_rad(0), in.r_rad(1), th(0),      th(1),
                             thd(0),     thd(1),      y(0),        y(1),       theta_hat(0),
                             theta_hat(1), theta_dot_hat(0), theta_dot_hat(1), fs_hat(0), fs_hat(1),
                             fs_true(0), fs_true(1),  f_s(0),      f_s(1),     f_a(0),
                             f_a(1),     fa_hat(0),   fa_hat(1),   tau(0),      tau(1),      h(0),       h(1),
                             c.u_nm(0),  c.u_nm(1),   c.u_s_nm(0), c.u_s_nm(1), force(0),
                             force(1),   e(0),        e(1),        use_observer ? o.e_y.norm() : 0.0,
                             use_observer ? o.rho_o : 0.0, c.rho, c.delta(0), c.delta(1), tip(0),
                             tip(2)};
    static_assert(sizeof(values) / sizeof(values[0]) == 42);
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (!std::isfinite(values[i])) diverged(k, t, "value of trace column '" + trace.columns()[i] + "'");
      row[i] = values[i];
    }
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
      const safety::TopicHealth health[] = {{h.maxCoeff(), 0, 0}, {tau.maxCoeff(), 0, 0}, {}};
      si.topics = health;
      for (const auto& tr : supervisor->step(si, t))
        if (tr.what == safety::TransitionKind::kRaised) alarms.push_back(alarm_record(tr));
    }

    plant.advance(actuator, t, dt);
    if (!plant.theta_rad().allFinite() || !plant.theta_dot_rad_s().allFinite() ||
        plant.theta_rad().cwiseAbs().maxCoeff() > 4.0 * M_PI)
      diverged(k, t, "plant state (|θ| beyond 4π or NaN)");
    u_obs_prev = observer_applied ? actuator.delayed_saturated(t) : c.u_s_nm;
  }

  SimResult result{std::move(trace), {}};
  result.metrics = compute_metrics(s, result.trace, std::move(alarms));
  return result;
}

}  // namespace ptsurg::core::sim
