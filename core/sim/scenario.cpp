#include "core/sim/scenario.hpp"

#include <cmath>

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

Vec2 ReferenceConfig::value(double t_s) const {
  if (kind == Kind::kSinusoid) return {sinusoid[0].offset + sinusoid[0].amplitude *
                                            std::sin(sinusoid[0].freq_rad_s * t_s + sinusoid[0].phase_rad),
                                        sinusoid[1].offset + sinusoid[1].amplitude *
                                            std::sin(sinusoid[1].freq_rad_s * t_s + sinusoid[1].phase_rad)};
  Vec2 v = steps.empty() ? Vec2::Zero() : steps.front().value_rad;
  for (const auto& s : steps)
    if (s.t_s <= t_s) v = s.value_rad;
  return v;
}

Vec2 ReferenceConfig::velocity(double t_s) const {
  if (kind != Kind::kSinusoid) return Vec2::Zero();
  Vec2 v;
  for (int i = 0; i < 2; ++i) {
    const auto& p = sinusoid[static_cast<std::size_t>(i)];
    v(i) = p.amplitude * p.freq_rad_s * std::cos(p.freq_rad_s * t_s + p.phase_rad);
  }
  return v;
}

Vec2 ReferenceConfig::acceleration(double t_s) const {
  if (kind != Kind::kSinusoid) return Vec2::Zero();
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
}

model::RobotParams Scenario::plant_params() const {
  model::RobotParams p = robot;
  p.disk_mass_kg *= uncertainty.mass_scale;
  p.disk_inertia_kgm2 *= uncertainty.mass_scale;
  p.youngs_modulus_pa *= uncertainty.stiffness_scale;
  for (double& d : p.damping_nms_per_rad) d *= uncertainty.damping_scale;
  return p;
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

}  // namespace ptsurg::core::sim
