// Fault, delay and saturation channels (eqs. 9, 35, 87–89): the delay line
// against analytic shifted signals, the channels against the closed-form
// F(t) = sat(u(t − τ(t))) + f_a(t) + ω(t) and y(t) = θ(t − h(t)) + f_s(t).

#include "core/channels/channels.hpp"

#include "tests/support/alloc_counter.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>


using ptsurg::core::ConfigError;
using ptsurg::core::Vec2;
using namespace ptsurg::core::channels;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDt = 1.0e-3;
/// Linear interpolation of data linear in t: exact up to round-off.
constexpr double kLinearTol = 1e-12;
/// Linear interpolation error bound dt²/8 · max|x''|, for |x''| ≤ 1 (sin t).
constexpr double kSinInterpTol = 1.25e-7 * 1.01;
/// Same for the channel commands below, max|u''| ≤ 20: 20 dt²/8, with margin.
constexpr double kCommandInterpTol = 2.6e-6;
/// Exact closed forms evaluated two ways (phase π/2 ↔ cos): round-off only.
constexpr double kClosedFormTol = 1e-12;

Profile make(double onset, double offset, double amplitude, double freq, double phase,
             double until = kInf) {
  Profile p;
  p.onset_s = onset;
  p.until_s = until;
  p.offset = offset;
  p.amplitude = amplitude;
  p.freq_rad_s = freq;
  p.phase_rad = phase;
  return p;
}

/// f_a of eq. (87): π/15 + π/30 cos(3t) for t ≥ 20 s.
Profile eq87() { return make(20.0, kPi / 15.0, kPi / 30.0, 3.0, kPi / 2.0); }
/// τ of eq. (88): 0.2 + 0.15 sin(0.5 t).
Profile eq88() { return make(0.0, 0.2, 0.15, 0.5, 0.0); }
/// f_s of eq. (89): π/30 sin(0.5π t) for t ≥ 35 s.
Profile eq89() { return make(35.0, 0.0, kPi / 30.0, 0.5 * kPi, 0.0); }

std::string rejected_key(const ChannelsConfig& c) {
  try {
    c.validate("channels");
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "<accepted>";
}

double t_of(int k) { return k * kDt; }

}  // namespace

TEST_CASE("allocation counter sees allocations", "[channels][alloc]") {
  static void* volatile sink = nullptr;
  [[maybe_unused]] static volatile double vsink = 0.0;
  {
    ptsurg::support::AllocScope scope;
    sink = ::operator new(16);
    const long n = scope.stop().total();
    ::operator delete(sink);
    REQUIRE(n >= 1);
  }
#if defined(__GLIBC__)
  {
    ptsurg::support::AllocScope scope;  // Eigen's heap goes through malloc, not operator new
    Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(64, 0.0, 1.0);
    vsink = v.sum();
    REQUIRE(scope.stop().total() >= 1);
  }
#endif
}

TEST_CASE("delay line: constant delay on a linear ramp is exact", "[channels][delay_line]") {
  const double delay = 0.0237;  // not a multiple of dt
  const Vec2 initial{-1.0, 4.0};
  DelayLine line(0.25, kDt, initial);
  REQUIRE(line.capacity() >= static_cast<std::size_t>(std::ceil(0.25 / kDt)) + 1);
  auto x = [](double t) { return Vec2{2.0 * t + 0.5, -3.0 * t + 1.0}; };
  for (int k = 0; k <= 3000; ++k) {  // wraps the ring many times
    const double t = t_of(k);
    line.push(t, x(t));
    for (double d : {0.0, delay, 0.25}) {
      const double td = t - d;
      const Vec2 expected = td < 0.0 ? initial : x(td);
      INFO("t = " << t << ", d = " << d);
      REQUIRE((line.read(td) - expected).cwiseAbs().maxCoeff() <= kLinearTol);
      REQUIRE(std::abs(line.read(td, 1) - expected(1)) <= kLinearTol);
    }
    // A read one period past the newest sample, delayed by the maximum, is still kept.
    if (t - 0.25 > 0.0) {
      REQUIRE((line.read(t + kDt - 0.25) - x(t + kDt - 0.25)).cwiseAbs().maxCoeff() <= kLinearTol);
    }
  }
}

