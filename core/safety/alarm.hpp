#pragma once
// The alarm vocabulary after IEC 60601-1-8: priority, kind of condition, alarm
// state, condition codes, the alarm record and the transitions the alarm model
// reports. Plain data, copied into every transition: no heap members.
//
// States (AlarmState):
//   cleared       no alarm signal (initial, or after it ended)
//   active        condition present, alarm signal on (audible unless audio paused)
//   latched       condition gone, alarm signal kept until acknowledged (high priority)
//   acknowledged  condition present, acknowledged by an operator: audio off for good,
//                 visual indication stays until the condition ends
//
// The alarm id is stable: FNV-1a (32 bit) of "<numeric code>:<channel>", so the same
// condition on the same channel gets the same id in every run, process and build.

#include "core/safety/fixed_string.hpp"

#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>

namespace ptsurg::core::safety {

enum class Priority : std::uint8_t { kLow = 0, kMedium = 1, kHigh = 2 };

/// IEC 60601-1-8 distinguishes physiological and technical alarm conditions; here the
/// "physiological" side is the controlled process: the robot's motion and its estimates.
enum class AlarmKind : std::uint8_t { kControl, kTechnical };

enum class AlarmState : std::uint8_t { kCleared, kActive, kLatched, kAcknowledged };

/// Condition codes. The numbers are part of the journal and the Alarm topic: never reuse one.
enum class ConditionCode : std::uint16_t {
  kSensorFault = 101,           ///< control: sensor fault isolated on one joint
  kActuatorFault = 102,         ///< control: actuator fault on one joint
  kPtDeadlineMissed = 103,      ///< control: error above its bound at t0 + T_p
  kDelayBoundExceeded = 201,    ///< technical: sample older than d_max, or a deadline miss
  kDelayBoundRepeated = 202,    ///< technical: repeated delay-bound violations (safe hold)
  kServiceLost = 203,           ///< technical: heartbeat timeout
  kServiceNeverAppeared = 204,  ///< technical: no heartbeat within the start-up timeout
  kSaturationPersistent = 205,  ///< technical: actuator saturated for too long
  kInvalidData = 206,           ///< technical: non-finite, out-of-range or out-of-order samples
  kJournalFailure = 207,        ///< technical: the alarm journal cannot be written
};

/// What happened to an alarm in one transition.
enum class TransitionKind : std::uint8_t {
  kRaised,        ///< cleared/latched → active: a new episode (count + 1)
  kLatched,       ///< active → latched: condition gone, high priority keeps the signal
  kCleared,       ///< active/acknowledged → cleared: condition gone
  kAcknowledged,  ///< active → acknowledged, or latched → cleared, by an operator
  kEscalated,     ///< medium → high priority: the condition persisted unacknowledged
  kAudioPaused,   ///< audio paused by an operator (expires by itself)
  kAudioResumed,  ///< the audio pause expired while the alarm was still active
  kRestored,      ///< reloaded from the journal after a restart
};

using AlarmId = std::uint32_t;
using ChannelName = FixedString<40>;
using AlarmMessage = FixedString<200>;

/// FNV-1a 32-bit hash of "<numeric code>:<channel>".
AlarmId alarm_id(ConditionCode code, std::string_view channel);

inline constexpr double kNever = -std::numeric_limits<double>::infinity();

struct Alarm {
  AlarmId id = 0;
  ConditionCode code = ConditionCode::kSensorFault;
  ChannelName channel;        ///< joint ("theta_2"), service ("controller") or topic
  AlarmKind kind = AlarmKind::kControl;
  Priority base_priority = Priority::kLow;  ///< the condition's priority when raised
  Priority priority = Priority::kLow;       ///< current (after escalation)
  AlarmState state = AlarmState::kCleared;
  bool condition_present = false;
  double first_s = std::numeric_limits<double>::quiet_NaN();   ///< first raise ever
  double onset_s = std::numeric_limits<double>::quiet_NaN();   ///< estimated onset of the last episode
  double raised_s = std::numeric_limits<double>::quiet_NaN();  ///< raise time of the last episode
  double last_s = std::numeric_limits<double>::quiet_NaN();    ///< condition last seen present
  std::uint32_t count = 0;                                     ///< episodes raised
  double value = std::numeric_limits<double>::quiet_NaN();     ///< signed peak of the detector signal
  double audio_paused_until_s = kNever;
  AlarmMessage message;       ///< one line a surgeon reads at a glance

  bool audible(double t_s) const { return state == AlarmState::kActive && t_s >= audio_paused_until_s; }
  /// Shown to the operator: active, latched or acknowledged.
  bool open() const { return state != AlarmState::kCleared; }
};

struct AlarmTransition {
  TransitionKind what = TransitionKind::kRaised;
  AlarmState from = AlarmState::kCleared;
  AlarmState to = AlarmState::kCleared;
  double t_s = 0.0;
  Alarm alarm;  ///< the alarm after the transition
};

std::string_view to_string(Priority p);
std::string_view to_string(AlarmKind k);
std::string_view to_string(AlarmState s);
std::string_view to_string(ConditionCode c);
std::string_view to_string(TransitionKind k);
std::optional<Priority> priority_from_string(std::string_view s);
std::optional<AlarmKind> kind_from_string(std::string_view s);
std::optional<AlarmState> state_from_string(std::string_view s);
std::optional<ConditionCode> code_from_number(int code);

/// Kind and priority each condition is raised with (docs/safety.md gives the reasons).
AlarmKind kind_of(ConditionCode c);
Priority priority_of(ConditionCode c);

}  // namespace ptsurg::core::safety
