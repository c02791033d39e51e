// The plant's run-time reconfigurable channels (services/plant/channel_set.hpp),
// cross-checked against channels that were never rebuilt: rebuilding with the
// same profiles changes nothing (also once the kept history has wrapped), a
// changed fault profile acts from the change on while the delayed signals carry
// on, and an invalid change is refused with the configuration left as it was.

#include "services/plant/channel_set.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace ptsurg::services;
using ptsurg::core::Vec2;
using ptsurg::core::channels::ChannelsConfig;
using ptsurg::core::channels::Profile;

namespace {

constexpr double kDt = 1e-3;

Profile profile(double offset, double amplitude, double freq, double onset = 0.0) {
  Profile p;
  p.onset_s = onset;
  p.offset = offset;
  p.amplitude = amplitude;
  p.freq_rad_s = freq;
  return p;
}

ChannelsConfig delayed() {
  ChannelsConfig c;
  c.input_delay_s = {profile(0.2, 0.15, 0.5), profile(0.1, 0.0, 0.0)};   // eq. (88) on joint 0
  c.output_delay_s = {profile(0.05, 0.02, 1.0), profile(0.03, 0.0, 0.0)};
  c.actuator_fault_nm = {profile(0.2, 0.1, 3.0, 0.5), Profile{}};
  c.sensor_fault_rad = {Profile{}, profile(0.0, 0.1, 1.5, 0.3)};
  c.disturbance_nm = {profile(0.0, 0.02, 2.0), profile(0.0, 0.02, 2.0)};
  return c;
}

Vec2 u_of(double t) { return {5.0 * std::sin(3.0 * t) + 9.0, -4.0 * std::cos(2.0 * t)}; }  // saturates at times
Vec2 theta_of(double t) { return {0.4 * std::sin(t), 0.3 * std::cos(1.3 * t)}; }

/// Runs a reference channel pair and a ChannelSet side by side; rebuilds the set at
/// `rebuild_step` with `next` and compares every output of every step exactly.
void compare(std::size_t steps, std::size_t rebuild_step, const ChannelsConfig& next, bool same) {
  const ChannelsConfig c = delayed();
  const Vec2 theta0(0.1, -0.1);
  ptsurg::core::channels::ActuatorChannel ref_a(c, kDt);
  ptsurg::core::channels::SensorChannel ref_s(c, kDt, theta0);
  ChannelSet set(c, kDt, theta0);
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * kDt;
    if (k == rebuild_step) set.reconfigure(next);
    ref_s.push_truth(t, theta_of(t));
    set.push_truth(t, theta_of(t));
    ref_a.push_command(t, u_of(t));
    set.push_command(t, u_of(t));
    INFO("step " << k);
    // the delayed parts never depend on the rebuild
    REQUIRE(set.actuator().delayed_saturated(t) == ref_a.delayed_saturated(t));
    REQUIRE(set.actuator().delayed_saturated(t + 0.5 * kDt) == ref_a.delayed_saturated(t + 0.5 * kDt));
    if (same || k < rebuild_step) {
      REQUIRE(set.actuator().applied_force(t) == ref_a.applied_force(t));
      REQUIRE(set.sensor().measure(t) == ref_s.measure(t));
    }
  }
}

}  // namespace

TEST_CASE("rebuilding the channels with the same profiles changes nothing", "[plant][channels]") {
  compare(1500, 700, delayed(), true);
}

TEST_CASE("rebuilding after the kept history has wrapped changes nothing", "[plant][channels]") {
  compare(5000, 4200, delayed(), true);  // 4.2 s: more than kMaxChannelDelay_s + spare have passed
}

TEST_CASE("a changed actuator fault acts from the change while the delays carry on", "[plant][channels]") {
  ChannelsConfig next = delayed();
  apply_profile_change(next, ChannelProfile::kActuatorFault, 1, false, profile(0.5, 0.0, 0.0));
  CHECK(next.actuator_fault_nm[1].offset == 0.5);
  compare(1500, 800, next, false);

  ChannelSet set(delayed(), kDt, Vec2::Zero());
  set.reconfigure(next);
  CHECK(set.actuator().fault(1.0)(1) == 0.5);
  CHECK(set.actuator().fault(1.0)(0) == delayed().actuator_fault_nm[0].value(1.0));
}

TEST_CASE("stop zeroes a profile and an invalid change is refused", "[plant][channels]") {
  ChannelsConfig c = delayed();
  apply_profile_change(c, ChannelProfile::kDisturbance, 0, true, Profile{});
  CHECK(c.disturbance_nm[0].is_zero());
  CHECK_FALSE(c.disturbance_nm[1].is_zero());

  const ChannelsConfig before = c;
  CHECK_THROWS_AS(apply_profile_change(c, ChannelProfile::kInputDelay, 0, false, profile(2.5, 0.0, 0.0)),
                  ptsurg::core::ConfigError);  // beyond kMaxChannelDelay_s
  CHECK(c.input_delay_s[0].offset == before.input_delay_s[0].offset);
  CHECK_THROWS_AS(apply_profile_change(c, ChannelProfile::kOutputDelay, 1, false, profile(0.01, 0.05, 1.0)),
                  ptsurg::core::ConfigError);  // would go negative
  CHECK_THROWS_AS(apply_profile_change(c, ChannelProfile::kSensorFault, 2, false, Profile{}),
                  ptsurg::core::ConfigError);  // no joint 2
}