TEST_CASE("delay line: time-varying delay (eq. 88) reproduces sin(t - tau(t))",
          "[channels][delay_line]") {
  const Profile tau = eq88();
  DelayLine line(tau.max_value(), kDt, Vec2::Zero());
  double worst = 0.0;
  for (int k = 0; k <= 20000; ++k) {
    const double t = t_of(k);
    line.push(t, Vec2{std::sin(t), std::cos(t)});
    const double td = t - tau.value(t);
    if (td < 0.0) {
      REQUIRE(line.read(td, 0) == 0.0);
      continue;
    }
    worst = std::max(worst, std::abs(line.read(td, 0) - std::sin(td)));
    worst = std::max(worst, std::abs(line.read(td, 1) - std::cos(td)));
  }
  INFO("worst interpolation error " << worst);
  REQUIRE(worst <= kSinInterpTol);
}

TEST_CASE("delay line: initial history, oldest sample, newest sample", "[channels][delay_line]") {
  const Vec2 initial{0.3, -0.7};
  DelayLine line(0.01, kDt, initial);
  REQUIRE(line.read(5.0) == initial);  // nothing pushed yet
  line.push(1.0, Vec2{1.0, 2.0});
  REQUIRE(line.read(0.999) == initial);  // before the first push
  REQUIRE(line.read(1.0) == Vec2{1.0, 2.0});
  REQUIRE(line.read(1.5) == Vec2{1.0, 2.0});  // newest, no extrapolation
  REQUIRE(line.read(kNaN) == initial);        // never NaN from a NaN time

  // Same time again replaces; an earlier time is dropped.
  line.push(1.0, Vec2{1.5, 2.5});
  REQUIRE(line.read(1.0) == Vec2{1.5, 2.5});
  line.push(0.5, Vec2{9.0, 9.0});
  REQUIRE(line.dropped() == 1);
  REQUIRE(line.size() == 1);

  // Fill well past the capacity: times older than the ring read the oldest kept sample.
  for (int k = 1; k <= 100; ++k) line.push(1.0 + k * kDt, Vec2{1.5 + k, 2.5 - k});
  REQUIRE(line.size() == line.capacity());
  const double oldest_t = 1.0 + (100 - static_cast<int>(line.capacity()) + 1) * kDt;
  const Vec2 oldest = line.read(oldest_t);
  REQUIRE(line.read(1.02) == oldest);   // after the first push, older than the ring
  REQUIRE(line.read(0.9) == initial);   // before the first push
  REQUIRE(line.read(1.1) == Vec2{101.5, -97.5});

  line.reset(Vec2{7.0, 8.0});
  REQUIRE(line.size() == 0);
  REQUIRE(line.read(1.05) == Vec2{7.0, 8.0});
}

TEST_CASE("delay line: constructor rejects bad sizes", "[channels][delay_line]") {
  REQUIRE_THROWS_AS(DelayLine(0.1, 0.0), std::invalid_argument);
  REQUIRE_THROWS_AS(DelayLine(0.1, -1e-3), std::invalid_argument);
  REQUIRE_THROWS_AS(DelayLine(-0.1, 1e-3), std::invalid_argument);
  REQUIRE_THROWS_AS(DelayLine(kNaN, 1e-3), std::invalid_argument);
  REQUIRE_THROWS_AS(DelayLine(1.0e6, 1e-9), std::invalid_argument);
  REQUIRE_NOTHROW(DelayLine(0.0, 1e-3));
}

