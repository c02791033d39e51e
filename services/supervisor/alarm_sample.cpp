#include "services/supervisor/alarm_sample.hpp"

#include <fmt/format.h>

namespace ptsurg::services {

namespace cs = core::safety;

namespace {

idl::AlarmPriority to_idl(cs::Priority p) {
  switch (p) {
    case cs::Priority::kLow: return idl::ALARM_PRIORITY_LOW;
    case cs::Priority::kMedium: return idl::ALARM_PRIORITY_MEDIUM;
    case cs::Priority::kHigh: return idl::ALARM_PRIORITY_HIGH;
  }
  return idl::ALARM_PRIORITY_HIGH;
}

idl::AlarmState to_idl(cs::AlarmState s) {
  switch (s) {
    case cs::AlarmState::kCleared: return idl::ALARM_STATE_CLEARED;
    case cs::AlarmState::kActive: return idl::ALARM_STATE_ACTIVE;
    case cs::AlarmState::kLatched: return idl::ALARM_STATE_LATCHED;
    case cs::AlarmState::kAcknowledged: return idl::ALARM_STATE_ACKNOWLEDGED;
  }
  return idl::ALARM_STATE_ACTIVE;
}

}  // namespace

idl::Alarm to_sample(const cs::AlarmTransition& tr, std::uint64_t k) {
  const cs::Alarm& a = tr.alarm;
  idl::Alarm s;
  s.alarm_id(a.id);
  s.stamp().k(k);
  s.stamp().t_s(tr.t_s);
  s.code(static_cast<std::uint16_t>(a.code));
  s.code_name(std::string(cs::to_string(a.code)));
  s.channel(std::string(a.channel.view()));
  s.kind(a.kind == cs::AlarmKind::kControl ? idl::ALARM_KIND_CONTROL : idl::ALARM_KIND_TECHNICAL);
  s.priority(to_idl(a.priority));
  s.base_priority(to_idl(a.base_priority));
  s.state(to_idl(a.state));
  s.transition(std::string(cs::to_string(tr.what)));
  s.first_s(a.first_s);
  s.onset_s(a.onset_s);
  s.raised_s(a.raised_s);
  s.last_s(a.last_s);
  s.count(a.count);
  s.value(a.value);
  s.audible(a.audible(tr.t_s));
  s.message(std::string(a.message.view()));
  return s;
}

const char* to_string(idl::AlarmPriority p) {
  switch (p) {
    case idl::ALARM_PRIORITY_LOW: return "low";
    case idl::ALARM_PRIORITY_MEDIUM: return "medium";
    case idl::ALARM_PRIORITY_HIGH: return "high";
  }
  return "?";
}

const char* to_string(idl::AlarmState s) {
  switch (s) {
    case idl::ALARM_STATE_CLEARED: return "cleared";
    case idl::ALARM_STATE_ACTIVE: return "active";
    case idl::ALARM_STATE_LATCHED: return "latched";
    case idl::ALARM_STATE_ACKNOWLEDGED: return "acknowledged";
  }
  return "?";
}

const char* to_string(idl::AlarmKind k) { return k == idl::ALARM_KIND_CONTROL ? "control" : "technical"; }

const char* to_string(idl::OperatorRequest r) {
  switch (r) {
    case idl::OPERATOR_REQUEST_ACKNOWLEDGE: return "acknowledge";
    case idl::OPERATOR_REQUEST_PAUSE_AUDIO: return "pause_audio";
    case idl::OPERATOR_REQUEST_RESUME: return "resume";
  }
  return "?";
}

std::string check_request(const idl::AlarmAck& r) {
  switch (r.request()) {
    case idl::OPERATOR_REQUEST_ACKNOWLEDGE:
      if (r.alarm_id() == 0) return "an acknowledgement names no alarm (alarm_id 0)";
      break;
    case idl::OPERATOR_REQUEST_PAUSE_AUDIO:
    case idl::OPERATOR_REQUEST_RESUME: break;
    default: return fmt::format("unknown request {}", static_cast<int>(r.request()));
  }
  if (r.operator_id().size() == 0) return "the request names no operator";
  return {};
}

}  // namespace ptsurg::services
