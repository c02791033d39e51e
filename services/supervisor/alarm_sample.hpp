#pragma once
// The Alarm topic's samples from the alarm model's transitions, their names for
// consoles, and the check of an operator request (AlarmAck). Shared by the
// supervisor service (publishes) and `ptsurg alarms` (shows, sends requests).
//
// Inputs:  core::safety::AlarmTransition (core/safety/alarm.hpp), the loop step k
// Outputs: idl::Alarm (idl/alarm.idl)

#include "core/safety/alarm.hpp"
#include "idl/alarm.h"

#include <string>

namespace ptsurg::services {

/// The sample of one transition: the alarm after it, stamped with step k and t_s.
idl::Alarm to_sample(const core::safety::AlarmTransition& transition, std::uint64_t k);

const char* to_string(idl::AlarmPriority p);  ///< "low" | "medium" | "high"
const char* to_string(idl::AlarmState s);     ///< "cleared" | "active" | "latched" | "acknowledged"
const char* to_string(idl::AlarmKind k);      ///< "control" | "technical"
const char* to_string(idl::OperatorRequest r);  ///< "acknowledge" | "pause_audio" | "resume"

/// Shown to an operator: active, latched or acknowledged.
inline bool is_open(const idl::Alarm& a) { return a.state() != idl::ALARM_STATE_CLEARED; }

/// Empty for a well-formed request, else why it is refused (unknown request, an
/// acknowledgement without alarm id, no operator named).
std::string check_request(const idl::AlarmAck& request);

}  // namespace ptsurg::services
