// Every detector of the supervisor: threshold, persistence and clearing hysteresis,
// on synthetic signals sampled at 1 kHz whose crossing times are known in closed
// form. Linked to ptsurg_core_safety only.

#include "core/safety/actuator_fault_detector.hpp"
#include "core/safety/deadline_monitor.hpp"
#include "core/safety/debouncer.hpp"
#include "core/safety/delay_monitor.hpp"
#include "core/safety/invalid_data_monitor.hpp"
#include "core/safety/saturation_detector.hpp"
#include "core/safety/sensor_fault_detector.hpp"
#include "core/safety/service_monitor.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

using namespace ptsurg::core::safety;
using ptsurg::core::ConfigError;
using ptsurg::core::Vec2;

namespace {

constexpr double kDt = 1e-3;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Edge times are sample times: within half a sample of the closed form.
constexpr double kSampleTol = 0.5 * kDt;

double t_of(int k) { return k * kDt; }

struct Edges {
  std::vector<double> raised, cleared, onset;
};

/// Runs a Debouncer over |x(t)| for n samples.
Edges run_debouncer(Debouncer d, const std::function<double(double)>& x, double on, double off, int n) {
  Edges e;
  for (int k = 0; k < n; ++k) {
    const auto edge = d.step_abs(t_of(k), x(t_of(k)), on, off);
    if (edge.raised) {
      e.raised.push_back(t_of(k));
      e.onset.push_back(edge.onset_s);
    }
    if (edge.cleared) e.cleared.push_back(t_of(k));
  }
  return e;
}

std::string rejected_key(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "<accepted>";
}

}  // namespace

TEST_CASE("debouncer: threshold, persistence and clearing hysteresis", "[safety]") {
  // A triangle 0 → 1 → 0 over [0, 2] s: above 0.5005 from 0.501 s, below 0.2495 from
  // 1.751 s (thresholds off the sample grid, so no crossing falls on a sample).
  const auto tri = [](double t) { return t < 1.0 ? t : std::max(0.0, 2.0 - t); };
  SECTION("persistence counts from the first sample above") {
    const Edges e = run_debouncer(Debouncer(0.1, 0.05), tri, 0.5005, 0.2495, 3000);
    REQUIRE(e.raised.size() == 1);
    CHECK(e.raised[0] == Approx(0.601).margin(kSampleTol));
    CHECK(e.onset[0] == Approx(0.501).margin(kSampleTol));
    REQUIRE(e.cleared.size() == 1);
    CHECK(e.cleared[0] == Approx(1.751 + 0.05).margin(kSampleTol));
  }
  SECTION("an excursion shorter than the persistence raises nothing") {
    const Edges e = run_debouncer(Debouncer(1.0, 0.0), tri, 0.5005, 0.2495, 3000);
    CHECK(e.raised.empty());
  }
  SECTION("inside the hysteresis band nothing clears") {
    const auto plateau = [](double t) { return t < 1.0 ? 1.0 : 0.4; };  // 0.4 ∈ (0.25, 0.5)
    const Edges e = run_debouncer(Debouncer(0.0, 0.0), plateau, 0.5, 0.25, 3000);
    CHECK(e.raised.size() == 1);
    CHECK(e.cleared.empty());
  }
  SECTION("a dip below the clear threshold shorter than the clear persistence keeps it on") {
    const auto dip = [](double t) { return (t > 1.0 && t < 1.05) ? 0.0 : 1.0; };
    const Edges e = run_debouncer(Debouncer(0.0, 0.1), dip, 0.5, 0.25, 3000);
    CHECK(e.raised.size() == 1);
    CHECK(e.cleared.empty());
  }
  SECTION("NaN samples change nothing") {
    const auto nan_gap = [](double t) { return t < 0.5 ? 1.0 : kNaN; };
    Debouncer d(0.0, 0.0);
    const Edges e = run_debouncer(d, nan_gap, 0.5, 0.25, 1000);
    CHECK(e.raised.size() == 1);
    CHECK(e.cleared.empty());
  }
}

