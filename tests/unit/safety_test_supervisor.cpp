// The supervisor as a whole: one alarm per condition and channel with a stable id,
// messages a surgeon reads at a glance, isolation of a sensor fault from the
// actuator channel, prescribed-time checks after a detected fault onset, service
// and delay alarms from plain numbers, invalid samples, the journal-failure alarm,
// restore after a restart, and no allocation in step(). Linked to ptsurg_core_safety only.

#include "core/safety/supervisor.hpp"

#include "tests/support/alloc_counter.hpp"

#include <catch2/catch.hpp>

#include <cstdio>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace ptsurg::core::safety;
using ptsurg::core::ConfigError;
using ptsurg::core::Vec2;
using ptsurg::core::Vec4;

namespace {

constexpr double kDt = 1e-3;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SupervisorSetup setup() {
  SupervisorSetup s;
  s.observer_tp_s = 0.2;
  s.controller_tp_s = 0.2;
  s.output_delay_nominal_s = Vec2(0.001, 0.001);
  s.services = {"plant", "estimator", "controller"};
  s.topics = {{"JointMeasurement", 0.35}, {"ActuatorCommand", 0.35}};
  return s;
}

/// A healthy loop at rest on the reference.
SupervisorInput healthy() {
  SupervisorInput in;
  in.has_estimate = true;
  in.xi_hat << 0.5, 0.5, 0.0, 0.0;
  in.has_reference = true;
  in.r_rad = Vec2(0.5, 0.5);
  in.has_command = true;
  in.u_nm = Vec2(4.0, 4.0);
  return in;
}

struct Raised {
  double t_s;
  Alarm alarm;
};

/// Every raise of a run, in order.
struct Recorder {
  std::vector<Raised> raised;
  void add(std::span<const AlarmTransition> ts) {
    for (const auto& t : ts)
      if (t.what == TransitionKind::kRaised) raised.push_back({t.t_s, t.alarm});
  }
  const Raised* first(ConditionCode code, std::string_view channel) const {
    for (const auto& r : raised)
      if (r.alarm.code == code && r.alarm.channel == channel) return &r;
    return nullptr;
  }
  std::size_t count(ConditionCode code) const {
    std::size_t n = 0;
    for (const auto& r : raised) n += r.alarm.code == code ? 1 : 0;
    return n;
  }
};

}  // namespace

TEST_CASE("supervisor: every condition has one alarm slot with a stable id", "[safety]") {
  Supervisor s(SafetyConfig{}, setup());
  const auto& m = s.model();
  // 3 per joint, 2 PT channels, 2 per topic, 2 per service, invalid-data sources (the 3
  // fixed ones and JointMeasurement; ActuatorCommand is both), journal.
  CHECK(m.size() == 3 * 2 + 2 + 2 * 2 + 2 * 3 + (3 + 1) + 1);
  CHECK(m.find(alarm_id(ConditionCode::kSensorFault, "theta_2")) != nullptr);
  CHECK(m.find(alarm_id(ConditionCode::kServiceLost, "controller")) != nullptr);
  CHECK(m.find(alarm_id(ConditionCode::kInvalidData, "JointMeasurement")) != nullptr);
  CHECK(m.find(alarm_id(ConditionCode::kJournalFailure, "journal")) != nullptr);
  Supervisor again(SafetyConfig{}, setup());
  for (std::size_t i = 0; i < m.size(); ++i) CHECK(again.model().alarm(i).id == m.alarm(i).id);
}

