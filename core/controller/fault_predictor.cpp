#include "core/controller/fault_predictor.hpp"

#include <algorithm>
#include <cmath>

namespace ptsurg::core::controller {

void FaultPredictorConfig::validate(const std::string& prefix) const {
  check::non_negative(prefix + ".horizon_s", horizon_s);
  check::positive(prefix + ".omega_min_rad_s", omega_min_rad_s);
  check::at_least(prefix + ".omega_max_rad_s", omega_max_rad_s, omega_min_rad_s);
  check::in_range(prefix + ".omega0_rad_s", omega0_rad_s, omega_min_rad_s, omega_max_rad_s);
  check::positive(prefix + ".sogi_gain", sogi_gain);
  check::non_negative(prefix + ".fll_gain", fll_gain);
  check::positive(prefix + ".derivative_cutoff_rad_s", derivative_cutoff_rad_s);
  check::positive(prefix + ".amplitude_floor_nm_s", amplitude_floor_nm_s);
}

FaultPredictor::FaultPredictor(const FaultPredictorConfig& config) : config_((config.validate(), config)) {
  reset();
}

void FaultPredictor::reset() {
  first_ = true;
  y_d_.setZero();
  v_.setZero();
  q_.setZero();
  omega_.setConstant(config_.omega0_rad_s);
}

Vec2 FaultPredictor::step(const Vec2& fa_hat_nm, double dt_s) {
  if (!config_.enabled) return fa_hat_nm;
  if (first_) {
    y_d_ = fa_hat_nm;  // no derivative kick from the initial value
    first_ = false;
  }
  const double wd = config_.derivative_cutoff_rad_s, k = config_.sogi_gain;
  const double a2 = config_.amplitude_floor_nm_s * config_.amplitude_floor_nm_s;
  Vec2 out = fa_hat_nm;
  for (int j = 0; j < kJoints; ++j) {
    if (dt_s > 0.0) {
      // Band-limited derivative, exact discretisation of y_d' = ω_d(x − y_d) with x held.
      const double a = std::exp(-wd * dt_s);
      const double y_prev = y_d_(j);
      y_d_(j) = a * y_prev + (1.0 - a) * fa_hat_nm(j);
      const double d = (y_d_(j) - y_prev) / dt_s;  // = ω_d (x − y_d) averaged over the step
      // SOGI and FLL, semi-implicit Euler (q uses the updated v: the oscillator keeps its energy).
      double w = omega_(j);
      const double e = d - v_(j);
      v_(j) += dt_s * w * (k * e - q_(j));
      q_(j) += dt_s * w * v_(j);
      w += dt_s * (-config_.fll_gain * e * q_(j) * w / (v_(j) * v_(j) + q_(j) * q_(j) + a2));
      omega_(j) = std::clamp(w, config_.omega_min_rad_s, config_.omega_max_rad_s);
    }
    const double w = omega_(j);
    const double r = w / wd;
    const double phi = std::atan(r), g = 1.0 / std::sqrt(1.0 + r * r);
    const double th = w * config_.horizon_s + phi;
    const double x_now = (q_(j) * std::cos(phi) + v_(j) * std::sin(phi)) / (g * w);
    const double x_ahead = (q_(j) * std::cos(th) + v_(j) * std::sin(th)) / (g * w);
    out(j) += x_ahead - x_now;
  }
  return out;
}

}  // namespace ptsurg::core::controller