TEST_CASE("sensor fault: a measurement jump raises after the short persistence, on its joint", "[safety]") {
  SensorFaultConfig c;  // threshold 0.03, jump 0.02, persistence 5 ms, slow 0.3 s
  SensorFaultDetector d(c, Vec2(0.001, 0.001));
  std::vector<double> raised[2], onset[2];
  bool by_jump = false;
  for (int k = 0; k < 2000; ++k) {
    const double t = t_of(k);
    const Vec2 fs(0.0, t >= 1.0 ? -0.1 : 0.0);  // ξ̂_fs of joint 2 jumps by −0.1 rad at 1 s
    const auto& r = d.step(t, fs, Vec2::Zero());
    for (int j = 0; j < 2; ++j)
      if (r[static_cast<std::size_t>(j)].edge.raised) {
        raised[j].push_back(t);
        onset[j].push_back(r[static_cast<std::size_t>(j)].edge.onset_s);
        by_jump = r[static_cast<std::size_t>(j)].by_jump;
      }
  }
  CHECK(raised[0].empty());
  REQUIRE(raised[1].size() == 1);
  CHECK(raised[1][0] == Approx(1.0 + c.persistence_s).margin(kSampleTol));
  CHECK(onset[1][0] == Approx(1.0).margin(kSampleTol));
  CHECK(by_jump);
  CHECK(d.active(1));
  CHECK_FALSE(d.active(0));
}

TEST_CASE("sensor fault: a smooth excursion needs the slow persistence", "[safety]") {
  SensorFaultConfig c;
  SensorFaultDetector d(c, Vec2::Zero());
  // A ramp 0.5 rad/s from t = 1 s on joint 1: 0.5 mrad per sample, never a jump.
  // It crosses 0.03 rad at t = 1.06 s; the slow path raises 0.3 s later.
  std::vector<double> raised, cleared;
  for (int k = 0; k < 4000; ++k) {
    const double t = t_of(k);
    double f = t < 1.0 ? 0.0 : std::min(0.5 * (t - 1.0), 0.1);
    if (t >= 2.5) f = 0.0;  // ends (a jump back: clearing)
    const auto& r = d.step(t, Vec2(f, 0.0), Vec2::Zero());
    if (r[0].edge.raised) {
      raised.push_back(t);
      CHECK_FALSE(r[0].by_jump);
    }
    if (r[0].edge.cleared) cleared.push_back(t);
  }
  REQUIRE(raised.size() == 1);
  CHECK(raised[0] == Approx(1.06 + c.slow_persistence_s).margin(2 * kDt));
  REQUIRE(cleared.size() == 1);
  CHECK(cleared[0] == Approx(2.5 + c.clear_persistence_s).margin(kSampleTol));

  SECTION("the transient of an actuator-fault onset (shorter than slow_persistence_s) passes") {
    SensorFaultDetector d2(c, Vec2::Zero());
    bool any = false;
    for (int k = 0; k < 2000; ++k) {  // 0.04 rad for 0.1 s, smooth: the fault-resilience shape
      const double t = t_of(k);
      const double f = (t > 1.0 && t < 1.1) ? 0.04 * std::sin(M_PI * (t - 1.0) / 0.1) : 0.0;
      any = any || d2.step(t, Vec2(f, f), Vec2::Zero())[0].edge.raised;
    }
    CHECK_FALSE(any);
  }
}

TEST_CASE("sensor fault: the output-delay component −h·θ̂̇ is subtracted", "[safety]") {
  SensorFaultConfig c;
  c.motion_margin = 0.0;  // isolate the compensation
  const double h = 0.01;  // 10 ms
  SensorFaultDetector d(c, Vec2(h, h));
  // Constant speed 5 rad/s: ξ̂_fs = θ(t − h) − θ(t) = −h·5 = −0.05 rad on both joints,
  // beyond the threshold; joint 2 also has a real fault of 0.04 rad (from t = 0, smooth).
  bool raised[2] = {false, false};
  double estimate[2] = {0, 0};
  for (int k = 0; k < 1000; ++k) {
    const double t = t_of(k);
    const Vec2 fs(-h * 5.0, -h * 5.0 + 0.04);
    const auto& r = d.step(t, fs, Vec2(5.0, 5.0));
    for (std::size_t j = 0; j < 2; ++j) {
      raised[j] = raised[j] || r[j].edge.raised;
      estimate[j] = r[j].estimate_rad;
    }
  }
  CHECK_FALSE(raised[0]);
  CHECK(raised[1]);
  CHECK(estimate[0] == Approx(0.0).margin(1e-15));
  CHECK(estimate[1] == Approx(0.04).epsilon(1e-12));
}