TEST_CASE("supervisor: a sensor jump on one joint raises its high-priority alarm, not the actuator's", "[safety]") {
  Supervisor s(SafetyConfig{}, setup());
  Recorder rec;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * kDt;
    SupervisorInput in = healthy();
    if (t >= 1.0) {
      // The descriptor observer books a jump of y into ξ̂_fs at once; afterwards it
      // re-books the persisting fault into f̂_a (docs/control-design.md §1.1).
      const double since = t - 1.0;
      in.fs_hat(1) = -0.11 * std::exp(-since / 0.2);
      in.fa_hat(1) = -0.2 * (1.0 - std::exp(-since / 0.2));
    }
    rec.add(s.step(in, t));
  }
  const Raised* r = rec.first(ConditionCode::kSensorFault, "theta_2");
  REQUIRE(r != nullptr);
  CHECK(r->t_s == Approx(1.005).margin(0.5 * kDt));
  CHECK(r->alarm.priority == Priority::kHigh);
  CHECK(r->alarm.kind == AlarmKind::kControl);
  CHECK(r->alarm.message ==
        std::string_view("Sensor fault on segment 2 bending angle \u2014 estimated -0.11 rad (measurement jump)"));
  CHECK(rec.first(ConditionCode::kSensorFault, "theta_1") == nullptr);
  // f̂_a of joint 2 grows past its threshold, but the joint's sensor alarm is open.
  CHECK(rec.count(ConditionCode::kActuatorFault) == 0);
  const Alarm* a = s.model().find(alarm_id(ConditionCode::kSensorFault, "theta_2"));
  REQUIRE(a);
  CHECK(a->state == AlarmState::kLatched);  // the estimate decayed: latched until acknowledged

  // Acknowledged, the actuator channel of joint 2 is trusted again and reports — on the
  // first sample above the threshold, not while f̂_a has dropped (the clear persistence).
  s.acknowledge(a->id, 3.0);
  rec.add(s.step(healthy(), 3.0));
  CHECK(rec.count(ConditionCode::kActuatorFault) == 0);
  SupervisorInput in = healthy();
  in.fa_hat(1) = -0.2;
  rec.add(s.step(in, 3.001));
  const Raised* act = rec.first(ConditionCode::kActuatorFault, "theta_2");
  REQUIRE(act != nullptr);
  CHECK(act->alarm.message == std::string_view("Actuator fault on segment 2 \u2014 estimated -0.200 N\u00b7m"));
}

TEST_CASE("supervisor: an actuator fault raises within T_p and schedules a prescribed-time check", "[safety]") {
  Supervisor s(SafetyConfig{}, setup());
  Recorder rec;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * kDt;
    SupervisorInput in = healthy();
    if (t >= 1.0) {
      in.fa_hat(0) = 0.3 * (t - 1.0);               // f̂_a ramps: crosses 0.03 N·m at 1.1 s
      in.xi_hat(0) = 0.5 + (t < 1.5 ? 0.05 : 0.0);  // and the tracking error is 0.05 rad to 1.5 s
    }
    rec.add(s.step(in, t));
  }
  const Raised* a = rec.first(ConditionCode::kActuatorFault, "theta_1");
  REQUIRE(a != nullptr);
  CHECK(a->t_s == Approx(1.1 + 0.02).margin(2 * kDt));
  CHECK(a->alarm.priority == Priority::kMedium);
  const Raised* pt = rec.first(ConditionCode::kPtDeadlineMissed, "tracking_error");
  REQUIRE(pt != nullptr);
  CHECK(pt->t_s == Approx(a->t_s + 0.2).margin(0.5 * kDt));
  const std::string msg(pt->alarm.message.view());
  INFO(msg);
  CHECK(msg.find("after fault onset at 1.12") != std::string::npos);
  CHECK(msg.find("0.050 rad > 0.020 rad") != std::string::npos);
  CHECK(msg.find("T_p = 0.20 s") != std::string::npos);
}

TEST_CASE("supervisor: reference steps and time-base restarts are prescribed-time events", "[safety]") {
  Supervisor s(SafetyConfig{}, setup());
  Recorder rec;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * kDt;
    SupervisorInput in = healthy();
    in.timebase_restart = k == 0;
    in.reference_step = k == 500;
    if (t >= 0.5) in.r_rad(1) = 0.8;           // the step: θ̂ stays at 0.5 (never converges)
    in.e_y(0) = t < 0.5 ? 0.05 : 0.0;          // the residual is 0.05 until 0.5 s
    rec.add(s.step(in, t));
  }
  const Raised* o = rec.first(ConditionCode::kPtDeadlineMissed, "observer_residual");
  REQUIRE(o != nullptr);
  CHECK(o->t_s == Approx(0.2).margin(0.5 * kDt));
  CHECK(std::string(o->alarm.message.view()).find("after time-base restart at 0.000 s") != std::string::npos);
  const Raised* z = rec.first(ConditionCode::kPtDeadlineMissed, "tracking_error");
  REQUIRE(z != nullptr);
  CHECK(z->t_s == Approx(0.7).margin(0.5 * kDt));
  CHECK(std::string(z->alarm.message.view()).find("after reference step at 0.500 s") != std::string::npos);
}

