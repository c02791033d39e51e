// The safety interlock (core/loop/safety_interlock.hpp): which alarms command a
// HOLD (delay_bound_repeated on any topic, service_lost of the controller or the
// estimator; not the plant's, not a fault alarm), once per hold, retried when it
// could not be sent, again after a restart with a hold alarm open; and every
// RESUME blocker — an unacknowledged hold alarm, a hold condition still present, a
// plant not held, a controller not commanding — and the grant that re-arms HOLD.

#include "core/loop/safety_interlock.hpp"

#include <catch2/catch.hpp>

#include <string>
#include <vector>

using namespace ptsurg::core;
using loop::SafetyInterlock;
using safety::Alarm;
using safety::AlarmState;
using safety::AlarmTransition;
using safety::ConditionCode;
using safety::TransitionKind;

namespace {

Alarm alarm(ConditionCode code, const std::string& channel, AlarmState state = AlarmState::kActive,
            bool present = true) {
  Alarm a;
  a.code = code;
  a.channel.assign(channel);
  a.id = safety::alarm_id(code, channel);
  a.state = state;
  a.condition_present = present;
  a.message.assign("alarm on " + channel);
  return a;
}

AlarmTransition raised(const Alarm& a) {
  AlarmTransition t;
  t.what = TransitionKind::kRaised;
  t.to = a.state;
  t.alarm = a;
  return t;
}

}  // namespace

TEST_CASE("interlock: each alarm that calls for a hold, and none other", "[loop][interlock]") {
  CHECK(loop::calls_for_hold(alarm(ConditionCode::kDelayBoundRepeated, "ActuatorCommand")));
  CHECK(loop::calls_for_hold(alarm(ConditionCode::kDelayBoundRepeated, "JointMeasurement")));
  CHECK(loop::calls_for_hold(alarm(ConditionCode::kServiceLost, "controller")));
  CHECK(loop::calls_for_hold(alarm(ConditionCode::kServiceLost, "estimator")));
  CHECK_FALSE(loop::calls_for_hold(alarm(ConditionCode::kServiceLost, "plant")));
  CHECK_FALSE(loop::calls_for_hold(alarm(ConditionCode::kDelayBoundExceeded, "ActuatorCommand")));
  CHECK_FALSE(loop::calls_for_hold(alarm(ConditionCode::kServiceNeverAppeared, "controller")));
  CHECK_FALSE(loop::calls_for_hold(alarm(ConditionCode::kSensorFault, "theta_1")));
  CHECK_FALSE(loop::calls_for_hold(alarm(ConditionCode::kActuatorFault, "theta_2")));
  CHECK_FALSE(loop::calls_for_hold(alarm(ConditionCode::kSaturationPersistent, "theta_1")));
}

TEST_CASE("interlock: a hold-causing raise commands HOLD once per hold, with its cause", "[loop][interlock]") {
  SafetyInterlock lock;
  const Alarm fault = alarm(ConditionCode::kSensorFault, "theta_1");
  const Alarm lost = alarm(ConditionCode::kServiceLost, "controller");
  const Alarm repeated = alarm(ConditionCode::kDelayBoundRepeated, "ActuatorCommand");
  const std::vector<AlarmTransition> batch = {raised(fault), raised(lost), raised(repeated)};
  const auto hold = lock.on_transitions(batch);
  REQUIRE(hold);
  CHECK(hold->cause == lost.id);
  CHECK(hold->reason == "alarm on controller");
  CHECK(lock.hold_sent());
  // A second hold-causing raise while the hold stands: nothing more.
  CHECK_FALSE(lock.on_transitions(std::vector<AlarmTransition>{raised(repeated)}));
  // A transition that is not a raise never commands a hold.
  SafetyInterlock fresh;
  AlarmTransition ack = raised(lost);
  ack.what = TransitionKind::kAcknowledged;
  CHECK_FALSE(fresh.on_transitions(std::vector<AlarmTransition>{ack}));
  CHECK_FALSE(fresh.on_transitions(std::vector<AlarmTransition>{raised(fault)}));
  // Not sent: the next raise retries.
  lock.hold_not_sent();
  const auto retry = lock.on_transitions(std::vector<AlarmTransition>{raised(repeated)});
  REQUIRE(retry);
  CHECK(retry->cause == repeated.id);
}