TEST_CASE("sensor fault: the motion margin grows with the speed envelope", "[safety]") {
  SensorFaultConfig c;  // motion_margin 1, window 0.1 s
  const double h = 0.001;
  SensorFaultDetector d(c, Vec2(h, h));
  SensorFaultConfig bare = c;
  bare.motion_margin = 0.0;
  SensorFaultDetector without(bare, Vec2(h, h));
  // Ringing after a reference step: θ̂̇ = 300 cos(60 t) rad/s (the observer's speed
  // estimate reaches 300 rad/s within 2 ms of the step in step.yaml at 10 s), and what
  // −h·θ̂̇ leaves of ξ̂_fs a 0.25 rad oscillation stepping up to 0.1 rad per sample.
  // The envelope of |θ̂̇| never falls below 300·e^{−0.39} ≈ 204 rad/s between peaks.
  bool any = false, any_without = false;
  for (int k = 0; k < 300; ++k) {
    const double t = t_of(k);
    const double v = 300.0 * std::cos(60.0 * t);
    const double fs = -h * v + 0.25 * std::sin(400.0 * t);
    const auto& r = d.step(t, Vec2(fs, fs), Vec2(v, v));
    any = any || r[0].edge.raised;
    any_without = any_without || without.step(t, Vec2(fs, fs), Vec2(v, v))[0].edge.raised;
    CHECK(r[0].margin_rad > 0.19);
  }
  CHECK_FALSE(any);
  CHECK(any_without);  // the same signal without the margin is taken for a sensor jump
  // …and decays: 1 s after the motion stopped the margin is e^{−10}·0.3 rad.
  double margin = 0.0;
  for (int k = 300; k < 1300; ++k) margin = d.step(t_of(k), Vec2::Zero(), Vec2::Zero())[0].margin_rad;
  CHECK(margin < 1e-4 * 0.3 + 1e-12);
  CHECK(margin > 0.0);
}

TEST_CASE("actuator fault: threshold, persistence, hysteresis and isolation", "[safety]") {
  ActuatorFaultConfig c;  // 0.03 N·m, clear 0.015, 20 ms, clear 0.5 s
  const std::array<bool, 2> none{false, false};
  SECTION("a ramp raises persistence_s after the crossing; it clears below clear_nm") {
    ActuatorFaultDetector d(c);
    std::vector<double> raised, cleared, onset;
    for (int k = 0; k < 5000; ++k) {
      const double t = t_of(k);
      // 0.3 N·m/s from 1 s (crosses 0.03 at 1.1 s), held at 0.06 to 2 s, then 0.01 (below 0.015).
      const double fa = t < 1.0 ? 0.0 : t < 1.2 ? 0.3 * (t - 1.0) : t < 2.0 ? 0.06 : 0.01;
      const auto& r = d.step(t, Vec2(fa, 0.0), none);
      if (r[0].edge.raised) {
        raised.push_back(t);
        onset.push_back(r[0].edge.onset_s);
      }
      if (r[0].edge.cleared) cleared.push_back(t);
      CHECK_FALSE(r[1].edge.raised);
    }
    REQUIRE(raised.size() == 1);
    CHECK(raised[0] == Approx(1.1 + c.persistence_s).margin(2 * kDt));
    CHECK(onset[0] == Approx(1.1).margin(2 * kDt));
    REQUIRE(cleared.size() == 1);
    CHECK(cleared[0] == Approx(2.0 + c.clear_persistence_s).margin(kSampleTol));
  }
  SECTION("the hysteresis band holds it on") {
    ActuatorFaultDetector d(c);
    bool cleared = false;
    for (int k = 0; k < 3000; ++k) {
      const double fa = t_of(k) < 1.0 ? 0.05 : 0.02;  // 0.02 ∈ (0.015, 0.03)
      cleared = cleared || d.step(t_of(k), Vec2(fa, fa), none)[0].edge.cleared;
    }
    CHECK(d.active(0));
    CHECK_FALSE(cleared);
  }
  SECTION("negative faults count by magnitude") {
    ActuatorFaultDetector d(c);
    for (int k = 0; k < 100; ++k) d.step(t_of(k), Vec2(-0.05, 0.0), none);
    CHECK(d.active(0));
  }
  SECTION("inhibited while the joint's sensor fault is open; reported when the inhibition ends") {
    ActuatorFaultDetector d(c);
    std::vector<double> raised;
    for (int k = 0; k < 2000; ++k) {
      const double t = t_of(k);
      const std::array<bool, 2> inhibit{t < 1.5, false};
      if (d.step(t, Vec2(0.05, 0.0), inhibit)[0].edge.raised) raised.push_back(t);
    }
    REQUIRE(raised.size() == 1);
    CHECK(raised[0] == Approx(1.5).margin(kSampleTol));
  }
  SECTION("validation names the key") {
    ActuatorFaultConfig bad = c;
    bad.clear_nm = 0.03;
    CHECK(rejected_key([&] { bad.validate(); }) == "safety.actuator_fault.clear_nm");
    bad = c;
    bad.threshold_nm = kNaN;
    CHECK(rejected_key([&] { bad.validate(); }) == "safety.actuator_fault.threshold_nm");
  }
}

