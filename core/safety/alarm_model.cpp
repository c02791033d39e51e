#include "core/safety/alarm_model.hpp"

#include "core/common.hpp"

#include <cassert>
#include <cmath>
#include <stdexcept>

namespace ptsurg::core::safety {

void AlarmModelConfig::validate(const std::string& prefix) const {
  check::non_negative(prefix + ".escalate_after_s", escalate_after_s);
  check::finite(prefix + ".audio_pause_s", audio_pause_s);
  if (!(audio_pause_s > 0.0 && audio_pause_s <= 600.0))
    throw ConfigError(prefix + ".audio_pause_s",
                      "must be in (0, 600] s (got " + std::to_string(audio_pause_s) + ")");
}

AlarmModel::AlarmModel(const AlarmModelConfig& config) : config_(config) {
  config_.validate();
}

std::size_t AlarmModel::add(ConditionCode code, std::string_view channel, AlarmKind kind,
                            Priority priority) {
  if (channel.empty() || channel.size() > ChannelName::capacity())
    throw std::invalid_argument("alarm channel name must have 1.." +
                                std::to_string(ChannelName::capacity()) + " bytes: '" +
                                std::string(channel) + "'");
  const AlarmId id = alarm_id(code, channel);
  for (const Alarm& a : alarms_)
    if (a.id == id)
      throw std::invalid_argument("alarm " + std::string(to_string(code)) + " on '" +
                                  std::string(channel) + "' is registered twice (or its id " +
                                  std::to_string(id) + " collides)");
  Alarm a;
  a.id = id;
  a.code = code;
  a.channel.assign(channel);
  a.kind = kind;
  a.base_priority = a.priority = priority;
  alarms_.push_back(a);
  // Per batch a slot makes at most: clear + raise, escalation, audio resume,
  // acknowledgement, restore — reserve for all of them at once.
  transitions_.reserve(6 * alarms_.size() + 8);
  return alarms_.size() - 1;
}

void AlarmModel::emit(TransitionKind what, AlarmState from, const Alarm& a, double t_s) {
  if (transitions_.size() == transitions_.capacity()) {  // never grow on the sample path
    ++dropped_;
    assert(false && "alarm transition buffer full");
    return;
  }
  transitions_.push_back({what, from, a.state, t_s, a});
}

void AlarmModel::raise(std::size_t slot, double t_s, double onset_s, double value,
                       std::string_view message) {
  Alarm& a = alarms_[slot];
  const AlarmState from = a.state;
  if (from == AlarmState::kActive || from == AlarmState::kAcknowledged) {  // already on
    a.condition_present = true;
    refresh(slot, t_s, value);
    return;
  }
  // cleared or latched: a new episode.
  a.condition_present = true;
  a.last_s = t_s;
  a.value = value;
  a.message.assign(message);
  a.state = AlarmState::kActive;
  a.priority = a.base_priority;
  a.count += 1;
  if (std::isnan(a.first_s)) a.first_s = t_s;
  a.onset_s = std::isfinite(onset_s) ? std::min(onset_s, t_s) : t_s;
  a.raised_s = t_s;
  a.audio_paused_until_s = kNever;
  emit(TransitionKind::kRaised, from, a, t_s);
}

void AlarmModel::refresh(std::size_t slot, double t_s, double value) {
  Alarm& a = alarms_[slot];
  if (!a.condition_present) return;
  a.last_s = t_s;
  if (std::isfinite(value) && !(std::abs(value) <= std::abs(a.value))) a.value = value;
}

void AlarmModel::clear(std::size_t slot, double t_s) {
  Alarm& a = alarms_[slot];
  a.condition_present = false;
  const AlarmState from = a.state;
  if (from == AlarmState::kActive) {
    if (a.priority == Priority::kHigh) {
      a.state = AlarmState::kLatched;
      emit(TransitionKind::kLatched, from, a, t_s);
    } else {
      a.state = AlarmState::kCleared;
      a.audio_paused_until_s = kNever;
      emit(TransitionKind::kCleared, from, a, t_s);
    }
  } else if (from == AlarmState::kAcknowledged) {
    a.state = AlarmState::kCleared;
    a.audio_paused_until_s = kNever;
    emit(TransitionKind::kCleared, from, a, t_s);
  }
}

void AlarmModel::tick(double t_s) {
  for (Alarm& a : alarms_) {
    if (a.state == AlarmState::kActive && a.priority == Priority::kMedium &&
        config_.escalate_after_s > 0.0 && t_s - a.raised_s >= config_.escalate_after_s) {
      a.priority = Priority::kHigh;
      a.audio_paused_until_s = kNever;
      emit(TransitionKind::kEscalated, a.state, a, t_s);
    }
    if (a.audio_paused_until_s != kNever && t_s >= a.audio_paused_until_s) {
      a.audio_paused_until_s = kNever;
      if (a.state == AlarmState::kActive || a.state == AlarmState::kLatched)
        emit(TransitionKind::kAudioResumed, a.state, a, t_s);
    }
  }
}

bool AlarmModel::acknowledge(AlarmId id, double t_s) {
  for (Alarm& a : alarms_) {
    if (a.id != id) continue;
    const AlarmState from = a.state;
    if (from == AlarmState::kActive) {
      a.state = AlarmState::kAcknowledged;
    } else if (from == AlarmState::kLatched) {
      a.state = AlarmState::kCleared;
    } else {
      return false;
    }
    a.audio_paused_until_s = kNever;
    emit(TransitionKind::kAcknowledged, from, a, t_s);
    return true;
  }
  return false;
}

std::size_t AlarmModel::pause_audio(double t_s) {
  std::size_t n = 0;
  for (Alarm& a : alarms_) {
    if (!a.audible(t_s)) continue;
    a.audio_paused_until_s = t_s + config_.audio_pause_s;
    emit(TransitionKind::kAudioPaused, a.state, a, t_s);
    ++n;
  }
  return n;
}

bool AlarmModel::restore(const Alarm& saved, double t_s) {
  for (Alarm& a : alarms_) {
    if (a.id != saved.id) continue;
    const AlarmState from = a.state;
    a.count = saved.count;
    a.first_s = saved.first_s;
    a.onset_s = saved.onset_s;
    a.raised_s = saved.raised_s;
    a.last_s = saved.last_s;
    a.value = saved.value;
    a.message = saved.message;
    a.priority = saved.priority;
    a.condition_present = false;
    a.audio_paused_until_s = kNever;
    a.state = (saved.state == AlarmState::kActive || saved.state == AlarmState::kLatched)
                  ? AlarmState::kLatched
                  : AlarmState::kCleared;
    if (a.state == AlarmState::kCleared) a.priority = a.base_priority;
    emit(TransitionKind::kRestored, from, a, t_s);
    return true;
  }
  return false;
}

const Alarm* AlarmModel::find(AlarmId id) const {
  for (const Alarm& a : alarms_)
    if (a.id == id) return &a;
  return nullptr;
}

}  // namespace ptsurg::core::safety