TEST_CASE("supervisor: service, delay and saturation alarms from plain numbers", "[safety]") {
  Supervisor s(SafetyConfig{}, setup());
  Recorder rec;
  for (int k = 0; k < 7000; ++k) {
    const double t = k * kDt;
    SupervisorInput in = healthy();
    const double beat = std::floor(t * 10.0) / 10.0;
    // plant fine; the controller stops beating at 2 s; the estimator never appears.
    const double hb[3] = {beat, kNaN, t < 2.0 ? beat : 1.9};
    in.heartbeat_s = hb;
    TopicHealth topics[2];
    topics[0].age_s = k == 1000 ? 0.4 : 0.001;
    topics[1].age_s = 0.2;
    in.topics = topics;
    in.saturated = {t > 3.0 && t < 4.0, false};
    rec.add(s.step(in, t));
  }
  const Raised* lost = rec.first(ConditionCode::kServiceLost, "controller");
  REQUIRE(lost != nullptr);
  const double timeout = SafetyConfig{}.services.heartbeat_timeout_s;  // last beat at 1.9 s
  CHECK(lost->t_s == Approx(1.9 + timeout).margin(1.5 * kDt));
  CHECK(lost->alarm.priority == Priority::kHigh);
  CHECK(lost->alarm.kind == AlarmKind::kTechnical);
  char expected[64];
  std::snprintf(expected, sizeof expected, "Controller lost \u2014 no heartbeat for %.2f", timeout);
  CHECK(std::string(lost->alarm.message.view()).rfind(expected, 0) == 0);
  const Raised* never = rec.first(ConditionCode::kServiceNeverAppeared, "estimator");
  REQUIRE(never != nullptr);
  CHECK(never->t_s == Approx(5.0).margin(1.5 * kDt));
  CHECK(never->alarm.message == std::string_view("Estimator never appeared \u2014 no heartbeat within 5.0 s of start"));
  const Raised* late = rec.first(ConditionCode::kDelayBoundExceeded, "JointMeasurement");
  REQUIRE(late != nullptr);
  CHECK(late->t_s == Approx(1.0).margin(0.5 * kDt));
  CHECK(late->alarm.message ==
        std::string_view("Delay bound exceeded on JointMeasurement \u2014 sample age 0.400 s > d_max 0.350 s"));
  const Raised* sat = rec.first(ConditionCode::kSaturationPersistent, "theta_1");
  REQUIRE(sat != nullptr);
  CHECK(sat->t_s == Approx(3.5).margin(1.5 * kDt));
  CHECK(rec.first(ConditionCode::kServiceLost, "plant") == nullptr);
  CHECK(rec.count(ConditionCode::kDelayBoundRepeated) == 0);
}

TEST_CASE("supervisor: invalid samples raise invalid data and are not used", "[safety]") {
  Supervisor s(SafetyConfig{}, setup());
  Recorder rec;
  TopicHealth topics[2];
  for (int k = 0; k < 100; ++k) {
    SupervisorInput in = healthy();
    if (k == 10) in.fs_hat(0) = std::numeric_limits<double>::quiet_NaN();
    if (k == 20) in.u_nm(1) = std::numeric_limits<double>::infinity();
    if (k == 30) topics[1].invalid_samples = 3;  // the adapter dropped 3 commands
    in.topics = topics;
    rec.add(s.step(in, k * kDt));
  }
  const Raised* e = rec.first(ConditionCode::kInvalidData, "StateEstimate");
  REQUIRE(e != nullptr);
  CHECK(e->t_s == Approx(0.010).margin(1e-12));
  CHECK(e->alarm.priority == Priority::kLow);
  const Raised* c = rec.first(ConditionCode::kInvalidData, "ActuatorCommand");
  REQUIRE(c != nullptr);
  CHECK(c->t_s == Approx(0.020).margin(1e-12));
  CHECK(c->alarm.message == std::string_view("Invalid data received on ActuatorCommand \u2014 1 sample dropped"));
  CHECK(rec.count(ConditionCode::kSensorFault) == 0);  // the NaN estimate was not fed to the detectors
  CHECK(rec.count(ConditionCode::kInvalidData) == 2);  // the 3 drops at 30 ms extend the open alarm

  // Time going backwards is ignored and counted.
  CHECK(s.step(healthy(), 0.0).empty());
  CHECK(s.out_of_order_steps() == 1);
}

