#pragma once
// The alarm state machine after IEC 60601-1-8, one slot per (condition code,
// channel), registered at construction. Detectors report condition edges; the
// model turns them into alarm transitions:
//
//   condition  cleared ──raise──▶ active ──clear──▶ latched   (high priority)
//                 ▲                 │    └─clear──▶ cleared   (medium, low)
//                 │               ack│
//                 │                 ▼
//                 └────clear──── acknowledged
//              latched ──ack──▶ cleared;   latched ──raise──▶ active (new episode)
//
//   escalation    a medium alarm still active (unacknowledged) escalate_after_s after
//                 it was raised becomes high priority (and then latches); the
//                 escalation re-enables its audio
//   audio paused  pause_audio(t) silences every audible alarm until t + audio_pause_s;
//                 the pause expires by itself (kAudioResumed); a condition raised
//                 after the pause, or re-raised, is audible
//   restart       restore() brings back journaled alarms: active or latched ones come
//                 back latched (the supervisor cannot know whether the condition ended
//                 while it was down), acknowledged ones come back cleared (a persisting
//                 condition is raised again by its detector)
//
// Per-sample calls (raise, refresh, clear, tick, acknowledge, pause_audio) do not
// allocate: the transition buffer is reserved when slots are added.

#include "core/common.hpp"
#include "core/safety/alarm.hpp"

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace ptsurg::core::safety {

struct AlarmModelConfig {
  /// A medium alarm active and unacknowledged this long becomes high priority; 0 = never.
  double escalate_after_s = 10.0;
  /// Duration of the audio-paused state (IEC 60601-1-8 limits it; here (0, 600] s).
  double audio_pause_s = 120.0;

  void validate(const std::string& prefix = "safety.alarms") const;
};

class AlarmModel {
 public:
  explicit AlarmModel(const AlarmModelConfig& config);

  /// Registers a condition (construction time: allocates). Returns its slot.
  /// Throws std::invalid_argument for a duplicate (code, channel) or an id collision.
  std::size_t add(ConditionCode code, std::string_view channel, AlarmKind kind, Priority priority);
  std::size_t add(ConditionCode code, std::string_view channel) {
    return add(code, channel, kind_of(code), priority_of(code));
  }

  /// Starts a new batch of transitions (the supervisor calls it once per step).
  void begin_batch() { transitions_.clear(); }

  // ---- condition edges from the detectors (no allocation) ----
  /// The condition became present at t_s (estimated onset onset_s ≤ t_s).
  void raise(std::size_t slot, double t_s, double onset_s, double value, std::string_view message);
  /// The condition is still present: last_s = t_s, value = signed peak. No transition.
  void refresh(std::size_t slot, double t_s, double value);
  /// The condition is gone.
  void clear(std::size_t slot, double t_s);
  /// Escalation and audio-pause expiry at t_s.
  void tick(double t_s);

  // ---- operator ----
  /// Acknowledges the alarm with this id; false if it is not active or latched.
  bool acknowledge(AlarmId id, double t_s);
  /// Pauses the audio of every audible alarm; returns how many were paused.
  std::size_t pause_audio(double t_s);

  // ---- restart ----
  /// Restores a journaled alarm into its slot (matched by id); false if unknown.
  bool restore(const Alarm& saved, double t_s);

  std::span<const AlarmTransition> transitions() const { return transitions_; }
  std::span<const Alarm> alarms() const { return alarms_; }
  const Alarm& alarm(std::size_t slot) const { return alarms_[slot]; }
  const Alarm* find(AlarmId id) const;
  std::size_t size() const { return alarms_.size(); }
  /// Transitions dropped because the reserved buffer was full (0 unless misused).
  std::size_t dropped_transitions() const { return dropped_; }
  const AlarmModelConfig& config() const { return config_; }

 private:
  void emit(TransitionKind what, AlarmState from, const Alarm& a, double t_s);

  AlarmModelConfig config_;
  std::vector<Alarm> alarms_;
  std::vector<AlarmTransition> transitions_;
  std::size_t dropped_ = 0;
};

}  // namespace ptsurg::core::safety
