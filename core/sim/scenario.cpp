#include "core/sim/scenario.hpp"

#include "core/model/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ptsurg::core::sim {

void SimConfig::validate(const std::string& prefix) const {
  check::positive(prefix + ".duration_s", duration_s);
  check::in_range(prefix + ".dt_s", dt_s, 1e-5, 0.1);
  if (duration_s / dt_s > 5e7) throw ConfigError(prefix + ".duration_s", "more than 5e7 steps");
  if (plant_substeps < 1 || plant_substeps > 100)
    throw ConfigError(prefix + ".plant_substeps",
                      "must be an integer in [1, 100] (got " + std::to_string(plant_substeps) + ")");
  if (!command_loss_s.allFinite() || command_loss_s(0) < 0.0 || command_loss_s(1) < command_loss_s(0))
    throw ConfigError(prefix + ".command_loss_s", "must be [from, until] with 0 <= from <= until (s)");
}

void Uncertainty::validate(const std::string& prefix) const {
  check::in_range(prefix + ".mass_scale", mass_scale, 0.1, 10.0);
  check::in_range(prefix + ".stiffness_scale", stiffness_scale, 0.1, 10.0);
  check::in_range(prefix + ".damping_scale", damping_scale, 0.0, 10.0);
}

namespace {
constexpr double kMinJerkPeakVelocity = 1.875;                  // max of 30s² − 60s³ + 30s⁴
constexpr double kMinJerkPeakAcceleration = 5.773502691896258;  // max of 60s − 180s² + 120s³ (10/√3)
}  // namespace

double ReferenceConfig::transition_s(std::size_t i) const {
  if (kind != Kind::kSteps || shaping == Shaping::kNone || i == 0 || i >= steps.size()) return 0.0;
  double t = 0.0;
  for (int j = 0; j < 2; ++j) {
    const double d = std::abs(steps[i].value_rad(j) - steps[i - 1].value_rad(j));
    t = std::max({t, kMinJerkPeakVelocity * d / max_speed_rad_s,
                  std::sqrt(kMinJerkPeakAcceleration * d / max_accel_rad_s2)});
  }
  return t;
}

Vec2 ReferenceConfig::step_value(double t_s) const {
  Vec2 v = steps.empty() ? Vec2::Zero() : steps.front().value_rad;
  for (const auto& s : steps)
    if (s.t_s <= t_s) v = s.value_rad;
  return v;
}

namespace {

/// The step whose move is under way at t (index ≥ 1), or 0 if none: with its s ∈ [0, 1).
std::size_t active_move(const ReferenceConfig& r, double t_s, double& s, double& T) {
  for (std::size_t i = r.steps.size(); i-- > 1;) {
    if (r.steps[i].t_s > t_s) continue;
    T = r.transition_s(i);
    if (T > 0.0 && t_s < r.steps[i].t_s + T) {
      s = (t_s - r.steps[i].t_s) / T;
      return i;
    }
    return 0;
  }
  return 0;
}

}  // namespace

Vec2 ReferenceConfig::value(double t_s) const {
  if (kind == Kind::kSinusoid) return {sinusoid[0].offset + sinusoid[0].amplitude *
                                            std::sin(sinusoid[0].freq_rad_s * t_s + sinusoid[0].phase_rad),
                                        sinusoid[1].offset + sinusoid[1].amplitude *
                                            std::sin(sinusoid[1].freq_rad_s * t_s + sinusoid[1].phase_rad)};
  double s = 0.0, T = 0.0;
  if (const std::size_t i = active_move(*this, t_s, s, T)) {
    const Vec2 d = steps[i].value_rad - steps[i - 1].value_rad;
    return steps[i - 1].value_rad + d * (s * s * s * (10.0 - 15.0 * s + 6.0 * s * s));
  }
  return step_value(t_s);
}

Vec2 ReferenceConfig::velocity(double t_s) const {
  if (kind != Kind::kSinusoid) {
    double s = 0.0, T = 0.0;
    if (const std::size_t i = active_move(*this, t_s, s, T))
      return (steps[i].value_rad - steps[i - 1].value_rad) * (30.0 * s * s * (1.0 - s) * (1.0 - s) / T);
    return Vec2::Zero();
  }
  Vec2 v;
  for (int i = 0; i < 2; ++i) {
    const auto& p = sinusoid[static_cast<std::size_t>(i)];
    v(i) = p.amplitude * p.freq_rad_s * std::cos(p.freq_rad_s * t_s + p.phase_rad);
  }
  return v;
}