TEST_CASE("prescribed-time deadline: errors must be inside their bounds by t0 + T_p", "[safety]") {
  PtDeadlineConfig c;  // bounds 0.02, clear 0.01, persistence 0, clear 0.5 s
  const double tp_o = 0.2, tp_c = 0.3;
  SECTION("kept: nothing is raised and the check is retired") {
    DeadlineMonitor m(c, tp_o, tp_c);
    m.on_event(PtEvent::kReferenceStep, 10.0);
    for (int k = 10000; k < 11000; ++k) {
      const double t = t_of(k);
      const double e = 0.5 * std::exp(-(t - 10.0) / 0.03);  // 0.5 rad decaying, 0.006 at T_p
      const auto& r = m.step(t, e, e);
      CHECK_FALSE(r[0].edge.raised);
      CHECK_FALSE(r[1].edge.raised);
    }
    CHECK(m.pending() == 0);
  }
  SECTION("missed: raised at the deadline with the event, T_p and the error reached") {
    DeadlineMonitor m(c, tp_o, tp_c);
    m.on_event(PtEvent::kFaultOnset, 20.1);
    std::vector<double> raised_o, raised_c, cleared_c;
    DeadlineMonitor::Failure fail_c;
    for (int k = 20000; k < 23000; ++k) {
      const double t = t_of(k);
      const double e_y = 0.001;                               // residual fine
      const double z = t < 21.0 ? 0.05 : 0.005;               // tracking still 0.05 at T_p
      const auto& r = m.step(t, e_y, z);
      if (r[0].edge.raised) raised_o.push_back(t);
      if (r[1].edge.raised) {
        raised_c.push_back(t);
        fail_c = r[1].failure;
      }
      if (r[1].edge.cleared) cleared_c.push_back(t);
    }
    CHECK(raised_o.empty());
    REQUIRE(raised_c.size() == 1);
    CHECK(raised_c[0] == Approx(20.1 + tp_c).margin(kSampleTol));
    CHECK(fail_c.event == PtEvent::kFaultOnset);
    CHECK(fail_c.t0_s == 20.1);
    CHECK(fail_c.tp_s == tp_c);
    CHECK(fail_c.error_rad == 0.05);
    CHECK(fail_c.bound_rad == c.tracking_bound_rad);
    REQUIRE(cleared_c.size() == 1);
    CHECK(cleared_c[0] == Approx(21.0 + c.clear_persistence_s).margin(kSampleTol));
  }
  SECTION("persistence: an error that drops below the bound in time keeps the promise") {
    PtDeadlineConfig p = c;
    p.persistence_s = 0.05;
    DeadlineMonitor m(p, tp_o, tp_c);
    m.on_event(PtEvent::kTimebaseRestart, 0.0);
    bool raised = false;
    for (int k = 0; k < 1000; ++k) {
      const double t = t_of(k);
      const double e = t < 0.23 ? 0.03 : 0.0;  // above at T_p,o = 0.2 but gone 30 ms later
      raised = raised || m.step(t, e, 0.0)[0].edge.raised;
    }
    CHECK_FALSE(raised);
  }
  SECTION("more than kMaxPending outstanding checks drop the oldest") {
    DeadlineMonitor m(c, 10.0, 10.0);
    for (std::size_t i = 0; i < DeadlineMonitor::kMaxPending + 2; ++i)
      m.on_event(PtEvent::kReferenceStep, static_cast<double>(i));
    CHECK(m.pending() == DeadlineMonitor::kMaxPending);
    CHECK(m.dropped() == 2);
  }
  SECTION("NaN tracking error (no reference) defers that check") {
    DeadlineMonitor m(c, tp_o, tp_c);
    m.on_event(PtEvent::kReferenceStep, 0.0);
    for (int k = 0; k < 1000; ++k) m.step(t_of(k), 0.0, kNaN);
    CHECK(m.pending() == 1);
  }
}