TEST_CASE("saturation clamps per joint", "[channels]") {
  const Vec2 u_max{12.0, 5.0};
  REQUIRE(saturate(Vec2{15.0, -20.0}, u_max) == Vec2{12.0, -5.0});
  REQUIRE(saturate(Vec2{-13.0, 4.0}, u_max) == Vec2{-12.0, 4.0});
  REQUIRE(saturate(Vec2{11.9, 5.0}, u_max) == Vec2{11.9, 5.0});

  ChannelsConfig c;
  c.u_max_nm = u_max;
  ActuatorChannel ch(c, kDt);  // no delay, no fault
  ch.push_command(0.0, Vec2{8.0, 8.0});
  REQUIRE(ch.delayed_saturated(0.0) == Vec2{8.0, 5.0});
  REQUIRE(ch.applied_force(0.0) == Vec2{8.0, 5.0});
}

TEST_CASE("Profile value and bounds", "[channels][profile]") {
  const Profile f = eq87();
  for (double t : {20.0, 21.3, 33.7}) {
    REQUIRE(f.value(t) == Approx(kPi / 15.0 + kPi / 30.0 * std::cos(3.0 * t)).margin(kClosedFormTol));
  }
  REQUIRE(f.value(19.999) == 0.0);
  REQUIRE_FALSE(f.active(19.0));
  REQUIRE(f.active(20.0));

  for (const Profile& p : {eq87(), eq88(), eq89(), make(1.0, -0.3, -0.5, 2.0, 0.1, 4.0),
                           make(0.0, 0.8, 0.1, 1.0, 0.0)}) {
    double lo = kInf, hi = -kInf;
    for (int k = -1000; k <= 60000; ++k) {
      const double v = p.value(t_of(k));
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    REQUIRE(lo >= p.min_value());
    REQUIRE(hi <= p.max_value());
    REQUIRE(lo == Approx(p.min_value()).margin(1e-5));  // attained, to sampling resolution
    REQUIRE(hi == Approx(p.max_value()).margin(1e-5));
  }
  ChannelsConfig c;
  c.input_delay_s = {eq88(), make(0.0, 0.1, 0.05, 1.0, 0.0)};
  c.output_delay_s = {make(0.0, 0.03, 0.0, 0.0, 0.0), make(2.0, 0.5, 0.0, 0.0, 0.0, 3.0)};
  REQUIRE(c.max_input_delay_s() == Approx(0.35).epsilon(1e-15));
  REQUIRE(c.max_output_delay_s() == 0.5);
}

TEST_CASE("actuator channel with tau and f_a of eqs. 87-88 matches the closed form",
          "[channels][actuator]") {
  ChannelsConfig c;
  c.u_max_nm = Vec2{12.0, 4.0};
  c.actuator_fault_nm = {eq87(), eq87()};
  c.input_delay_s = {eq88(), make(0.0, 0.1, 0.05, 1.0, 0.3)};  // joint 2 has its own τ
  c.disturbance_nm = {make(0.0, 0.0, 0.1, 7.0, 0.0), make(5.0, 0.05, 0.0, 0.0, 0.0, 10.0)};
  ActuatorChannel ch(c, kDt);

  // Commands that cross both saturation levels: |u''| ≤ 20.
  auto u = [](double t) { return Vec2{20.0 * std::sin(t), 5.0 * std::cos(2.0 * t) + 1.0}; };
  auto sat = [&](double v, int i) { return std::clamp(v, -c.u_max_nm(i), c.u_max_nm(i)); };
  auto f_a = [](double t) { return t < 20.0 ? 0.0 : kPi / 15.0 + kPi / 30.0 * std::cos(3.0 * t); };
  auto omega = [](double t, int i) {
    if (i == 0) return 0.1 * std::sin(7.0 * t);
    return t >= 5.0 && t < 10.0 ? 0.05 : 0.0;
  };
  auto tau = [](double t, int i) {
    return i == 0 ? 0.2 + 0.15 * std::sin(0.5 * t) : 0.1 + 0.05 * std::sin(t + 0.3);
  };

  double worst = 0.0;
  for (int k = 0; k <= 25000; ++k) {
    const double t = t_of(k);
    ch.push_command(t, u(t));
    const Vec2 force = ch.applied_force(t);
    for (int i = 0; i < 2; ++i) {
      const double td = t - tau(t, i);
      const double u_tau = td < 0.0 ? 0.0 : sat(u(td)(i), i);  // history before t = 0 is 0
      const double expected = u_tau + f_a(t) + omega(t, i);
      REQUIRE(ch.delay(t)(i) == Approx(tau(t, i)).margin(kClosedFormTol));
      REQUIRE(ch.fault(t)(i) == Approx(f_a(t)).margin(kClosedFormTol));
      REQUIRE(ch.disturbance(t)(i) == Approx(omega(t, i)).margin(kClosedFormTol));
      worst = std::max(worst, std::abs(force(i) - expected));
    }
    REQUIRE(force == ch.delayed_saturated(t) + ch.fault(t) + ch.disturbance(t));
    REQUIRE(std::abs(ch.delayed_saturated(t)(0)) <= 12.0);
    REQUIRE(std::abs(ch.delayed_saturated(t)(1)) <= 4.0);
  }
  INFO("worst |F - closed form| = " << worst);
  REQUIRE(worst <= kCommandInterpTol);

  ch.reset();
  REQUIRE(ch.delayed_saturated(30.0) == Vec2::Zero());
}

TEST_CASE("sensor channel with f_s of eq. 89 matches the closed form", "[channels][sensor]") {
  ChannelsConfig c;
  c.sensor_fault_rad = {eq89(), eq89()};
  c.output_delay_s = {make(0.0, 0.05, 0.02, 1.0, 0.0), make(0.0, 0.03, 0.0, 0.0, 0.0)};
  auto theta = [](double t) { return Vec2{0.3 * std::sin(0.8 * t), 0.2 * std::cos(1.1 * t)}; };
  auto h = [](double t, int i) { return i == 0 ? 0.05 + 0.02 * std::sin(t) : 0.03; };
  auto f_s = [](double t) { return t < 35.0 ? 0.0 : kPi / 30.0 * std::sin(0.5 * kPi * t); };
  // |θ''| ≤ 0.3·0.64 < 1: the sin bound applies.
  const Vec2 theta0 = theta(0.0) + Vec2{0.01, -0.02};  // distinguishable from θ(0)
  SensorChannel ch(c, kDt, theta0);

  double worst = 0.0;
  for (int k = 0; k <= 40000; ++k) {
    const double t = t_of(k);
    ch.push_truth(t, theta(t));
    const Vec2 y = ch.measure(t);
    for (int i = 0; i < 2; ++i) {
      const double td = t - h(t, i);
      const double delayed = td < 0.0 ? theta0(i) : theta(td)(i);  // history before t = 0 is θ0
      REQUIRE(ch.fault(t)(i) == Approx(f_s(t)).margin(kClosedFormTol));
      worst = std::max(worst, std::abs(y(i) - (delayed + f_s(t))));
    }
  }
  INFO("worst |y - closed form| = " << worst);
  REQUIRE(worst <= kSinInterpTol);

  ch.reset(Vec2{1.0, 2.0});
  REQUIRE(ch.measure(1.0) == Vec2{1.0, 2.0});
}

TEST_CASE("channels do not allocate after construction", "[channels][alloc]") {
  ChannelsConfig c;
  c.actuator_fault_nm = {eq87(), eq87()};
  c.input_delay_s = {eq88(), eq88()};
  c.sensor_fault_rad = {eq89(), eq89()};
  c.output_delay_s = {eq88(), eq88()};
  ActuatorChannel act(c, kDt);
  SensorChannel sen(c, kDt, Vec2::Zero());
  Vec2 acc = Vec2::Zero();
  ptsurg::support::AllocScope scope;
  for (int k = 0; k <= 5000; ++k) {  // wraps both rings
    const double t = t_of(k);
    act.push_command(t, Vec2{std::sin(t), 1.0});
    sen.push_truth(t, Vec2{t, -t});
    acc += act.applied_force(t) + sen.measure(t);
  }
  const long allocations = scope.stop().total();
  REQUIRE(acc.allFinite());
  REQUIRE(allocations == 0);
}

TEST_CASE("ChannelsConfig::validate names the offending key", "[channels][validate]") {
  ChannelsConfig ok;
  ok.actuator_fault_nm = {eq87(), eq87()};
  ok.input_delay_s = {eq88(), eq88()};
  ok.sensor_fault_rad = {eq89(), eq89()};
  REQUIRE(rejected_key(ok) == "<accepted>");

  auto with = [&](auto mutate) {
    ChannelsConfig c = ok;
    mutate(c);
    return rejected_key(c);
  };
  CHECK(with([](ChannelsConfig& c) { c.u_max_nm(1) = 0.0; }) == "channels.u_max_nm[1]");
  CHECK(with([](ChannelsConfig& c) { c.u_max_nm(0) = -3.0; }) == "channels.u_max_nm[0]");
  CHECK(with([](ChannelsConfig& c) { c.u_max_nm(0) = kNaN; }) == "channels.u_max_nm[0]");
  CHECK(with([](ChannelsConfig& c) { c.u_max_nm(0) = kInf; }) == "channels.u_max_nm[0]");
  // 0.1 − 0.15 < 0: the delay would be negative part of the time.
  CHECK(with([](ChannelsConfig& c) { c.input_delay_s[0].offset = 0.1; }) ==
        "channels.input_delay_s[0]");
  CHECK(with([](ChannelsConfig& c) { c.output_delay_s[1] = make(0.0, -0.01, 0.0, 0.0, 0.0); }) ==
        "channels.output_delay_s[1]");
  CHECK(with([](ChannelsConfig& c) { c.input_delay_s[1] = make(0.0, 1.9, 0.2, 1.0, 0.0); }) ==
        "channels.input_delay_s[1]");  // exceeds 2 s
  CHECK(with([](ChannelsConfig& c) { c.actuator_fault_nm[0].amplitude = kNaN; }) ==
        "channels.actuator_fault_nm[0].amplitude");
  CHECK(with([](ChannelsConfig& c) { c.sensor_fault_rad[1].freq_rad_s = kInf; }) ==
        "channels.sensor_fault_rad[1].freq_rad_s");
  CHECK(with([](ChannelsConfig& c) { c.disturbance_nm[0].phase_rad = kNaN; }) ==
        "channels.disturbance_nm[0].phase_rad");
  CHECK(with([](ChannelsConfig& c) { c.disturbance_nm[1].offset = -kInf; }) ==
        "channels.disturbance_nm[1].offset");
  CHECK(with([](ChannelsConfig& c) { c.actuator_fault_nm[1].onset_s = kNaN; }) ==
        "channels.actuator_fault_nm[1].onset_s");
  CHECK(with([](ChannelsConfig& c) { c.actuator_fault_nm[1].until_s = 20.0; }) ==
        "channels.actuator_fault_nm[1].until_s");  // until ≤ onset
  CHECK(with([](ChannelsConfig& c) { c.actuator_fault_nm[1].until_s = kNaN; }) ==
        "channels.actuator_fault_nm[1].until_s");
  CHECK(with([](ChannelsConfig& c) { c.actuator_fault_nm[1].until_s = 25.0; }) == "<accepted>");

  ChannelsConfig bad = ok;
  bad.u_max_nm(0) = 0.0;
  REQUIRE_THROWS_AS(ActuatorChannel(bad, kDt), ConfigError);
  REQUIRE_THROWS_AS(SensorChannel(bad, kDt, Vec2::Zero()), ConfigError);
}
