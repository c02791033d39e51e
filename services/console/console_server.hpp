#pragma once
// `ptsurg console`: the surgeon's console in a browser (docs/console.md).
//
//   ptsurg console [--listen 127.0.0.1:8080] [--domain N] [--profile P] [--qos-file F]
//                  [--scenario FILE] [--insecure] [--duration-s S]
//
// One DDS participant (the console identity, "ptsurg_console") whatever the number
// of browsers; an HTTP server (cpp-httplib) serving the page of web/console/, the
// Debian-installed dygraphs (/usr/share/javascript/dygraphs, no CDN) and:
//
//   GET  /api/state        the state as JSON (console_state.hpp: snapshot)
//   GET  /api/events       Server-Sent Events: "state" on every change (at least
//                          every 250 ms), "points" (new plot rows) every 100 ms; a
//                          new stream starts with the state and the kept history
//   POST /api/ack          {"id": "0a1b2c3d", "operator": "name"}
//   POST /api/pause-audio  {"operator": "name"}
//   POST /api/resume       {"operator": "name"}
//
// An action needs the token printed at start (header X-Ptsurg-Token; the URL
// printed carries it as ?token=, as Jupyter does) and an Origin header naming this
// server (so that a foreign page cannot post); it is sent as an AlarmAck with the
// operator's name, which the supervisor journals. The answer is the supervisor's:
// the alarm acknowledged, the RESUME granted, or its refusal's reason. A refused
// action changes nothing: 401 no/wrong token, 403 wrong or missing Origin, 400 bad
// body, 404 alarm not open, 503 no supervisor, 409 the supervisor refused, 504 no
// answer in time.
//
// Binds 127.0.0.1 by default; another address needs --insecure (logged): there is
// no TLS yet.
//
// Inputs:  ptsurg/alarm, ptsurg/safety_command, ptsurg/heartbeat, ptsurg/tap/*
// Outputs: ptsurg/alarm_ack (operator requests)

#include "services/common/dds_participant.hpp"

#include <CLI/CLI.hpp>

#include <string>

namespace ptsurg::services::console {

struct WebConsoleOptions {
  std::string listen = "127.0.0.1:8080";  ///< HOST:PORT; port 0 picks a free one
  bool insecure = false;                  ///< allow a non-loopback HOST without TLS
  std::string scenario_file;              ///< thresholds, saturation, T_p (default: built-in defaults)
  std::string web_dir;                    ///< the page; default next to the binary or in the source tree
  std::string dygraphs_dir = "/usr/share/javascript/dygraphs";
  double duration_s = 0.0;                ///< stop after this long (0: until SIGINT/SIGTERM)
  double timeout_s = 5.0;                 ///< longest wait for the supervisor's answer to an action
  TransportOptions transport{};
  std::string security;  ///< --security DIR|off; empty: $PTSURG_SECURITY (one is required)
};

/// Adds the `console` subcommand.
CLI::App* add_web_console_subcommand(CLI::App& app, WebConsoleOptions& o);

/// Runs it; returns the exit code. Throws std::invalid_argument for bad options
/// (exit 2 by the caller).
int run_web_console(WebConsoleOptions o);

}  // namespace ptsurg::services::console