TEST_CASE("delay bound: sample age beyond d_max, deadline misses, repeated violations", "[safety]") {
  DelayBoundConfig c;  // margin 0, clear 1 s, 3 within 1 s
  DelayMonitor m(c, {{"JointMeasurement", 0.35}, {"ActuatorCommand", kInf}});
  std::vector<double> bound_raised, bound_cleared, rep_raised, rep_cleared, cmd_raised;
  std::uint64_t misses = 5;  // a cumulative count that was already 5 when the supervisor started
  for (int k = 0; k < 6000; ++k) {
    const double t = t_of(k);
    TopicHealth h[2];
    h[0].age_s = 0.2;
    if (k == 1000) h[0].age_s = 0.36;                       // one late sample
    if (k == 3000 || k == 3100 || k == 3200) h[0].age_s = 0.5;  // three within 1 s
    h[1].age_s = 10.0;                                      // untimed: ages never count
    if (k == 5000) misses += 2;                             // two deadline misses
    h[1].deadline_misses = misses;
    const auto r = m.step(t, h);
    if (r[0].bound.raised) bound_raised.push_back(t);
    if (r[0].bound.cleared) bound_cleared.push_back(t);
    if (r[0].repeated.raised) rep_raised.push_back(t);
    if (r[0].repeated.cleared) rep_cleared.push_back(t);
    if (r[1].bound.raised) {
      cmd_raised.push_back(t);
      CHECK(r[1].new_misses == 2);
    }
    if (k == 0) CHECK_FALSE(r[1].violation);  // the baseline count is not a miss
  }
  REQUIRE(bound_raised.size() == 2);
  CHECK(bound_raised[0] == Approx(1.0).margin(kSampleTol));
  CHECK(bound_raised[1] == Approx(3.0).margin(kSampleTol));
  REQUIRE(bound_cleared.size() == 2);
  CHECK(bound_cleared[0] == Approx(1.0 + c.clear_persistence_s).margin(2 * kDt));
  CHECK(bound_cleared[1] == Approx(3.2 + c.clear_persistence_s).margin(2 * kDt));
  REQUIRE(rep_raised.size() == 1);
  CHECK(rep_raised[0] == Approx(3.2).margin(kSampleTol));
  REQUIRE(rep_cleared.size() == 1);
  CHECK(rep_cleared[0] == Approx(3.2 + c.repeat_window_s).margin(2 * kDt));
  REQUIRE(cmd_raised.size() == 1);
  CHECK(cmd_raised[0] == Approx(5.0).margin(kSampleTol));

  SECTION("the margin widens the bound") {
    DelayBoundConfig wide = c;
    wide.margin_s = 0.02;
    DelayMonitor w(wide, {{"JointMeasurement", 0.35}});
    TopicHealth h;
    h.age_s = 0.36;
    CHECK_FALSE(w.step(0.0, {&h, 1})[0].violation);
    h.age_s = 0.371;
    CHECK(w.step(0.001, {&h, 1})[0].violation);
  }
  SECTION("validation") {
    DelayBoundConfig bad = c;
    bad.repeat_count = 0;
    CHECK(rejected_key([&] { bad.validate(); }) == "safety.delay.repeat_count");
  }
}

TEST_CASE("service monitor: heartbeat timeout and start-up timeout", "[safety]") {
  ServiceConfig c;
  c.heartbeat_timeout_s = 0.3005;  // off the sample grid
  c.startup_timeout_s = 5.0005;
  ServiceMonitor m(c, {"plant", "estimator", "controller"});
  constexpr double kEps = 1e-9;
  std::vector<double> lost, lost_onset, lost_clear, never, never_clear;
  for (int k = 0; k < 10000; ++k) {
    const double t = t_of(k);
    // plant beats at 10 Hz throughout; the controller stops at 2 s and comes back at 4 s;
    // the estimator first appears at 7 s.
    const double beat = std::floor(t * 10.0) / 10.0;
    const double hb[3] = {beat, t >= 7.0 - kEps ? beat : kNaN,
                          (t < 2.0 - kEps || t >= 4.0 - kEps) ? beat : 1.9};
    const auto r = m.step(t, hb);
    CHECK_FALSE(r[0].lost.raised);
    CHECK_FALSE(r[0].never_appeared.raised);
    if (r[2].lost.raised) {
      lost.push_back(t);
      lost_onset.push_back(r[2].lost.onset_s);
    }
    if (r[2].lost.cleared) lost_clear.push_back(t);
    if (r[1].never_appeared.raised) never.push_back(t);
    if (r[1].never_appeared.cleared) never_clear.push_back(t);
    CHECK_FALSE(r[1].lost.raised);
  }
  REQUIRE(lost.size() == 1);
  CHECK(lost[0] == Approx(2.201).margin(kSampleTol));  // last beat at 1.9 s, + 0.3005 s, next sample
  CHECK(lost_onset[0] == Approx(1.9 + c.heartbeat_timeout_s).margin(1e-12));
  REQUIRE(lost_clear.size() == 1);
  CHECK(lost_clear[0] == Approx(4.0).margin(kSampleTol));
  REQUIRE(never.size() == 1);
  CHECK(never[0] == Approx(5.001).margin(kSampleTol));
  REQUIRE(never_clear.size() == 1);
  CHECK(never_clear[0] == Approx(7.0).margin(kSampleTol));
}