TEST_CASE("supervisor: journal failure is a high-priority technical alarm appended to the batch", "[safety]") {
  Supervisor s(SafetyConfig{}, setup());
  s.step(healthy(), 0.0);
  const auto ts = s.set_journal_fault(true, 0.0, "file is not a database");
  REQUIRE(ts.size() == 1);
  CHECK(ts[0].what == TransitionKind::kRaised);
  CHECK(ts[0].alarm.priority == Priority::kHigh);
  CHECK(ts[0].alarm.kind == AlarmKind::kTechnical);
  CHECK(ts[0].alarm.message ==
        std::string_view("Alarm journal failure \u2014 file is not a database; alarms kept in memory only"));
  s.step(healthy(), 0.001);
  CHECK(s.set_journal_fault(true, 0.001, "again").empty());  // still failed: no second raise
  s.step(healthy(), 0.002);
  const auto cleared = s.set_journal_fault(false, 0.003, "");
  REQUIRE(cleared.size() == 1);
  CHECK(cleared[0].what == TransitionKind::kLatched);
}

TEST_CASE("supervisor: restored alarms come back latched", "[safety]") {
  Supervisor a(SafetyConfig{}, setup());
  SupervisorInput in = healthy();
  in.fs_hat(0) = -0.1;
  a.step(healthy(), 0.0);
  for (int k = 1; k < 20; ++k) a.step(in, k * kDt);
  const Alarm* s = a.model().find(alarm_id(ConditionCode::kSensorFault, "theta_1"));
  REQUIRE(s);
  REQUIRE(s->state == AlarmState::kActive);
  std::vector<Alarm> open;
  for (const Alarm& x : a.model().alarms())
    if (x.open()) open.push_back(x);

  Supervisor b(SafetyConfig{}, setup());
  const auto ts = b.restore(open, 100.0);
  REQUIRE(ts.size() == open.size());
  const Alarm* r = b.model().find(s->id);
  REQUIRE(r);
  CHECK(r->state == AlarmState::kLatched);
  CHECK(r->message == s->message);
  CHECK(r->count == 1);
}

TEST_CASE("supervisor: step() does not allocate", "[safety]") {
  Supervisor s(SafetyConfig{}, setup());
  TopicHealth topics[2];
  std::vector<double> hb(3, 0.0);
  SupervisorInput in = healthy();
  in.topics = topics;
  in.heartbeat_s = hb;
  s.step(in, 0.0);
  ptsurg::support::AllocScope scope;
  std::size_t transitions = 0;
  for (int k = 1; k < 20000; ++k) {
    const double t = k * kDt;
    in = healthy();
    in.topics = topics;
    in.heartbeat_s = hb;
    if (k % 2000 == 0) hb[2] = t;  // the controller beats rarely: lost / back
    hb[0] = hb[1] = t;
    topics[0].age_s = k % 3000 == 0 ? 1.0 : 0.001;
    topics[1].deadline_misses += k % 4000 == 0 ? 1 : 0;
    in.fs_hat(0) = (k / 1000) % 2 ? -0.1 : 0.0;  // sensor jumps on and off
    in.fa_hat(1) = 0.1 * std::sin(0.001 * k);
    in.saturated = {(k / 700) % 2 == 1, false};
    in.reference_step = k % 5000 == 0;
    if (k == 7000) in.e_y(0) = kNaN;
    transitions += s.step(in, t).size();
    if (k % 3333 == 0) s.pause_audio(t);
    if (k % 2500 == 0) s.acknowledge(alarm_id(ConditionCode::kSensorFault, "theta_1"), t);
  }
  const auto counts = scope.stop();
  INFO("transitions: " << transitions);
  CHECK(transitions > 20);
  if (ptsurg::support::alloc_counting_available()) CHECK(counts.total() == 0);
  CHECK(s.model().dropped_transitions() == 0);
}

