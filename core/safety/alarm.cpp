#include "core/safety/alarm.hpp"

#include <array>
#include <charconv>

namespace ptsurg::core::safety {

AlarmId alarm_id(ConditionCode code, std::string_view channel) {
  // FNV-1a, 32 bit (offset basis 2166136261, prime 16777619) over "<code>:<channel>".
  std::array<char, 8> digits{};
  const auto res = std::to_chars(digits.data(), digits.data() + digits.size(),
                                 static_cast<unsigned>(code));
  std::uint32_t h = 2166136261u;
  auto mix = [&h](char c) {
    h ^= static_cast<unsigned char>(c);
    h *= 16777619u;
  };
  for (const char* p = digits.data(); p != res.ptr; ++p) mix(*p);
  mix(':');
  for (const char c : channel) mix(c);
  return h;
}

std::string_view to_string(Priority p) {
  switch (p) {
    case Priority::kLow: return "low";
    case Priority::kMedium: return "medium";
    case Priority::kHigh: return "high";
  }
  return "?";
}

std::string_view to_string(AlarmKind k) {
  switch (k) {
    case AlarmKind::kControl: return "control";
    case AlarmKind::kTechnical: return "technical";
  }
  return "?";
}

std::string_view to_string(AlarmState s) {
  switch (s) {
    case AlarmState::kCleared: return "cleared";
    case AlarmState::kActive: return "active";
    case AlarmState::kLatched: return "latched";
    case AlarmState::kAcknowledged: return "acknowledged";
  }
  return "?";
}

std::string_view to_string(ConditionCode c) {
  switch (c) {
    case ConditionCode::kSensorFault: return "sensor_fault";
    case ConditionCode::kActuatorFault: return "actuator_fault";
    case ConditionCode::kPtDeadlineMissed: return "pt_deadline_missed";
    case ConditionCode::kDelayBoundExceeded: return "delay_bound_exceeded";
    case ConditionCode::kDelayBoundRepeated: return "delay_bound_repeated";
    case ConditionCode::kServiceLost: return "service_lost";
    case ConditionCode::kServiceNeverAppeared: return "service_never_appeared";
    case ConditionCode::kSaturationPersistent: return "saturation_persistent";
    case ConditionCode::kInvalidData: return "invalid_data";
    case ConditionCode::kJournalFailure: return "journal_failure";
  }
  return "?";
}

std::string_view to_string(TransitionKind k) {
  switch (k) {
    case TransitionKind::kRaised: return "raised";
    case TransitionKind::kLatched: return "latched";
    case TransitionKind::kCleared: return "cleared";
    case TransitionKind::kAcknowledged: return "acknowledged";
    case TransitionKind::kEscalated: return "escalated";
    case TransitionKind::kAudioPaused: return "audio_paused";
    case TransitionKind::kAudioResumed: return "audio_resumed";
    case TransitionKind::kRestored: return "restored";
  }
  return "?";
}

std::optional<Priority> priority_from_string(std::string_view s) {
  for (auto p : {Priority::kLow, Priority::kMedium, Priority::kHigh})
    if (to_string(p) == s) return p;
  return std::nullopt;
}

std::optional<AlarmKind> kind_from_string(std::string_view s) {
  for (auto k : {AlarmKind::kControl, AlarmKind::kTechnical})
    if (to_string(k) == s) return k;
  return std::nullopt;
}

std::optional<AlarmState> state_from_string(std::string_view s) {
  for (auto st : {AlarmState::kCleared, AlarmState::kActive, AlarmState::kLatched,
                  AlarmState::kAcknowledged})
    if (to_string(st) == s) return st;
  return std::nullopt;
}

std::optional<ConditionCode> code_from_number(int code) {
  for (auto c : {ConditionCode::kSensorFault, ConditionCode::kActuatorFault,
                 ConditionCode::kPtDeadlineMissed, ConditionCode::kDelayBoundExceeded,
                 ConditionCode::kDelayBoundRepeated, ConditionCode::kServiceLost,
                 ConditionCode::kServiceNeverAppeared, ConditionCode::kSaturationPersistent,
                 ConditionCode::kInvalidData, ConditionCode::kJournalFailure})
    if (static_cast<int>(c) == code) return c;
  return std::nullopt;
}

AlarmKind kind_of(ConditionCode c) {
  switch (c) {
    case ConditionCode::kSensorFault:
    case ConditionCode::kActuatorFault:
    case ConditionCode::kPtDeadlineMissed:
      return AlarmKind::kControl;
    default:
      return AlarmKind::kTechnical;
  }
}

Priority priority_of(ConditionCode c) {
  switch (c) {
    case ConditionCode::kSensorFault:           // the robot is not where the reading says
    case ConditionCode::kDelayBoundRepeated:    // the stability guarantee is void: safe hold
    case ConditionCode::kServiceLost:           // the loop is open
    case ConditionCode::kServiceNeverAppeared:  // the loop never closed
    case ConditionCode::kJournalFailure:        // alarms are no longer durable
      return Priority::kHigh;
    case ConditionCode::kActuatorFault:         // estimated and compensated by the controller
    case ConditionCode::kPtDeadlineMissed:      // convergence promise broken, loop still closed
    case ConditionCode::kDelayBoundExceeded:    // one violation: the guarantee is in doubt
    case ConditionCode::kSaturationPersistent:  // the command cannot be delivered
      return Priority::kMedium;
    case ConditionCode::kInvalidData:           // a sample dropped, the last good one is used
      return Priority::kLow;
  }
  return Priority::kHigh;
}

}  // namespace ptsurg::core::safety
