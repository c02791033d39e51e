#include "services/launcher/run_command.hpp"

#include "cli/plots.hpp"
#include "cli/run_outputs.hpp"
#include "cli/staged_output.hpp"
#include "config/scenario_loader.hpp"
#include "config/scenario_writer.hpp"
#include "core/channels/channels.hpp"
#include "core/observer/pt_observer.hpp"
#include "core/sim/plant.hpp"
#include "core/sim/simulator.hpp"
#include "security/keystore.hpp"
#include "services/launcher/launcher.hpp"

#include <fmt/format.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>

namespace ptsurg::services::launcher {

namespace fs = std::filesystem;

CLI::App* add_run_subcommand(CLI::App& app, cli::RunOptions& common, RunCommandOptions& o,
                             void (*add_common)(CLI::App&, cli::RunOptions&)) {
  CLI::App* run = app.add_subcommand(
      "run",
      "Run the scenario as four DDS services (plant, estimator, controller, supervisor) in separate "
      "processes on this host; write the same DIR/trace.csv, metrics.json, scenario.yaml and plots as "
      "`sim`, plus the services' logs. Lockstep reproduces `sim` exactly.");
  add_common(*run, common);
  run->add_option("--clock", o.clock, "lockstep (deterministic, as fast as possible) or realtime (the plant at 1/dt)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  run->add_option("--domain", o.domain, "DDS domain id of the run")->check(CLI::Range(0, 232));
  run->add_option("--profile", o.profile, "Participant profile: ptsurg_shm (default), ptsurg_udp, ptsurg_test");
  run->add_option("--peer", o.peers, "IPv4 address of another host to discover (repeatable; ptsurg_udp)")
      ->allow_extra_args(false);
  run->add_option("--qos-file", o.qos_file, "Fast DDS XML profiles (default deploy/qos/ptsurg_qos.xml)")
      ->type_name("FILE");
  run->add_option("--startup-timeout-s", o.startup_timeout_s, "Longest wait for every service to be ready")
      ->check(CLI::Range(0.5, 3600.0));
  run->add_option("--step-timeout-s", o.step_timeout_s, "Longest wait for one step of the loop")
      ->check(CLI::Range(0.05, 3600.0));
  run->add_option("--rt-priority", o.rt_priority,
                  "Realtime: run every service with SCHED_FIFO at this priority (needs the privilege)")
      ->check(CLI::Range(0, 99));
  run->add_option("--security", o.security,
                  "DDS-Security keystore (`ptsurg security init DIR`), or off (default: $PTSURG_SECURITY, else a "
                  "keystore made for this run)")
      ->type_name("DIR|off");
  run->add_option("--grace-s", o.grace_s, "Wait after SIGTERM before SIGKILL when stopping the services")
      ->check(CLI::Range(0.0, 60.0));
  return run;
}

namespace {

void warn(const std::string& m) { std::fprintf(stderr, "ptsurg: warning: %s\n", m.c_str()); }

/// metrics.json of `sim` with the "dds" member appended.
std::string with_dds(std::string metrics, const std::string& dds) {
  const auto close = metrics.rfind('}');
  std::string head = metrics.substr(0, close);
  while (!head.empty() && (head.back() == '\n' || head.back() == ' ')) head.pop_back();
  std::string indented;
  for (char c : dds) {
    indented += c;
    if (c == '\n') indented += "  ";
  }
  return head + ",\n  \"dds\": " + indented + "\n}\n";
}

std::string summary(const core::sim::Metrics& m, const LaunchResult& r, ClockMode clock) {
  std::string s = fmt::format("{} over DDS ({}): {} steps in {:.3g} s ({:.3g} us/step), tracking rms [{:.4g}, {:.4g}] rad",
                              m.controller, to_string(clock), m.steps, r.wall_s, m.us_per_step, m.tracking_rms_rad(0),
                              m.tracking_rms_rad(1));
  if (clock == ClockMode::kRealtime)
    s += fmt::format("; loop latency p50 {:.0f} us, p99 {:.0f} us; {} missed periods, {} missed commands",
                     r.realtime.latency_p50_us, r.realtime.latency_p99_us, r.realtime.periods_missed,
                     r.realtime.commands_missed);
  return s;
}

/// Builds every block the services will build, so that a configuration a block
/// refuses is reported like `ptsurg sim` reports it (exit 2) before any process starts.
void preflight(const core::sim::Scenario& s, const std::string& file) {
  try {
    core::sim::Plant plant(s.plant_params(), s.sim.plant_substeps);
    core::channels::ActuatorChannel actuator(s.channels, s.sim.dt_s);
    core::channels::SensorChannel sensor(s.channels, s.sim.dt_s, s.initial_theta_rad);
    if (s.uses_observer()) core::observer::PtObserver obs(s.observer, s.robot);
    (void)core::sim::make_controller(s);
  } catch (const core::ConfigError& e) {
    std::string reason = e.what();
    if (reason.rfind(e.key() + ": ", 0) == 0) reason = reason.substr(e.key().size() + 2);
    throw config::ScenarioError(file, e.key(), reason);
  }
}

}  // namespace

int run_run(const cli::RunOptions& common, const RunCommandOptions& o) {
  const core::sim::Scenario scenario = config::load_scenario(common.scenario_file, common.overrides);
  preflight(scenario, common.scenario_file);
  cli::StagedOutput staged(common.out_dir, common.force);  // checks --out before starting anything
  std::optional<fs::path> gnuplot;
  if (common.plots) {
    gnuplot = cli::find_gnuplot();
    if (!gnuplot) warn("gnuplot not found on PATH; plots skipped (trace.csv and metrics.json are written)");
  }

  std::string tmpl = (fs::temp_directory_path() / "ptsurg-run-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot create a log directory in /tmp");
  const fs::path logs = tmpl;

  // Secure by default: a keystore for this run unless one (or "off") is given.
  std::optional<fs::path> run_keystore;
  std::string security = o.security;
  if (!security::resolve_choice(security)) {
    std::string keys = (fs::temp_directory_path() / "ptsurg-keys-XXXXXX").string();
    if (::mkdtemp(keys.data()) == nullptr) throw std::runtime_error("cannot create a keystore directory in /tmp");
    run_keystore = fs::path(keys) / "keystore";
    security::init_keystore(*run_keystore);
    security = run_keystore->string();
    std::fprintf(stderr, "ptsurg: secured with a keystore made for this run: %s (a console joins with "
                 "`ptsurg alarms --live --security %s`; removed at the end)\n", security.c_str(), security.c_str());
  }
  struct RemoveKeystore {
    std::optional<fs::path> dir;
    ~RemoveKeystore() {
      std::error_code ec;
      if (dir) fs::remove_all(dir->parent_path(), ec);
    }
  } remove_keystore{run_keystore};

  LaunchOptions lo;
  lo.security = security;
  lo.scenario_file = common.scenario_file;
  lo.overrides = common.overrides;
  lo.clock = o.clock == "realtime" ? ClockMode::kRealtime : ClockMode::kLockstep;
  lo.transport.domain_id = o.domain;
  lo.transport.profile = o.profile;
  lo.transport.qos_file = o.qos_file;
  lo.transport.peers = o.peers;
  lo.log_dir = logs;
  lo.startup_timeout_s = o.startup_timeout_s;
  lo.step_timeout_s = o.step_timeout_s;
  lo.grace_s = o.grace_s;
  lo.rt_priority = o.rt_priority;
  lo.on_event = [](const std::string& line) { std::fprintf(stderr, "ptsurg: %s\n", line.c_str()); };

  LaunchResult r;
  try {
    r = launch(scenario, lo);
  } catch (const LaunchError& e) {
    throw std::runtime_error(fmt::format("run failed{}: {} (service logs kept in {})",
                                         e.service().empty() ? "" : " (" + e.service() + ")", e.what(),
                                         logs.string()));
  }

  const fs::path dir = staged.dir();
  for (const char* f : {"trace.csv", "metrics.json", "scenario.yaml"}) staged.register_path(dir / f);
  cli::write_trace_csv(dir / "trace.csv", r.trace);
  const cli::RunProvenance run{common.scenario_file, common.overrides};
  cli::write_text_file(dir / "metrics.json", with_dds(cli::metrics_json(r.metrics, run), dds_json(r, lo)));
  cli::write_text_file(dir / "scenario.yaml", "# Effective scenario of this run (file + --set), as loaded by ptsurg.\n" +
                                                  config::dump_scenario(scenario));
  staged.register_path(dir / "logs");
  fs::create_directory(dir / "logs");
  for (const auto& entry : fs::directory_iterator(logs)) {
    staged.register_path(dir / "logs" / entry.path().filename());
    fs::copy_file(entry.path(), dir / "logs" / entry.path().filename());
  }
  if (common.plots) {
    const cli::PlotSource src{dir, r.trace.columns(), r.metrics.controller};
    staged.register_path(dir / "plots.gp");
    cli::write_text_file(dir / "plots.gp",
                         cli::run_plot_script(src, fmt::format("{} ({}, DDS {})", scenario.name, r.metrics.controller,
                                                               to_string(lo.clock))));
    if (gnuplot) {
      for (const auto& f : cli::run_plot_files()) staged.register_path(dir / f);
      staged.register_path(dir / ".gnuplot.log");
      if (const auto w = cli::run_gnuplot(*gnuplot, dir)) warn(*w);
    }
  }
  staged.commit();
  std::error_code ec;
  fs::remove_all(logs, ec);
  std::printf("%s\nptsurg: wrote %s\n", summary(r.metrics, r, lo.clock).c_str(), common.out_dir.c_str());
  return 0;
}

}  // namespace ptsurg::services::launcher
