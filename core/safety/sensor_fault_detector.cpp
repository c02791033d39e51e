#include "core/safety/sensor_fault_detector.hpp"

#include <cmath>

namespace ptsurg::core::safety {

void SensorFaultConfig::validate(const std::string& prefix) const {
  check::positive(prefix + ".threshold_rad", threshold_rad);
  check::non_negative(prefix + ".clear_rad", clear_rad);
  if (!(clear_rad < threshold_rad))
    throw ConfigError(prefix + ".clear_rad", "must be < threshold_rad (hysteresis; got " +
                                                 std::to_string(clear_rad) + " >= " +
                                                 std::to_string(threshold_rad) + ")");
  check::positive(prefix + ".jump_rad", jump_rad);
  check::non_negative(prefix + ".persistence_s", persistence_s);
  check::non_negative(prefix + ".slow_persistence_s", slow_persistence_s);
  if (!(slow_persistence_s >= persistence_s))
    throw ConfigError(prefix + ".slow_persistence_s", "must be >= persistence_s (got " +
                                                          std::to_string(slow_persistence_s) + " < " +
                                                          std::to_string(persistence_s) + ")");
  check::non_negative(prefix + ".clear_persistence_s", clear_persistence_s);
  check::non_negative(prefix + ".motion_margin", motion_margin);
  check::positive(prefix + ".motion_window_s", motion_window_s);
}

SensorFaultDetector::SensorFaultDetector(const SensorFaultConfig& config, const Vec2& h_nominal_s)
    : config_(config), h_s_(h_nominal_s) {
  config_.validate();
  if (!h_s_.allFinite() || (h_s_.array() < 0.0).any())
    throw ConfigError("channels.output_delay_s", "nominal output delay must be finite and >= 0");
  reset();
}

void SensorFaultDetector::reset() {
  for (Joint& j : joints_) {
    j = Joint{};
    j.debounce = Debouncer(config_.slow_persistence_s, config_.clear_persistence_s);
  }
  prev_t_s_ = std::numeric_limits<double>::quiet_NaN();
  result_ = {};
}

const SensorFaultDetector::Result& SensorFaultDetector::step(double t_s, const Vec2& fs_hat_rad,
                                                            const Vec2& theta_dot_hat_rad_s) {
  const double dt = std::isnan(prev_t_s_) ? 0.0 : std::max(0.0, t_s - prev_t_s_);
  prev_t_s_ = t_s;
  const double decay = std::exp(-dt / config_.motion_window_s);
  for (int i = 0; i < kJoints; ++i) {
    Joint& j = joints_[static_cast<std::size_t>(i)];
    JointResult& r = result_[static_cast<std::size_t>(i)];
    r.edge = {};
    r.by_jump = false;
    const double speed = theta_dot_hat_rad_s(i);
    const double f = fs_hat_rad(i) + h_s_(i) * speed;
    if (!std::isfinite(f)) continue;  // invalid sample: the supervisor raises invalid data
    j.speed_envelope = std::max(std::abs(speed), j.speed_envelope * decay);
    const double m = config_.motion_margin * h_s_(i) * j.speed_envelope;
    const double on = config_.threshold_rad + m, off = config_.clear_rad + m;
    const double a = std::abs(f);
    r.estimate_rad = f;
    r.margin_rad = m;

    if (!j.debounce.active()) {
      if (std::isnan(j.jump_s) && !std::isnan(j.prev_estimate) &&
          std::abs(f - j.prev_estimate) > config_.jump_rad + m && a > on)
        j.jump_s = t_s;  // the first jump of a run above the threshold
      if (a <= on) j.jump_s = std::numeric_limits<double>::quiet_NaN();
    }
    j.prev_estimate = f;

    r.edge = j.debounce.step(t_s, a > on, a < off);
    if (!r.edge.raised && !j.debounce.active() && !std::isnan(j.jump_s) &&
        t_s - j.jump_s >= config_.persistence_s - kTimeTolerance_s) {
      r.edge = j.debounce.raise_now(t_s, j.jump_s);  // confirmed jump
      r.by_jump = true;
    }
    if (r.edge.raised || r.edge.cleared) j.jump_s = std::numeric_limits<double>::quiet_NaN();
  }
  return result_;
}

}  // namespace ptsurg::core::safety
