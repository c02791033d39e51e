#include "core/sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace ptsurg::core::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Columns {
  const Trace& tr;
  std::size_t t, r[2], th[2], thd[2], thh[2], thdh[2], fsh[2], fst[2], us[2], ey, e[2];
  explicit Columns(const Trace& trace) : tr(trace) {
    t = tr.column("t_s");
    ey = tr.column("e_y_norm");
    for (int i = 0; i < 2; ++i) {
      const std::string j = "_" + std::to_string(i + 1);
      r[i] = tr.column("r" + j);
      th[i] = tr.column("theta" + j);
      thd[i] = tr.column("theta_dot" + j);
      thh[i] = tr.column("theta_hat" + j);
      thdh[i] = tr.column("theta_dot_hat" + j);
      fsh[i] = tr.column("fs_hat" + j);
      fst[i] = tr.column("fs_true" + j);
      us[i] = tr.column("u_s" + j);
      e[i] = tr.column("e" + j);
    }
  }
  double at(std::size_t row, std::size_t col) const { return tr.at(row, col); }
};

// First row with t ≥ t_s (rows are uniformly spaced from t = 0).
std::size_t row_at(const Trace& tr, double t_s, double dt) {
  const auto r = static_cast<long>(std::ceil(t_s / dt - 1e-9));
  return static_cast<std::size_t>(std::clamp<long>(r, 0, static_cast<long>(tr.rows())));
}

// First raise of `code` on `channel` at or after t0, minus t0; NaN if none.
double first_alarm_after(const std::vector<AlarmRecord>& alarms, const std::string& code,
                         const std::string& channel, double t0) {
  for (const auto& a : alarms)
    if (a.code == code && a.channel == channel && a.t_s >= t0) return a.t_s - t0;
  return kNaN;
}

/// Detection latency of the fault of `kind` starting at t0 (see FaultRecord).
double detection_latency(const std::vector<AlarmRecord>& alarms,
                         const std::string& kind, const channels::Profile2& p, double t0) {
  if (kind == "input_delay" || kind == "output_delay")
    return first_alarm_after(alarms, "delay_bound_exceeded",
                             kind == "input_delay" ? "ActuatorCommand" : "JointMeasurement", t0);
  const std::string code = kind == "sensor" ? "sensor_fault" : "actuator_fault";
  double worst = kNaN;
  for (std::size_t j = 0; j < p.size(); ++j) {
    if (p[j].is_zero() || p[j].onset_s != t0) continue;
    const double l = first_alarm_after(alarms, code, "theta_" + std::to_string(j + 1), t0);
    if (std::isnan(l)) return kNaN;
    worst = std::isnan(worst) ? l : std::max(worst, l);
  }
  return worst;
}

/// Every figure a diverged run must not contribute: NaN.
void blank_figures(Metrics& m) {
  m.settling_max_s = m.settling_mean_s = kNaN;
  m.settling_per_event.clear();
  m.tracking_rms_rad.setConstant(kNaN);
  m.tracking_max_abs_after_transient_rad.setConstant(kNaN);
  m.effort_rms.setConstant(kNaN);
  m.integral_u2 = kNaN;
  m.observer_state_rms_error = kNaN;
  m.sensor_fault_rms_error.setConstant(kNaN);
  m.faults.clear();
  m.prescribed_time.clear();
}

}  // namespace

Metrics diverged_metrics(const Scenario& s, std::string reason) {
  Metrics m;
  m.scenario = s.name;
  m.controller = controller::to_string(s.controller);
  m.dt_s = s.sim.dt_s;
  m.duration_s = s.sim.duration_s;
  m.diverged = true;
  m.diverged_at_s = kNaN;
  m.diverged_reason = std::move(reason);
  m.theta_dot_max_abs_rad_s.setConstant(kNaN);
  blank_figures(m);
  return m;
}

