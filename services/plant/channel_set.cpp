#include "services/plant/channel_set.hpp"

#include <cmath>

namespace ptsurg::services {

namespace {

std::size_t history_capacity(double dt_s) {
  // every delayed read stays inside: the longest delay, two periods and a spare
  return static_cast<std::size_t>(std::ceil(core::channels::kMaxChannelDelay_s / dt_s)) + 4;
}

}  // namespace

void apply_profile_change(core::channels::ChannelsConfig& config, ChannelProfile which, int joint, bool stop,
                          const core::channels::Profile& profile) {
  if (joint < 0 || joint > 1) throw core::ConfigError("channels", "joint must be 0 or 1");
  core::channels::ChannelsConfig next = config;
  core::channels::Profile2* p = nullptr;
  switch (which) {
    case ChannelProfile::kActuatorFault: p = &next.actuator_fault_nm; break;
    case ChannelProfile::kSensorFault: p = &next.sensor_fault_rad; break;
    case ChannelProfile::kInputDelay: p = &next.input_delay_s; break;
    case ChannelProfile::kOutputDelay: p = &next.output_delay_s; break;
    case ChannelProfile::kDisturbance: p = &next.disturbance_nm; break;
  }
  (*p)[static_cast<std::size_t>(joint)] = stop ? core::channels::Profile{} : profile;
  next.validate("channels");
  config = next;
}

void ChannelSet::History::push(double t_s, const core::Vec2& v) {
  if (count > 0 && samples[(head + samples.size() - 1) % samples.size()].t_s == t_s) {
    samples[(head + samples.size() - 1) % samples.size()].value = v;  // same instant: as DelayLine
    return;
  }
  samples[head] = {t_s, v};
  head = (head + 1) % samples.size();
  if (count < samples.size()) ++count;
}

ChannelSet::ChannelSet(const core::channels::ChannelsConfig& config, double dt_s, const core::Vec2& theta0_rad)
    : config_(config),
      dt_s_(dt_s),
      theta0_(theta0_rad),
      actuator_(std::make_unique<core::channels::ActuatorChannel>(config, dt_s)),
      sensor_(std::make_unique<core::channels::SensorChannel>(config, dt_s, theta0_rad)),
      commands_(history_capacity(dt_s)),
      truths_(history_capacity(dt_s)) {}

void ChannelSet::push_command(double t_s, const core::Vec2& u) {
  actuator_->push_command(t_s, u);
  commands_.push(t_s, u);
}

void ChannelSet::push_truth(double t_s, const core::Vec2& theta_rad) {
  sensor_->push_truth(t_s, theta_rad);
  truths_.push(t_s, theta_rad);
}

void ChannelSet::reconfigure(const core::channels::ChannelsConfig& config) {
  auto actuator = std::make_unique<core::channels::ActuatorChannel>(config, dt_s_);  // validates
  auto sensor = std::make_unique<core::channels::SensorChannel>(config, dt_s_, theta0_);
  commands_.replay([&](double t, const core::Vec2& u) { actuator->push_command(t, u); });
  truths_.replay([&](double t, const core::Vec2& th) { sensor->push_truth(t, th); });
  actuator_ = std::move(actuator);
  sensor_ = std::move(sensor);
  config_ = config;
}

}  // namespace ptsurg::services
