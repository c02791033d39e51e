#pragma once
// `ptsurg run SCENARIO [--clock lockstep|realtime] [--domain N] --out DIR`: the
// four-process loop (launcher.hpp), written out exactly as `ptsurg sim` writes a
// run (cli/run_outputs.hpp, cli/plots.hpp, cli/staged_output.hpp): trace.csv,
// metrics.json (plus a "dds" member: clock, QoS, services, realtime figures),
// scenario.yaml, the plots, and logs/ with each service's log.
//
// Secured by default: without --security or $PTSURG_SECURITY it makes a keystore for
// the run (`ptsurg security init` in a private temporary directory, printed so that a
// console can join with it, removed at the end); `--security off` is a logged warning.
//
// Compiled into the ptsurg executable (services/launcher/CMakeLists.txt), so
// that it can use the cli's output code; cli/main.cpp only registers it.

#include "cli/commands.hpp"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace ptsurg::services::launcher {

struct RunCommandOptions {
  std::string clock = "lockstep";
  int domain = 0;
  std::string profile = "ptsurg_shm";
  std::string qos_file;  ///< empty: $PTSURG_QOS_FILE or deploy/qos/ptsurg_qos.xml
  std::vector<std::string> peers;
  double startup_timeout_s = 20.0;
  double step_timeout_s = 10.0;
  double grace_s = 3.0;
  int rt_priority = 0;
  /// --security DIR|off; empty: $PTSURG_SECURITY, else a keystore made for this run
  /// (secure by default, docs/security.md).
  std::string security;
};

/// Adds the `run` subcommand; `add_common` adds the options it shares with
/// `ptsurg sim` (SCENARIO, --set, --out, --force, --no-plots).
CLI::App* add_run_subcommand(CLI::App& app, cli::RunOptions& common, RunCommandOptions& o,
                             void (*add_common)(CLI::App&, cli::RunOptions&));

/// Runs it; exit code 0, or throws (LaunchError naming the failing service →
/// std::runtime_error, exit 1; config errors → exit 2 as for `ptsurg sim`).
int run_run(const cli::RunOptions& common, const RunCommandOptions& o);

}  // namespace ptsurg::services::launcher