Vec2 ReferenceConfig::acceleration(double t_s) const {
  if (kind != Kind::kSinusoid) {
    double s = 0.0, T = 0.0;
    if (const std::size_t i = active_move(*this, t_s, s, T))
      return (steps[i].value_rad - steps[i - 1].value_rad) *
             ((60.0 * s - 180.0 * s * s + 120.0 * s * s * s) / (T * T));
    return Vec2::Zero();
  }
  Vec2 a;
  for (int i = 0; i < 2; ++i) {
    const auto& p = sinusoid[static_cast<std::size_t>(i)];
    a(i) = -p.amplitude * p.freq_rad_s * p.freq_rad_s * std::sin(p.freq_rad_s * t_s + p.phase_rad);
  }
  return a;
}

std::vector<double> ReferenceConfig::event_times() const {
  std::vector<double> t;
  if (kind != Kind::kSteps) return t;
  for (std::size_t i = 1; i < steps.size(); ++i)
    if (steps[i].value_rad != steps[i - 1].value_rad) t.push_back(steps[i].t_s);
  return t;
}

void ReferenceConfig::validate(const std::string& prefix) const {
  if (kind == Kind::kSteps) {
    if (steps.empty()) throw ConfigError(prefix + ".steps", "needs at least one step (at t_s = 0)");
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const std::string k = prefix + ".steps[" + std::to_string(i) + "]";
      check::non_negative(k + ".t_s", steps[i].t_s);
      check::all_finite(k + ".value_rad", steps[i].value_rad);
      if (steps[i].value_rad.cwiseAbs().maxCoeff() > M_PI)
        throw ConfigError(k + ".value_rad", "each bending angle must be in [-pi, pi] rad");
      if (i == 0 && steps[i].t_s != 0.0) throw ConfigError(k + ".t_s", "the first step must be at t_s = 0");
      if (i > 0 && !(steps[i].t_s > steps[i - 1].t_s))
        throw ConfigError(k + ".t_s", "steps must be in strictly increasing time order");
    }
    if (shaping == Shaping::kMinJerk) {
      check::positive(prefix + ".max_speed_rad_s", max_speed_rad_s);
      check::positive(prefix + ".max_accel_rad_s2", max_accel_rad_s2);
      for (std::size_t i = 1; i + 1 < steps.size(); ++i)
        if (steps[i].t_s + transition_s(i) > steps[i + 1].t_s)
          throw ConfigError(prefix + ".steps[" + std::to_string(i + 1) + "].t_s",
                            "the min_jerk move of step " + std::to_string(i) + " lasts " +
                                std::to_string(transition_s(i)) +
                                " s and must end before the next step (raise reference.max_speed_rad_s "
                                "or max_accel_rad_s2, or space the steps)");
    }
  } else {
    for (std::size_t i = 0; i < 2; ++i) {
      const std::string k = prefix + ".sinusoid[" + std::to_string(i) + "]";
      sinusoid[i].validate(k);
      if (std::abs(sinusoid[i].offset) + std::abs(sinusoid[i].amplitude) > M_PI)
        throw ConfigError(k + ".amplitude", "|offset| + |amplitude| must be <= pi rad");
    }
  }
}

void MetricsConfig::validate(const std::string& prefix) const {
  check::in_range(prefix + ".settling_fraction", settling_fraction, 1e-4, 0.5);
  check::non_negative(prefix + ".settling_floor_rad", settling_floor_rad);
  check::positive(prefix + ".recovery_band_rad", recovery_band_rad);
  check::non_negative(prefix + ".transient_s", transient_s);
  check::positive(prefix + ".pt_error_bound_rad", pt_error_bound_rad);
  check::in_range(prefix + ".physical_theta_max_rad", physical_theta_max_rad, 0.01, 4.0 * M_PI);
  check::positive(prefix + ".physical_theta_dot_max_rad_s", physical_theta_dot_max_rad_s);
}

model::RobotParams Scenario::plant_params() const {
  model::RobotParams p = robot;
  p.disk_mass_kg *= uncertainty.mass_scale;
  p.disk_inertia_kgm2 *= uncertainty.mass_scale;
  p.youngs_modulus_pa *= uncertainty.stiffness_scale;
  for (double& d : p.damping_nms_per_rad) d *= uncertainty.damping_scale;
  return p;
}

