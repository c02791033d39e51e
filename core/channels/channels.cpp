// Actuator and sensor channels of eq. (9) (see channels.hpp).

#include "core/channels/channels.hpp"

#include <algorithm>
#include <string>

namespace ptsurg::core::channels {

namespace {

std::string joint_key(const std::string& prefix, const char* field, int i) {
  return prefix + "." + field + "[" + std::to_string(i) + "]";
}

void validate_delay(const std::string& key, const Profile& p) {
  p.validate(key);
  if (!(p.min_value() >= 0.0))
    throw ConfigError(key, "delay must never be negative: offset - |amplitude| = " +
                               std::to_string(p.offset - std::abs(p.amplitude)) + " < 0");
  if (!(p.max_value() <= kMaxChannelDelay_s))
    throw ConfigError(key, "delay must not exceed " + std::to_string(kMaxChannelDelay_s) +
                               " s: offset + |amplitude| = " + std::to_string(p.max_value()));
}

double max_of(const Profile2& p) { return std::max(p[0].max_value(), p[1].max_value()); }

const ChannelsConfig& validated(const ChannelsConfig& c) {
  c.validate();
  return c;
}

}  // namespace

void ChannelsConfig::validate(const std::string& prefix) const {
  for (int i = 0; i < kJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    check::positive(joint_key(prefix, "u_max_nm", i), u_max_nm(i));
    actuator_fault_nm[k].validate(joint_key(prefix, "actuator_fault_nm", i));
    sensor_fault_rad[k].validate(joint_key(prefix, "sensor_fault_rad", i));
    disturbance_nm[k].validate(joint_key(prefix, "disturbance_nm", i));
    validate_delay(joint_key(prefix, "input_delay_s", i), input_delay_s[k]);
    validate_delay(joint_key(prefix, "output_delay_s", i), output_delay_s[k]);
  }
}

double ChannelsConfig::max_input_delay_s() const { return max_of(input_delay_s); }
double ChannelsConfig::max_output_delay_s() const { return max_of(output_delay_s); }

// ---------------------------------------------------------------- actuator

ActuatorChannel::ActuatorChannel(const ChannelsConfig& config, double dt_s)
    : config_(validated(config)), history_(config_.max_input_delay_s(), dt_s, Vec2::Zero()) {}

void ActuatorChannel::reset() { history_.reset(Vec2::Zero()); }

void ActuatorChannel::push_command(double t_s, const Vec2& u) { history_.push(t_s, u); }

Vec2 ActuatorChannel::delay(double t_s) const { return value(config_.input_delay_s, t_s); }

Vec2 ActuatorChannel::delayed_saturated(double t_s) const {
  const Vec2 tau = delay(t_s);
  const Vec2 u_delayed{history_.read(t_s - tau(0), 0), history_.read(t_s - tau(1), 1)};
  return saturate(u_delayed, config_.u_max_nm);
}

Vec2 ActuatorChannel::fault(double t_s) const { return value(config_.actuator_fault_nm, t_s); }

Vec2 ActuatorChannel::disturbance(double t_s) const { return value(config_.disturbance_nm, t_s); }

Vec2 ActuatorChannel::applied_force(double t_s) const {
  return delayed_saturated(t_s) + fault(t_s) + disturbance(t_s);
}

// ------------------------------------------------------------------ sensor

SensorChannel::SensorChannel(const ChannelsConfig& config, double dt_s, const Vec2& theta0)
    : config_(validated(config)), history_(config_.max_output_delay_s(), dt_s, theta0) {}

void SensorChannel::reset(const Vec2& theta0) { history_.reset(theta0); }

void SensorChannel::push_truth(double t_s, const Vec2& theta_rad) { history_.push(t_s, theta_rad); }

Vec2 SensorChannel::delay(double t_s) const { return value(config_.output_delay_s, t_s); }

Vec2 SensorChannel::fault(double t_s) const { return value(config_.sensor_fault_rad, t_s); }

Vec2 SensorChannel::measure(double t_s) const {
  const Vec2 h = delay(t_s);
  const Vec2 theta_delayed{history_.read(t_s - h(0), 0), history_.read(t_s - h(1), 1)};
  return theta_delayed + fault(t_s);
}

}  // namespace ptsurg::core::channels