TEST_CASE("supervisor: bad config or setup is refused with the dotted key", "[safety]") {
  SafetyConfig c;
  c.sensor_fault.threshold_rad = -1.0;
  try {
    Supervisor s(c, setup());
    FAIL("accepted");
  } catch (const ConfigError& e) {
    CHECK(e.key() == "safety.sensor_fault.threshold_rad");
  }
  SupervisorSetup bad = setup();
  bad.observer_tp_s = 0.0;
  CHECK_THROWS_AS(Supervisor(SafetyConfig{}, bad), ConfigError);
  bad = setup();
  bad.services = {"plant", "plant"};
  CHECK_THROWS_AS(Supervisor(SafetyConfig{}, bad), std::invalid_argument);
}

TEST_CASE("supervisor: while the plant is held its consequences raise nothing, causes still do", "[safety]") {
  // The same run twice: the controller's command saturated from 1 s, a reference
  // step at 1.2 s that θ̂ never follows, a delay-bound violation at 1.5 s and a
  // sensor jump at 2 s. Held from 0.9 s, the saturation and the tracking deadline
  // are consequences of the hold (the held plant ignores the command and does not
  // track); the delay bound and the sensor fault are causes and still raise.
  auto run = [](bool held) {
    Supervisor s(SafetyConfig{}, setup());
    Recorder rec;
    for (int k = 0; k < 3000; ++k) {
      const double t = k * kDt;
      SupervisorInput in = healthy();
      in.plant_held = held && t >= 0.9;
      in.saturated = {t >= 1.0, t >= 1.0};
      in.reference_step = k == 1200;
      if (t >= 1.2) in.r_rad = Vec2(0.9, 0.9);
      TopicHealth topics[2];
      topics[0].age_s = k == 1500 ? 0.4 : 0.001;
      topics[1].age_s = 0.001;
      in.topics = topics;
      if (t >= 2.0) in.fs_hat(0) = 0.3;  // ξ̂_fs of joint 1 jumps
      rec.add(s.step(in, t));
    }
    return rec;
  };
  const Recorder free = run(false), held = run(true);
  // Not held: every one of them raises (the run is a valid probe).
  REQUIRE(free.first(ConditionCode::kSaturationPersistent, "theta_1") != nullptr);
  REQUIRE(free.first(ConditionCode::kPtDeadlineMissed, "tracking_error") != nullptr);
  REQUIRE(free.first(ConditionCode::kDelayBoundExceeded, "JointMeasurement") != nullptr);
  REQUIRE(free.first(ConditionCode::kSensorFault, "theta_1") != nullptr);
  // Held: the consequences are not alarms, the causes are.
  CHECK(held.count(ConditionCode::kSaturationPersistent) == 0);
  CHECK(held.first(ConditionCode::kPtDeadlineMissed, "tracking_error") == nullptr);
  CHECK(held.first(ConditionCode::kDelayBoundExceeded, "JointMeasurement") != nullptr);
  CHECK(held.first(ConditionCode::kSensorFault, "theta_1") != nullptr);
}

TEST_CASE("supervisor: a tracking check pending when the hold begins is dropped, not judged after RESUME",
          "[safety]") {
  // A reference step at 0.5 s (T_p,c = 0.2 s), held from 0.6 s to 1.0 s, θ̂ never at r:
  // without the hold the check at 0.7 s fails; with it the check is dropped, and the
  // first samples after the RESUME do not judge it late.
  auto tracking_alarm = [](bool hold) {
    Supervisor s(SafetyConfig{}, setup());
    Recorder rec;
    for (int k = 0; k < 1500; ++k) {
      const double t = k * kDt;
      SupervisorInput in = healthy();
      in.reference_step = k == 500;
      if (t >= 0.5) in.r_rad(1) = 0.8;
      in.plant_held = hold && t >= 0.6 && t < 1.0;
      rec.add(s.step(in, t));
    }
    return rec.first(ConditionCode::kPtDeadlineMissed, "tracking_error") != nullptr;
  };
  CHECK(tracking_alarm(false));
  CHECK_FALSE(tracking_alarm(true));
}