bool Scenario::uses_observer() const {
  switch (controller) {
    case controller::ControllerKind::kPtftc: return true;
    case controller::ControllerKind::kSmc: return smc.use_observer;
    case controller::ControllerKind::kPid: return pid.use_observer;
  }
  return false;
}

Scenario fault_free_variant(const Scenario& s) {
  Scenario f = s;
  for (auto& p : f.channels.actuator_fault_nm) p = channels::Profile{};
  for (auto& p : f.channels.sensor_fault_rad) p = channels::Profile{};
  for (channels::Profile2* p2 : {&f.channels.input_delay_s, &f.channels.output_delay_s,
                                 &f.channels.disturbance_nm})
    for (auto& p : *p2)
      if (p.onset_s > 0.0) p = channels::Profile{};
  return f;
}

void Scenario::validate() const {
  sim.validate("sim");
  robot.validate("robot");
  uncertainty.validate("uncertainty");
  check::all_finite("initial_theta_rad", initial_theta_rad);
  if (initial_theta_rad.cwiseAbs().maxCoeff() > M_PI)
    throw ConfigError("initial_theta_rad", "each bending angle must be in [-pi, pi] rad");
  check::all_finite("initial_theta_dot_rad_s", initial_theta_dot_rad_s);
  reference.validate("reference");
  channels.validate("channels");
  if (std::max(channels.max_input_delay_s(), channels.max_output_delay_s()) >= sim.duration_s)
    throw ConfigError("channels.input_delay_s", "delays must be shorter than sim.duration_s");
  observer.validate("observer");
  ptftc.validate("controller.ptftc");
  smc.validate("controller.smc");
  pid.validate("controller.pid");
  metrics.validate("metrics");
  safety.validate("safety");
}

namespace {
std::string fmt3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}
}  // namespace

std::vector<std::string> Scenario::feasibility_warnings() const {
  std::vector<std::string> w;
  if (controller != controller::ControllerKind::kPtftc) return w;
  const double tau = channels.max_input_delay_s(), h = channels.max_output_delay_s();
  const double tp_c = ptftc.timebase.tp_s, tp_o = observer.timebase.tp_s;
  if (tp_o <= h)
    w.push_back("observer.timebase.tp_s = " + fmt3(tp_o) + " s is not longer than the output delay bound h_max = " +
                fmt3(h) + " s: the estimate at t0 + T_p is of a measurement older than the window");
  if (tp_c <= tau + h)
    w.push_back("controller.ptftc.timebase.tp_s = " + fmt3(tp_c) + " s is not longer than the loop's delay bound "
                "tau_max + h_max = " + fmt3(tau + h) + " s: a command cannot act and be seen within the window");
  // Actuator authority: the shortest time to move the largest step Δ with the acceleration the
  // limit leaves after the static load at the target, bang-bang: 2·sqrt(Δ / a_max).
  const model::RobotModel m(robot);
  Vec2 prev = initial_theta_rad;
  double worst_t = 0.0, worst_step = 0.0;
  std::vector<double> times{0.0};
  for (double te : reference.event_times()) times.push_back(te);
  for (double te : times) {
    const Vec2 r = reference.value(te);
    const Mat2 inertia = m.inertia(r);
    const Vec2 load = m.potential_force(r).cwiseAbs();
    for (int j = 0; j < 2; ++j) {
      const double d = std::abs(r(j) - prev(j));
      const double spare = channels.u_max_nm(j) - load(j);
      if (d <= 0.0) continue;
      if (!(spare > 0.0)) {
        w.push_back("reference at t = " + fmt3(te) + " s: joint " + std::to_string(j + 1) +
                    " needs more than channels.u_max_nm to hold the target");
        continue;
      }
      const double t_min = 2.0 * std::sqrt(d * inertia(j, j) / spare);
      if (t_min > worst_t) worst_t = t_min, worst_step = d;
    }
    prev = r;
  }
  if (worst_t >= tp_c)
    w.push_back("controller.ptftc.timebase.tp_s = " + fmt3(tp_c) + " s is shorter than the " + fmt3(worst_t) +
                " s the actuator limit needs for the largest reference step (" + fmt3(worst_step) + " rad)");
  return w;
}

}  // namespace ptsurg::core::sim
