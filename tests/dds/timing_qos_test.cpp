// Timing QoS from the delay model (services/common/timing_qos.hpp):
// deadline = T_s + (d_max − d_min) + margin, lifespan = d_max + margin, with the
// delay bounds taken from the scenario's channel profiles.

#include "config/scenario_loader.hpp"
#include "services/common/timing_qos.hpp"
#include "services/common/topics.hpp"

#include <catch2/catch.hpp>

#include <limits>
#include <string>

using ptsurg::core::channels::Profile;
using namespace ptsurg::services;

namespace {

const std::string kStep = std::string(PTSURG_SOURCE_DIR) + "/deploy/scenarios/step.yaml";

Profile profile(double onset, double until, double offset, double amplitude) {
  Profile p;
  p.onset_s = onset;
  p.until_s = until;
  p.offset = offset;
  p.amplitude = amplitude;
  p.freq_rad_s = 0.5;
  return p;
}

}  // namespace

TEST_CASE("topic_timing applies the design formula", "[qos]") {
  const TopicTiming t = topic_timing("x", 1e-3, {0.05, 0.35}, 2e-3);
  CHECK(t.deadline_s == Approx(1e-3 + 0.30 + 2e-3).epsilon(1e-15));
  CHECK(t.lifespan_s == Approx(0.35 + 2e-3).epsilon(1e-15));
  CHECK(t.period_s == 1e-3);
  // No delay: the deadline is one period plus the margin, the lifespan the margin.
  const TopicTiming z = topic_timing("z", 2e-3, {}, 1e-3);
  CHECK(z.deadline_s == Approx(3e-3));
  CHECK(z.lifespan_s == Approx(1e-3));
}

TEST_CASE("topic_timing rejects impossible inputs", "[qos]") {
  CHECK_THROWS_AS(topic_timing("x", 0.0, {}, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(topic_timing("x", 1e-3, {}, -1e-3), std::invalid_argument);
  CHECK_THROWS_AS(topic_timing("x", 1e-3, {0.2, 0.1}, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(topic_timing("x", 1e-3, {-0.1, 0.1}, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(topic_timing("x", std::numeric_limits<double>::quiet_NaN(), {}, 0.0), std::invalid_argument);
}

TEST_CASE("profile bounds: a window covering the run excludes 0 and a partial one includes it", "[qos]") {
  const double inf = std::numeric_limits<double>::infinity();
  // eq. (88): 0.2 + 0.15 sin(0.5 t), always on
  const DelayBounds always = profile_bounds(profile(0.0, inf, 0.2, 0.15), 30.0);
  CHECK(always.min_s == Approx(0.05));
  CHECK(always.max_s == Approx(0.35));
  // same profile from t = 20 s: the delay is 0 before
  const DelayBounds later = profile_bounds(profile(20.0, inf, 0.2, 0.15), 30.0);
  CHECK(later.min_s == 0.0);
  CHECK(later.max_s == Approx(0.35));
  // a window after the end of the run never acts
  const DelayBounds never = profile_bounds(profile(40.0, inf, 0.2, 0.15), 30.0);
  CHECK(never.min_s == 0.0);
  CHECK(never.max_s == 0.0);
  // until before the end: 0 afterwards
  const DelayBounds ends = profile_bounds(profile(0.0, 10.0, 0.1, 0.0), 30.0);
  CHECK(ends.min_s == 0.0);
  CHECK(ends.max_s == Approx(0.1));
  // constant delay over the whole run: no spread
  const DelayBounds constant = profile_bounds(profile(0.0, inf, 0.1, 0.0), 30.0);
  CHECK(constant.min_s == Approx(0.1));
  CHECK(constant.max_s == Approx(0.1));
}

TEST_CASE("the loop topics follow a changed delay model", "[qos]") {
  const auto base = ptsurg::config::load_scenario(kStep, {"channels.input_delay_s[0].onset_s=0",
                                                          "channels.input_delay_s[0].offset=0",
                                                          "channels.input_delay_s[0].amplitude=0",
                                                          "channels.input_delay_s[1].onset_s=0",
                                                          "channels.input_delay_s[1].offset=0",
                                                          "channels.input_delay_s[1].amplitude=0",
                                                          "channels.output_delay_s[0].offset=0",
                                                          "channels.output_delay_s[0].amplitude=0",
                                                          "channels.output_delay_s[1].offset=0",
                                                          "channels.output_delay_s[1].amplitude=0"});
  const double margin = 0.004;
  const auto t0 = loop_timing(base, margin);
  REQUIRE(t0.size() == 4);
  CHECK(std::string(t0[0].topic) == topics::kJointMeasurement);
  CHECK(std::string(t0[2].topic) == topics::kActuatorCommand);
  for (const auto& t : t0) {
    CHECK(t.deadline_s == Approx(base.sim.dt_s + margin));
    CHECK(t.lifespan_s == Approx(margin));
  }

  // τ(t) = 0.2 + 0.15 sin(0.5 t) on joint 0 from t = 0 (eq. 88), h = 0.03 s on joint 1 always.
  auto changed = base;
  changed.channels.input_delay_s[0] = profile(0.0, std::numeric_limits<double>::infinity(), 0.2, 0.15);
  changed.channels.output_delay_s[1] = profile(0.0, std::numeric_limits<double>::infinity(), 0.03, 0.0);
  changed.sim.dt_s = 2e-3;
  const auto t1 = loop_timing(changed, margin);
  // command: joint 0 spans [0.05, 0.35], joint 1 is 0 → bounds [0, 0.35]
  CHECK(t1[2].delay.min_s == 0.0);
  CHECK(t1[2].delay.max_s == Approx(0.35));
  CHECK(t1[2].deadline_s == Approx(2e-3 + 0.35 + margin));
  CHECK(t1[2].lifespan_s == Approx(0.35 + margin));
  // measurement: joint 0 is 0, joint 1 is 0.03 → [0, 0.03]
  CHECK(t1[0].deadline_s == Approx(2e-3 + 0.03 + margin));
  CHECK(t1[0].lifespan_s == Approx(0.03 + margin));
  // no channel delay on the other topics, but the new period
  CHECK(t1[1].deadline_s == Approx(2e-3 + margin));
  CHECK(t1[3].deadline_s == Approx(2e-3 + margin));
}

TEST_CASE("describe() names the topic and both values in ms", "[qos]") {
  const std::string d = describe(topic_timing("ptsurg/joint_measurement", 1e-3, {0.0, 0.05}, 0.002));
  CHECK(d.find("ptsurg/joint_measurement") != std::string::npos);
  CHECK(d.find("deadline 53 ms") != std::string::npos);
  CHECK(d.find("lifespan 52 ms") != std::string::npos);
}