TEST_CASE("saturation: persistent saturation raises, a short one does not", "[safety]") {
  SaturationConfig c;  // 0.5 s, clear 0.2 s
  SaturationDetector d(c);
  std::vector<double> raised, cleared;
  for (int k = 0; k < 5000; ++k) {
    const double t = t_of(k);
    // joint 1: saturated on [1, 1.3) (short) and [2, 3); joint 2 never.
    const std::array<bool, 2> sat{(t >= 1.0 && t < 1.3) || (t >= 2.0 && t < 3.0), false};
    const auto& r = d.step(t, sat);
    if (r[0].raised) raised.push_back(t);
    if (r[0].cleared) cleared.push_back(t);
    CHECK_FALSE(r[1].raised);
  }
  REQUIRE(raised.size() == 1);
  CHECK(raised[0] == Approx(2.0 + c.persistence_s).margin(kSampleTol));
  REQUIRE(cleared.size() == 1);
  CHECK(cleared[0] == Approx(3.0 + c.clear_persistence_s).margin(kSampleTol));
}

TEST_CASE("invalid data: one invalid sample raises, clears after a quiet period", "[safety]") {
  InvalidDataConfig c;  // clear 1 s
  InvalidDataMonitor m(c, {"StateEstimate", "JointMeasurement"});
  std::vector<double> raised, cleared;
  for (int k = 0; k < 4000; ++k) {
    const double t = t_of(k);
    if (k == 500 || k == 1200) m.report(1, 1);
    const auto r = m.step(t);
    if (r[1].edge.raised) raised.push_back(t);
    if (r[1].edge.cleared) cleared.push_back(t);
    CHECK_FALSE(r[0].edge.raised);
    if (k == 3999) CHECK(r[1].total == 2);
  }
  REQUIRE(raised.size() == 1);
  CHECK(raised[0] == Approx(0.5).margin(kSampleTol));
  REQUIRE(cleared.size() == 1);
  CHECK(cleared[0] == Approx(1.2 + 0.001 + c.clear_persistence_s).margin(kSampleTol));
}

TEST_CASE("detector configs reject bad values naming the dotted key", "[safety]") {
  SensorFaultConfig s;
  s.clear_rad = s.threshold_rad;
  CHECK(rejected_key([&] { s.validate(); }) == "safety.sensor_fault.clear_rad");
  s = {};
  s.slow_persistence_s = 0.001;
  CHECK(rejected_key([&] { s.validate(); }) == "safety.sensor_fault.slow_persistence_s");
  s = {};
  s.motion_window_s = 0.0;
  CHECK(rejected_key([&] { s.validate(); }) == "safety.sensor_fault.motion_window_s");
  PtDeadlineConfig p;
  p.tracking_clear_rad = 1.0;
  CHECK(rejected_key([&] { p.validate(); }) == "safety.pt_deadline.tracking_clear_rad");
  ServiceConfig v;
  v.startup_timeout_s = -1.0;
  CHECK(rejected_key([&] { v.validate(); }) == "safety.services.startup_timeout_s");
  SaturationConfig sat;
  sat.persistence_s = kInf;
  CHECK(rejected_key([&] { sat.validate(); }) == "safety.saturation.persistence_s");
  CHECK(rejected_key([&] { SensorFaultDetector(SensorFaultConfig{}, Vec2(-0.001, 0.0)); }) ==
        "channels.output_delay_s");
}