TEST_CASE("interlock: after a restart an open hold alarm commands HOLD again", "[loop][interlock]") {
  SafetyInterlock lock;
  const std::vector<Alarm> none = {alarm(ConditionCode::kSensorFault, "theta_2", AlarmState::kLatched)};
  CHECK_FALSE(lock.on_restore(none));
  const std::vector<Alarm> open = {
      alarm(ConditionCode::kSensorFault, "theta_2", AlarmState::kLatched),
      alarm(ConditionCode::kDelayBoundRepeated, "JointMeasurement", AlarmState::kAcknowledged, false)};
  const auto hold = lock.on_restore(open);
  REQUIRE(hold);
  CHECK(hold->cause == open[1].id);
  CHECK(hold->reason.find("restored after a supervisor restart") == 0);
  CHECK_FALSE(lock.on_restore(open));  // once
  // A cleared hold alarm is not open.
  SafetyInterlock other;
  CHECK_FALSE(other.on_restore(std::vector<Alarm>{alarm(ConditionCode::kServiceLost, "estimator", AlarmState::kCleared)}));
}

TEST_CASE("interlock: RESUME is refused while a hold alarm is not acknowledged or still present", "[loop][interlock]") {
  SafetyInterlock lock;
  const std::vector<AlarmTransition> r = {raised(alarm(ConditionCode::kServiceLost, "controller"))};
  REQUIRE(lock.on_transitions(r));

  for (AlarmState unacked : {AlarmState::kActive, AlarmState::kLatched}) {
    const std::vector<Alarm> alarms = {alarm(ConditionCode::kServiceLost, "controller", unacked, false)};
    const auto d = lock.resume(alarms, true, true, 2.0);
    CHECK_FALSE(d.granted);
    CHECK(d.refusal == "RESUME refused: service_lost on controller is not acknowledged");
  }
  const std::vector<Alarm> present = {
      alarm(ConditionCode::kServiceLost, "controller", AlarmState::kAcknowledged, true),
      alarm(ConditionCode::kDelayBoundRepeated, "ActuatorCommand", AlarmState::kActive, false),
      alarm(ConditionCode::kSensorFault, "theta_1", AlarmState::kActive, true)};  // not a hold alarm
  const auto d = lock.resume(present, true, true, 2.0);
  CHECK_FALSE(d.granted);
  CHECK(d.refusal ==
        "RESUME refused: service_lost on controller is still present; delay_bound_repeated on ActuatorCommand is not "
        "acknowledged");
  CHECK(lock.hold_sent());  // a refusal keeps the hold
}

TEST_CASE("interlock: RESUME is refused for a plant not held and for a controller not commanding", "[loop][interlock]") {
  const std::vector<Alarm> clear = {
      alarm(ConditionCode::kServiceLost, "controller", AlarmState::kAcknowledged, false)};
  SafetyInterlock idle;
  auto d = idle.resume(clear, false, true, 2.0);
  CHECK_FALSE(d.granted);
  CHECK(d.refusal == "RESUME refused: the plant is not held");
  // The plant held itself (command deadline) without a HOLD from here: resumable.
  d = idle.resume(clear, true, false, 0.3);
  CHECK_FALSE(d.granted);
  CHECK(d.refusal == "RESUME refused: no ActuatorCommand from the controller in the last 0.3 s");
  CHECK(idle.resume(clear, true, true, 0.3).granted);
}

TEST_CASE("interlock: a granted RESUME re-arms HOLD", "[loop][interlock]") {
  SafetyInterlock lock;
  const Alarm lost = alarm(ConditionCode::kServiceLost, "estimator");
  REQUIRE(lock.on_transitions(std::vector<AlarmTransition>{raised(lost)}));
  const std::vector<Alarm> acked = {alarm(ConditionCode::kServiceLost, "estimator", AlarmState::kAcknowledged, false)};
  // Held by our HOLD even if the plant's report has not come yet.
  const auto d = lock.resume(acked, false, true, 2.0);
  CHECK(d.granted);
  CHECK(d.refusal.empty());
  CHECK_FALSE(lock.hold_sent());
  CHECK(lock.on_transitions(std::vector<AlarmTransition>{raised(lost)}));
}
