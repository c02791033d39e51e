// `ptsurg`: the command line of the continuum-robot control service.
//
// Exit codes: 0 success, 1 unexpected failure (e.g. a write error), 2 bad input
// (command line, scenario file, --set, --out), 3 the simulation diverged.
// Every error is one line on stderr starting with "ptsurg: error: ".

#include "cli/commands.hpp"
#include "cli/staged_output.hpp"
#include "config/scenario_loader.hpp"
#include "core/common.hpp"
#include "core/sim/simulator.hpp"
#include "cli/alarm_history.hpp"
#include "security/keystore.hpp"
#ifdef PTSURG_WITH_DDS
#include "services/launcher/run_command.hpp"
#include "services/supervisor/alarms_console.hpp"
#include "services/console/console_server.hpp"
#endif

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cstdio>
#include <string>

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitDiverged = 3;

/// One line: newlines of a multi-line message become "; ".
std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  std::string out;
  for (char c : s) {
    if (c == '\n')
      out += "; ";
    else
      out += c;
  }
  return out;
}

int fail(int code, const std::string& message) {
  std::fprintf(stderr, "ptsurg: error: %s\n", one_line(message).c_str());
  return code;
}

const char* const kOutputHelp =
    "Output directory to create. Its parent must be an existing, writable directory; DIR must "
    "not exist unless --force is given. Everything is written into a hidden staging directory "
    "beside DIR and moved into place only when the run succeeds: on any error DIR is left "
    "untouched.";

