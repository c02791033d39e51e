#pragma once
// The plant's actuator and sensor channels (eq. 9), reconfigurable at run time
// by FaultCommand: a drill can start, stop or change a fault, delay or
// disturbance profile while the loop runs.
//
// core::channels::ActuatorChannel / SensorChannel take their profiles at
// construction, so a change builds new channels and replays into them the
// commands and true angles of the last kMaxChannelDelay_s (+ spare) — enough for
// every delayed read, so the delayed signals continue without a jump. With an
// unchanged configuration the rebuilt channels answer exactly as the old ones.
//
// Inputs:  push_command(t, u), push_truth(t, θ) each step; reconfigure(config)
// Outputs: actuator(), sensor() (the current channels), config()

#include "core/channels/channels.hpp"

#include <memory>
#include <string>
#include <vector>

namespace ptsurg::services {

/// Which profile a FaultCommand addresses (the IDL's FaultChannel, without DDS).
enum class ChannelProfile { kActuatorFault, kSensorFault, kInputDelay, kOutputDelay, kDisturbance };

/// Applies one profile change to `config`: start/change sets joint `joint`'s
/// profile, stop zeroes it. Validates the result (throws core::ConfigError naming
/// the key, e.g. "channels.input_delay_s[0]"); `config` is unchanged on error.
void apply_profile_change(core::channels::ChannelsConfig& config, ChannelProfile which, int joint, bool stop,
                          const core::channels::Profile& profile);

class ChannelSet {
 public:
  ChannelSet(const core::channels::ChannelsConfig& config, double dt_s, const core::Vec2& theta0_rad);

  void push_command(double t_s, const core::Vec2& u);
  void push_truth(double t_s, const core::Vec2& theta_rad);

  /// New channels with `config`, the kept history replayed into them. Throws
  /// core::ConfigError (the current channels stay).
  void reconfigure(const core::channels::ChannelsConfig& config);

  const core::channels::ActuatorChannel& actuator() const { return *actuator_; }
  const core::channels::SensorChannel& sensor() const { return *sensor_; }
  const core::channels::ChannelsConfig& config() const { return config_; }

 private:
  struct Sample {
    double t_s = 0.0;
    core::Vec2 value = core::Vec2::Zero();
  };
  /// Fixed-capacity history, oldest first when read.
  struct History {
    explicit History(std::size_t capacity) : samples(capacity) {}
    void push(double t_s, const core::Vec2& v);
    template <class F>
    void replay(F&& f) const {
      for (std::size_t i = 0; i < count; ++i) {
        const Sample& s = samples[(head + samples.size() - count + i) % samples.size()];
        f(s.t_s, s.value);
      }
    }
    std::vector<Sample> samples;
    std::size_t head = 0, count = 0;
  };

  core::channels::ChannelsConfig config_;
  double dt_s_;
  core::Vec2 theta0_;
  std::unique_ptr<core::channels::ActuatorChannel> actuator_;
  std::unique_ptr<core::channels::SensorChannel> sensor_;
  History commands_, truths_;
};

}  // namespace ptsurg::services
