#pragma once
// The surgeon's side of the supervisor, `ptsurg alarms` over DDS:
//
//   ptsurg alarms --live          joins the domain and shows every open alarm,
//                                 coloured by priority (high red, medium yellow,
//                                 low cyan), with the plant's mode; redrawn in place
//                                 on a terminal. Waits for a supervisor as long as
//                                 it runs; keeps the last state when it goes. Keys: 1–9 acknowledge that row,
//                                 p pause audio, r request RESUME, q quit.
//                                 Not on a terminal (a log, a test): one line per
//                                 alarm change, "ALARM <id> <priority> <state> ...".
//   ptsurg alarms --live --once   waits --timeout-s for the supervisor, prints the
//                                 open alarms once and exits (a late console gets
//                                 them: the Alarm topic is transient-local)
//   ptsurg alarms ack ID          acknowledges alarm ID (8 hex digits, as shown)
//   ptsurg alarms resume          asks the supervisor to lift the safe hold
//   ptsurg alarms pause-audio     pauses the audio of the audible alarms
//
// A request waits for the supervisor's answer: the alarm acknowledged (or cleared),
// the SafetyCommand RESUME, or the refusal's reason (exit 1). No supervisor within
// --timeout-s is exit 1, naming the domain.
//
// Inputs:  ptsurg/alarm, ptsurg/safety_command, ptsurg/heartbeat
// Outputs: ptsurg/alarm_ack (operator requests)

#include "services/common/dds_participant.hpp"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace ptsurg::services::console {

struct ConsoleOptions {
  bool live = false;
  bool once = false;
  double duration_s = 0.0;  ///< --live: stop after this long (0: until q or SIGINT)
  double timeout_s = 5.0;   ///< longest wait for the supervisor / its answer
  std::string operator_id;  ///< default $USER, else "console"
  std::string action;       ///< "", "ack", "resume", "pause-audio"
  std::string alarm_id;     ///< ack: 8 hex digits
  TransportOptions transport{};
  std::string security;     ///< --security DIR|off; empty: $PTSURG_SECURITY (one is required)
};

/// Adds --live/--once/--duration-s/--timeout-s/--operator and the transport options
/// to `alarms`, and its subcommands ack, resume, pause-audio.
void add_console_options(CLI::App& alarms, ConsoleOptions& o);

/// Runs what the options ask for; returns the exit code. Throws std::invalid_argument
/// for a bad alarm id (exit 2 by the caller).
int run_console(ConsoleOptions o);

}  // namespace ptsurg::services::console