Metrics compute_metrics(const Scenario& s, const Trace& trace, std::vector<AlarmRecord> alarms) {
  Metrics m;
  m.alarms = std::move(alarms);
  m.scenario = s.name;
  m.controller = controller::to_string(s.controller);
  m.dt_s = s.sim.dt_s;
  m.duration_s = s.sim.duration_s;
  m.steps = static_cast<long>(trace.rows());
  if (trace.rows() == 0) return m;
  const Columns c(trace);
  const double dt = s.sim.dt_s;
  const std::size_t rows = trace.rows();

  // Physical range first: a diverged run gets no settling, tracking or effort figures.
  m.diverged_at_s = kNaN;
  for (std::size_t r = 0; r < rows && !m.diverged; ++r)
    for (int j = 0; j < 2; ++j) {
      const double th = c.at(r, c.th[j]), thd = c.at(r, c.thd[j]);
      m.theta_dot_max_abs_rad_s(j) = std::max(m.theta_dot_max_abs_rad_s(j), std::abs(thd));
      const bool theta_out = !(std::abs(th) <= s.metrics.physical_theta_max_rad);
      const bool rate_out = !(std::abs(thd) <= s.metrics.physical_theta_dot_max_rad_s);
      if (!theta_out && !rate_out) continue;
      m.diverged = true;
      m.diverged_at_s = c.at(r, c.t);
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s_%d = %.6g %s at t = %.6g s (metrics.%s = %.6g)",
                    theta_out ? "theta" : "theta_dot", j + 1, theta_out ? th : thd,
                    theta_out ? "rad" : "rad/s", m.diverged_at_s,
                    theta_out ? "physical_theta_max_rad" : "physical_theta_dot_max_rad_s",
                    theta_out ? s.metrics.physical_theta_max_rad
                              : s.metrics.physical_theta_dot_max_rad_s);
      m.diverged_reason = buf;
      break;
    }
  if (m.diverged) {
    blank_figures(m);
    return m;
  }
  const bool has_observer = s.uses_observer();

  // Event boundaries: reference steps after t = 0, and fault onsets. A window
  // (settling, recovery) ends at the next event of either kind.
  const std::vector<double> events = s.reference.event_times();
  std::vector<double> boundaries = events;
  for (const channels::Profile2* p : {&s.channels.actuator_fault_nm, &s.channels.sensor_fault_rad,
                                      &s.channels.disturbance_nm, &s.channels.input_delay_s,
                                      &s.channels.output_delay_s})
    for (const auto& q : *p)
      if (!q.is_zero() && q.onset_s > 0.0) boundaries.push_back(q.onset_s);
  std::sort(boundaries.begin(), boundaries.end());
  auto next_event_after = [&](double t) {
    for (double e : boundaries)
      if (e > t + 0.5 * dt) return e;
    return s.sim.duration_s;
  };

  // Settling time after each reference step: the band is a fraction of the step
  // size per joint, never below the floor; settled = inside the band at the end of
  // the segment and from the settling instant on.
  double sum = 0.0;
  for (double te : events) {
    const double t_end = next_event_after(te);
    const std::size_t r0 = row_at(trace, te, dt), r1 = row_at(trace, t_end, dt);
    EventSettling ev;
    ev.t_s = te;
    ev.settled = true;
    double worst = 0.0;
    for (int j = 0; j < 2; ++j) {
      const double before = s.reference.step_value(te - 0.5 * dt)(j);  // targets: a shaped
      const double after = s.reference.step_value(te)(j);               // move starts at te
      const double band = std::max(s.metrics.settling_fraction * std::abs(after - before),
                                   s.metrics.settling_floor_rad);
      std::size_t last_out = r0;
      bool any_out = false;
      const double direction = after >= before ? 1.0 : -1.0;
      for (std::size_t r = r0; r < r1; ++r) {
        const double e = c.at(r, c.e[j]);
        if (std::abs(e) > band) {
          last_out = r;
          any_out = true;
        }
        ev.overshoot_rad = std::max(ev.overshoot_rad, direction * e);
      }
      double ts = any_out ? (static_cast<double>(last_out - r0) + 1.0) * dt : 0.0;
      if (any_out && last_out + 1 >= r1) {
        ev.settled = false;
        ts = t_end - te;
      }
      worst = std::max(worst, ts);
    }
    ev.settling_time_s = worst;
    m.settling_max_s = std::max(m.settling_max_s, worst);
    sum += worst;
    m.settling_per_event.push_back(ev);
  }
  m.settling_mean_s = events.empty() ? 0.0 : sum / static_cast<double>(events.size());

  // Tracking, effort, observer errors.
  std::vector<double> transient_starts = events;
  transient_starts.insert(transient_starts.begin(), 0.0);
  auto in_transient = [&](double t) {
    for (double te : transient_starts)
      if (t >= te && t < te + s.metrics.transient_s) return true;
    return false;
  };
  const double obs_start = s.observer.timebase.tp_s;  // the start-up window is excluded
  double se[2] = {0, 0}, su[2] = {0, 0}, sfs[2] = {0, 0}, sx = 0.0;
  std::size_t n_obs = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    const double t = c.at(r, c.t);
    double xi2 = 0.0;
    for (int j = 0; j < 2; ++j) {
      const double e = c.at(r, c.e[j]);
      se[j] += e * e;
      if (!in_transient(t))
        m.tracking_max_abs_after_transient_rad(j) =
            std::max(m.tracking_max_abs_after_transient_rad(j), std::abs(e));
      const double u = c.at(r, c.us[j]);
      su[j] += u * u;
      m.integral_u2 += u * u * dt;
      if (t >= obs_start) {
        const double dfs = c.at(r, c.fsh[j]) - c.at(r, c.fst[j]);
        sfs[j] += dfs * dfs;
        const double d1 = c.at(r, c.thh[j]) - c.at(r, c.th[j]);
        const double d2 = c.at(r, c.thdh[j]) - c.at(r, c.thd[j]);
        xi2 += d1 * d1 + d2 * d2;
      }
    }
    if (t >= obs_start) {
      sx += xi2;
      ++n_obs;
    }
  }
  const auto nr = static_cast<double>(rows);
  for (int j = 0; j < 2; ++j) {
    m.tracking_rms_rad(j) = std::sqrt(se[j] / nr);
    m.effort_rms(j) = std::sqrt(su[j] / nr);
    m.sensor_fault_rms_error(j) = has_observer && n_obs ? std::sqrt(sfs[j] / static_cast<double>(n_obs)) : kNaN;
  }
  m.observer_state_rms_error = has_observer && n_obs ? std::sqrt(sx / static_cast<double>(n_obs)) : kNaN;

  // Faults: one record per (kind, onset). Recovery = back inside the band for good
  // before the next reference step (or the end).
  auto add_fault = [&](const std::string& kind, const channels::Profile2& p) {
    std::vector<double> onsets;
    for (const auto& q : p)
      if (!q.is_zero() && q.onset_s > 0.0 && q.onset_s < s.sim.duration_s &&
          std::find(onsets.begin(), onsets.end(), q.onset_s) == onsets.end())
        onsets.push_back(q.onset_s);
    for (double t0 : onsets) {
      FaultRecord f;
      f.kind = kind;
      f.onset_s = t0;
      f.detection_latency_s = detection_latency(m.alarms, kind, p, t0);
      const double t_end = next_event_after(t0);
      const std::size_t r0 = row_at(trace, t0, dt), r1 = row_at(trace, t_end, dt);
      std::size_t last_out = r0;
      bool any_out = false;
      for (std::size_t r = r0; r < r1; ++r) {
        const double e = std::max(std::abs(c.at(r, c.e[0])), std::abs(c.at(r, c.e[1])));
        f.peak_error_rad = std::max(f.peak_error_rad, e);
        if (e > s.metrics.recovery_band_rad) {
          last_out = r;
          any_out = true;
        }
      }
      f.recovery_time_s = !any_out ? 0.0
                          : last_out + 1 >= r1 ? kNaN
                                               : (static_cast<double>(last_out - r0) + 1.0) * dt;
      m.faults.push_back(f);
    }
  };
  add_fault("actuator", s.channels.actuator_fault_nm);
  add_fault("sensor", s.channels.sensor_fault_rad);
  add_fault("disturbance", s.channels.disturbance_nm);
  add_fault("input_delay", s.channels.input_delay_s);
  add_fault("output_delay", s.channels.output_delay_s);

  // Prescribed-time checks: the observer's start-up window and every reference step.
  auto pt_record = [&](double t0, const std::string& kind, double tp) {
    PrescribedTimeRecord p;
    p.t0_s = t0;
    p.kind = kind;
    p.tp_s = tp;
    const std::size_t r = std::min(row_at(trace, t0 + tp, dt), rows - 1);
    p.error_at_tp = c.at(r, c.ey);
    p.tracking_error_at_tp = std::hypot(c.at(r, c.e[0]), c.at(r, c.e[1]));
    auto norm2 = [&](const std::size_t (&a)[2], const std::size_t (&b)[2]) {
      return std::hypot(c.at(r, a[0]) - c.at(r, b[0]), c.at(r, a[1]) - c.at(r, b[1]));
    };
    p.tracking_error_estimated_at_tp = norm2(c.thh, c.r);
    p.theta_error_at_tp = norm2(c.thh, c.th);
    p.theta_dot_error_at_tp = norm2(c.thdh, c.thd);
    p.fs_error_at_tp = norm2(c.fsh, c.fst);
    p.bound_rad = s.metrics.pt_error_bound_rad;
    p.within_bound = (kind == "start" ? p.theta_error_at_tp : p.tracking_error_at_tp) <= p.bound_rad;
    m.prescribed_time.push_back(p);
  };
  if (has_observer) pt_record(0.0, "start", s.observer.timebase.tp_s);
  for (double te : events) pt_record(te, "reference_step",
                                     s.controller == controller::ControllerKind::kPtftc ? s.ptftc.timebase.tp_s : 0.0);
  return m;
}

}  // namespace ptsurg::core::sim
