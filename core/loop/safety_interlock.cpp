#include "core/loop/safety_interlock.hpp"

#include <cstdio>

namespace ptsurg::core::loop {

namespace cs = core::safety;

bool calls_for_hold(const cs::Alarm& a) {
  if (a.code == cs::ConditionCode::kDelayBoundRepeated) return true;
  return a.code == cs::ConditionCode::kServiceLost &&
         (a.channel.view() == "controller" || a.channel.view() == "estimator");
}

std::vector<const cs::Alarm*> hold_alarms(std::span<const cs::Alarm> alarms) {
  std::vector<const cs::Alarm*> out;
  for (const cs::Alarm& a : alarms)
    if (a.open() && calls_for_hold(a)) out.push_back(&a);
  return out;
}

std::optional<HoldCommand> SafetyInterlock::on_transitions(std::span<const cs::AlarmTransition> transitions) {
  for (const cs::AlarmTransition& tr : transitions) {
    if (tr.what != cs::TransitionKind::kRaised || !calls_for_hold(tr.alarm) || hold_sent_) continue;
    hold_sent_ = true;
    return HoldCommand{tr.alarm.id, std::string(tr.alarm.message.view())};
  }
  return std::nullopt;
}

std::optional<HoldCommand> SafetyInterlock::on_restore(std::span<const cs::Alarm> alarms) {
  const auto open = hold_alarms(alarms);
  if (open.empty() || hold_sent_) return std::nullopt;
  hold_sent_ = true;
  return HoldCommand{open.front()->id,
                     "restored after a supervisor restart: " + std::string(open.front()->message.view())};
}

ResumeDecision SafetyInterlock::resume(std::span<const cs::Alarm> alarms, bool plant_held, bool controller_commanding,
                                       double command_timeout_s) {
  std::string blockers;
  for (const cs::Alarm* a : hold_alarms(alarms)) {
    const bool unacknowledged = a->state == cs::AlarmState::kActive || a->state == cs::AlarmState::kLatched;
    if (!unacknowledged && !a->condition_present) continue;
    blockers += (blockers.empty() ? "" : "; ") + std::string(cs::to_string(a->code)) + " on " +
                std::string(a->channel.view()) + " is " + (unacknowledged ? "not acknowledged" : "still present");
  }
  if (!blockers.empty()) return {false, "RESUME refused: " + blockers};
  if (!hold_sent_ && !plant_held) return {false, "RESUME refused: the plant is not held"};
  if (!controller_commanding) {
    char timeout[32];
    std::snprintf(timeout, sizeof timeout, "%g", command_timeout_s);
    return {false, std::string("RESUME refused: no ActuatorCommand from the controller in the last ") + timeout + " s"};
  }
  hold_sent_ = false;
  return {true, {}};
}

}  // namespace ptsurg::core::loop
