#pragma once
// The safety interlock: when the supervisor commands the plant into a safe hold,
// and when an operator's RESUME may lift it (docs/safety.md §7). Pure logic, the
// one place of this policy: the supervisor service (services/supervisor) and the
// single-process loop (core/sim/simulator.cpp, through SupervisorStage) both ask it.
//
// HOLD: the raise (or the restore after a supervisor restart) of an alarm that calls
// for a hold — delay_bound_repeated on any topic (the stability guarantee is void),
// service_lost of the controller or of the estimator (nobody computes a command) —
// commands HOLD, once per hold: a second hold-causing raise while the HOLD stands
// commands nothing more. A HOLD that could not be sent is retried on the next raise
// (hold_not_sent()).
//
// RESUME is granted only when
//   1. every open hold-causing alarm is acknowledged and its condition is gone,
//   2. the plant is held (a HOLD was sent, or the plant reports a hold mode), and
//   3. the controller is commanding again (an ActuatorCommand within the service
//      timeout: the plant may have held itself on a missed command deadline).
// Otherwise the answer names every reason, in that order of checks (the first
// failing check decides; check 1 lists each blocking alarm).
//
// Inputs:  alarm transitions, the alarm model's alarms, the plant's hold state,
//          whether the controller is commanding
// Outputs: HOLD commands (with their cause), RESUME decisions

#include "core/safety/alarm.hpp"

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ptsurg::core::loop {

/// The alarms whose raise commands a safe hold (docs/safety.md).
bool calls_for_hold(const safety::Alarm& alarm);

struct HoldCommand {
  safety::AlarmId cause = 0;  ///< the alarm that called for it
  std::string reason;         ///< its message (or "restored after a supervisor restart: …")
};

struct ResumeDecision {
  bool granted = false;
  std::string refusal;  ///< why not ("RESUME refused: …"), empty if granted
};

class SafetyInterlock {
 public:
  /// The HOLD called for by this batch of transitions, if any (at most one per hold).
  std::optional<HoldCommand> on_transitions(std::span<const safety::AlarmTransition> transitions);
  /// After a supervisor restart: the HOLD called for by an open hold-causing alarm
  /// in `alarms` (the reloaded journal), if none was sent yet.
  std::optional<HoldCommand> on_restore(std::span<const safety::Alarm> alarms);
  /// The HOLD of on_transitions / on_restore could not be sent: the next raise retries.
  void hold_not_sent() { hold_sent_ = false; }

  /// An operator's RESUME. plant_held: the plant reports a hold mode.
  /// controller_commanding: the controller's commands arrive (within its timeout);
  /// command_timeout_s names that timeout in the refusal.
  ResumeDecision resume(std::span<const safety::Alarm> alarms, bool plant_held, bool controller_commanding,
                        double command_timeout_s);

  bool hold_sent() const { return hold_sent_; }
  void reset() { hold_sent_ = false; }

 private:
  bool hold_sent_ = false;
};

/// The open alarms of `alarms` that call for a hold.
std::vector<const safety::Alarm*> hold_alarms(std::span<const safety::Alarm> alarms);

}  // namespace ptsurg::core::loop