void add_run_options(CLI::App& cmd, ptsurg::cli::RunOptions& o) {
  cmd.add_option("scenario", o.scenario_file, "Scenario file (YAML), e.g. deploy/scenarios/step.yaml")
      ->required()
      ->type_name("SCENARIO");
  cmd.add_option("--set", o.overrides,
                 "Override one scenario key, path.to.key=VALUE (VALUE is YAML: 0.2, smc, [5, 5], "
                 "{tp_s: 0.2}); list entries as key[i] or key.i; repeatable, applied in order")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  cmd.add_option("--out", o.out_dir, kOutputHelp)->required()->type_name("DIR");
  cmd.add_flag("--force", o.force,
               "Replace an existing DIR: atomically, and only after the run succeeded. DIR must be "
               "empty or an earlier ptsurg output (holding metrics.json or comparison.json)");
  cmd.add_flag_callback(
      "--no-plots", [&o] { o.plots = false; }, "Do not draw the PNG plots (plots.gp is still written)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ptsurg - prescribed-time fault-tolerant control of a two-segment tendon-driven continuum "
      "robot.\nExit codes: 0 ok, 1 unexpected failure, 2 bad input, 3 simulation diverged.",
      "ptsurg"};
  app.set_version_flag("--version", std::string("ptsurg ") + PTSURG_VERSION);
  app.require_subcommand(1);

  ptsurg::cli::RunOptions sim_opts, compare_opts;
  std::string controller;

  CLI::App* sim = app.add_subcommand(
      "sim",
      "Run one closed-loop simulation; write DIR/trace.csv, metrics.json, scenario.yaml and the "
      "PNG plots (tracking, error, control, states, sensor_fault).");
  add_run_options(*sim, sim_opts);
  sim->add_option("--controller", controller,
                  "Controller to run: ptftc, smc or pid (default: the scenario's controller.kind; "
                  "applied after every --set)")
      ->type_name("NAME");

  CLI::App* compare = app.add_subcommand(
      "compare",
      "Run ptftc, smc and pid on identical conditions; write DIR/<controller>/..., "
      "DIR/comparison.json and comparison plots; print a side-by-side table.");
  add_run_options(*compare, compare_opts);
  compare->add_flag("--baselines-observer", compare_opts.baselines_observer,
                    "Feed smc and pid the observer's estimate (theta_hat, theta_dot_hat) instead of "
                    "the measurement, so the comparison isolates the control law");

  ptsurg::cli::TuneCliOptions tune_opts;
  CLI::App* tune = app.add_subcommand(
      "tune",
      "Tune a baseline's gains on the scenario (its own faults and delays) by a bounded "
      "coordinate search minimising J = ISE(theta - r) + w_u int |u_s|^2 dt, diverged runs "
      "penalised; print the gains as YAML and write them to --out FILE.");
  tune->add_option("scenario", tune_opts.scenario_file, "Scenario file (YAML)")->required()->type_name("SCENARIO");
  tune->add_option("--controller", tune_opts.controller, "Baseline to tune: smc or pid")
      ->required()
      ->type_name("NAME");
  tune->add_option("--set", tune_opts.overrides, "Override one scenario key before tuning (as for sim)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  tune->add_option("--out", tune_opts.out_file, "Write the gains (YAML fragment) to FILE")->type_name("FILE");
  tune->add_flag("--force", tune_opts.force, "Replace an existing FILE");
  tune->add_option("--budget", tune_opts.budget, "Number of simulations, the start included (>= 2; default 40)")
      ->type_name("N");
  tune->add_option("--effort-weight", tune_opts.effort_weight,
                   "w_u of the objective, rad^2 per (N m)^2 (>= 0; default 1e-5)")
      ->type_name("W");

#ifdef PTSURG_WITH_DDS
  ptsurg::cli::RunOptions run_opts;
  ptsurg::services::launcher::RunCommandOptions dds_opts;
  CLI::App* run = ptsurg::services::launcher::add_run_subcommand(app, run_opts, dds_opts, add_run_options);
#endif

  ptsurg::cli::AlarmHistoryOptions history_opts;
  CLI::App* alarms = app.add_subcommand(
      "alarms",
      "The safety supervisor's alarms: --journal FILE lists a journal's history (table, or --json); "
      "--live joins the domain and shows the open alarms; ack ID, resume, pause-audio send an "
      "operator request to the supervisor.");
  alarms->add_option("--journal", history_opts.journal_file, "Alarm journal (SQLite) to list")->type_name("FILE");
  alarms->add_flag("--json", history_opts.json, "With --journal: JSON instead of a table");
#ifdef PTSURG_WITH_DDS
  ptsurg::services::console::ConsoleOptions console_opts;
  ptsurg::services::console::add_console_options(*alarms, console_opts);
  ptsurg::services::console::WebConsoleOptions web_opts;
  CLI::App* web = ptsurg::services::console::add_web_console_subcommand(app, web_opts);
#endif

  // `ptsurg security init DIR | check DIR` (security/keystore.hpp, docs/security.md).
  CLI::App* security = app.add_subcommand(
      "security",
      "DDS-Security keystore: init DIR makes the CAs, one identity per service and tool, the signed "
      "governance and least-privilege permissions; check DIR validates every file.");
  security->require_subcommand(1);
  std::string keystore_dir;
  ptsurg::security::InitOptions init_opts;
  CLI::App* security_init = security->add_subcommand("init", "Create a keystore in DIR (must not exist or be empty)");
  security_init->add_option("dir", keystore_dir, "Keystore directory")->required()->type_name("DIR");
  security_init->add_option("--days", init_opts.validity_days, "Validity of the certificates and permissions")
      ->check(CLI::Range(1, 36500));
  CLI::App* security_check = security->add_subcommand("check", "Validate every identity of the keystore DIR");
  security_check->add_option("dir", keystore_dir, "Keystore directory")->required()->type_name("DIR");

  // CLI11 reports an unknown subcommand as "A subcommand is required": name it.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      known = known || sub->check_name(argv[1]);
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known)
      return fail(kExitBadInput,
                  fmt::format("unknown command '{}' (allowed: {}; see ptsurg --help)", argv[1], names));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(kExitBadInput, fmt::format("{} (see ptsurg --help)", e.what()));
  }

  try {
    if (security_init->parsed()) {
      ptsurg::security::init_keystore(keystore_dir, init_opts);
      std::printf("ptsurg: keystore %s: %zu identities (%s), valid %d days; private keys mode 0600\n",
                  keystore_dir.c_str(), ptsurg::security::identity_names().size(),
                  fmt::format("{}", fmt::join(ptsurg::security::identity_names(), ", ")).c_str(),
                  init_opts.validity_days);
      return 0;
    }
    if (security_check->parsed()) {
      for (const auto& line : ptsurg::security::check_keystore(keystore_dir)) std::printf("%s\n", line.c_str());
      std::printf("ptsurg: keystore %s: ok\n", keystore_dir.c_str());
      return 0;
    }
    if (sim->parsed()) {
      if (!controller.empty() || sim->count("--controller") > 0) sim_opts.controller = controller;
      return ptsurg::cli::run_sim(sim_opts);
    }
#ifdef PTSURG_WITH_DDS
    if (run->parsed()) return ptsurg::services::launcher::run_run(run_opts, dds_opts);
    if (web->parsed()) {
      try {
        return ptsurg::services::console::run_web_console(web_opts);
      } catch (const std::invalid_argument& e) {
        return fail(kExitBadInput, fmt::format("console: {}", e.what()));
      }
    }
#endif
    if (tune->parsed()) return ptsurg::cli::run_tune(tune_opts);
    if (alarms->parsed()) {
      if (!history_opts.journal_file.empty()) return ptsurg::cli::run_alarm_history(history_opts);
#ifdef PTSURG_WITH_DDS
      if (console_opts.live || !console_opts.action.empty()) {
        try {
          return ptsurg::services::console::run_console(console_opts);
        } catch (const std::invalid_argument& e) {
          return fail(kExitBadInput, e.what());
        }
      }
      return fail(kExitBadInput, "alarms: give --journal FILE, --live, or one of ack ID, resume, pause-audio");
#else
      return fail(kExitBadInput, "alarms: this ptsurg was built without DDS: only --journal FILE is available");
#endif
    }
    return ptsurg::cli::run_compare(compare_opts);
  } catch (const ptsurg::cli::UsageError& e) {
    return fail(kExitBadInput, e.what());
  } catch (const ptsurg::security::SecurityError& e) {
    return fail(kExitBadInput, e.what());
  } catch (const ptsurg::config::ScenarioError& e) {
    return fail(kExitBadInput, e.what());
  } catch (const ptsurg::core::ConfigError& e) {  // a block rejected its config at construction
    const auto& file = sim->parsed()    ? sim_opts.scenario_file
                       : tune->parsed() ? tune_opts.scenario_file
                                        : compare_opts.scenario_file;
    return fail(kExitBadInput, fmt::format("{}: {}", file, e.what()));
  } catch (const ptsurg::core::sim::SimulationDiverged& e) {
    return fail(kExitDiverged, fmt::format("simulation diverged: {}", e.what()));
  } catch (const std::exception& e) {
    return fail(kExitFailure, e.what());
  }
}
