#include "cli/commands.hpp"

#include "cli/plots.hpp"
#include "cli/run_outputs.hpp"
#include "cli/staged_output.hpp"
#include "config/scenario_loader.hpp"
#include "config/scenario_writer.hpp"
#include "core/controller/controller_config.hpp"
#include "core/sim/simulator.hpp"
#include "core/sim/tuning.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

namespace fs = std::filesystem;

namespace ptsurg::cli {
namespace {

void warn(const std::string& message) { std::fprintf(stderr, "ptsurg: warning: %s\n", message.c_str()); }

/// The scenario the options ask for, loaded, overridden and validated.
core::sim::Scenario load(const RunOptions& o) {
  std::vector<std::string> overrides = o.overrides;
  if (o.controller) {
    const auto names = config::controller_names();
    if (std::find(names.begin(), names.end(), *o.controller) == names.end()) {
      std::string allowed;
      for (const auto& n : names) allowed += (allowed.empty() ? "" : ", ") + n;
      throw UsageError(
          fmt::format("--controller: unknown controller '{}' (allowed: {})", *o.controller, allowed));
    }
    overrides.push_back("controller.kind=" + *o.controller);
  }
  core::sim::Scenario s = config::load_scenario(o.scenario_file, overrides);
  for (const auto& w : s.feasibility_warnings()) warn(w);
  return s;
}

RunProvenance provenance(const RunOptions& o) {
  RunProvenance p{o.scenario_file, o.overrides};
  if (o.controller) p.overrides.push_back("controller.kind=" + *o.controller);
  return p;
}

/// simulate() timed with the wall clock (core reads no clock); the time includes
/// the metrics computation that simulate() ends with.
core::sim::SimResult timed_simulation(const core::sim::Scenario& scenario) {
  const auto t0 = std::chrono::steady_clock::now();
  core::sim::SimResult result = core::sim::simulate(scenario);
  const auto t1 = std::chrono::steady_clock::now();
  auto& m = result.metrics;
  m.wall_s = std::chrono::duration<double>(t1 - t0).count();
  const auto steps = m.steps > 0 ? m.steps : static_cast<long>(result.trace.rows());
  m.us_per_step = steps > 0 ? 1e6 * m.wall_s / static_cast<double>(steps) : 0.0;
  if (m.controller.empty()) m.controller = core::controller::to_string(scenario.controller);
  if (m.scenario.empty()) m.scenario = scenario.name;
  return result;
}

/// gnuplot, if plots are wanted and it is installed; says once when it is missing.
std::optional<fs::path> plotter(const RunOptions& o) {
  if (!o.plots) return std::nullopt;
  auto gnuplot = find_gnuplot();
  if (!gnuplot) warn("gnuplot not found on PATH; plots skipped (trace.csv and metrics.json are written)");
  return gnuplot;
}

/// Writes plots.gp into `dir` and, with gnuplot, the PNGs.
void plot(StagedOutput& staged, const fs::path& dir, const std::vector<std::string>& pngs,
          const std::string& script, const std::optional<fs::path>& gnuplot) {
  staged.register_path(dir / "plots.gp");
  write_text_file(dir / "plots.gp", script);
  if (!gnuplot) return;
  for (const auto& f : pngs) staged.register_path(dir / f);
  staged.register_path(dir / ".gnuplot.log");
  if (const auto warning = run_gnuplot(*gnuplot, dir)) warn(*warning);
}

/// Writes one run's files into `dir` (which must exist).
void write_run(StagedOutput& staged, const fs::path& dir, const core::sim::Scenario& scenario,
               const core::sim::SimResult& result, const RunProvenance& run, bool plots,
               const std::optional<fs::path>& gnuplot) {
  for (const char* f : {"trace.csv", "metrics.json", "scenario.yaml"}) staged.register_path(dir / f);
  write_trace_csv(dir / "trace.csv", result.trace);
  write_text_file(dir / "metrics.json", metrics_json(result.metrics, run));
  write_text_file(dir / "scenario.yaml",
                  "# Effective scenario of this run (file + --set), as loaded by ptsurg.\n" +
                      config::dump_scenario(scenario));
  if (!plots) return;
  const PlotSource src{dir, result.trace.columns(), result.metrics.controller};
  const std::string title = fmt::format("{} ({})", scenario.name, result.metrics.controller);
  plot(staged, dir, run_plot_files(), run_plot_script(src, title), gnuplot);
}

std::string summary_line(const core::sim::Metrics& m) {
  if (m.diverged)
    return fmt::format("{}: DIVERGED ({}); settling, tracking and effort not reported", m.controller,
                       m.diverged_reason);
  return fmt::format("{}: {} steps, settling max {:.4g} s, tracking rms [{:.4g}, {:.4g}] rad, "
                     "effort rms [{:.4g}, {:.4g}] N m, {:.3g} us/step",
                     m.controller, m.steps, m.settling_max_s, m.tracking_rms_rad(0),
                     m.tracking_rms_rad(1), m.effort_rms(0), m.effort_rms(1), m.us_per_step);
}

}  // namespace

int run_sim(const RunOptions& o) {
  const core::sim::Scenario scenario = load(o);
  StagedOutput staged(o.out_dir, o.force);  // checks --out before running
  const auto gnuplot = plotter(o);
  const core::sim::SimResult result = timed_simulation(scenario);
  write_run(staged, staged.dir(), scenario, result, provenance(o), o.plots, gnuplot);
  staged.commit();
  std::printf("%s\nptsurg: wrote %s\n", summary_line(result.metrics).c_str(), o.out_dir.c_str());
  return 0;
}

namespace {

/// One column of `ptsurg compare`: a controller and how its scenario differs from the base.
struct CompareVariant {
  std::string name;
  core::controller::ControllerKind kind;
  bool learning_off = false;   ///< controller.ptftc.dnn.gamma = 0 (the ablation)
  bool observer_fed = false;   ///< controller.<kind>.use_observer = true
  std::vector<std::string> overrides;  ///< the same, as recorded in that run's metrics.json
};

std::vector<CompareVariant> compare_variants(bool baselines_observer) {
  using core::controller::ControllerKind;
  std::vector<CompareVariant> v{
      {"ptftc", ControllerKind::kPtftc, false, false, {"controller.kind=ptftc"}},
      {"ptftc-nolearn", ControllerKind::kPtftc, true, false,
       {"controller.kind=ptftc", "controller.ptftc.dnn.gamma=0"}},
      {"smc", ControllerKind::kSmc, false, baselines_observer, {"controller.kind=smc"}},
      {"pid", ControllerKind::kPid, false, baselines_observer, {"controller.kind=pid"}}};
  if (baselines_observer) {
    v[2].overrides.push_back("controller.smc.use_observer=true");
    v[3].overrides.push_back("controller.pid.use_observer=true");
  }
  return v;
}

core::sim::Scenario variant_scenario(const core::sim::Scenario& base, const CompareVariant& v) {
  core::sim::Scenario s = base;
  s.controller = v.kind;
  if (v.learning_off) s.ptftc.dnn.gamma = 0.0;
  if (v.observer_fed) s.smc.use_observer = s.pid.use_observer = true;
  s.validate();
  return s;
}

/// A run of `compare`: a loop that goes non-finite is a diverged column, not an error.
std::optional<core::sim::SimResult> compared_run(const core::sim::Scenario& s, const std::string& name,
                                                 core::sim::Metrics& metrics) {
  try {
    core::sim::SimResult r = timed_simulation(s);
    r.metrics.controller = name;
    metrics = r.metrics;
    return r;
  } catch (const core::sim::SimulationDiverged& e) {
    metrics = core::sim::diverged_metrics(s, e.what());
    metrics.controller = name;
    return std::nullopt;
  }
}

}  // namespace

int run_compare(const RunOptions& o) {
  const core::sim::Scenario base = load(o);
  const core::sim::Scenario base_fault_free = core::sim::fault_free_variant(base);
  StagedOutput staged(o.out_dir, o.force);
  const auto gnuplot = plotter(o);
  const RunProvenance run = provenance(o);

  std::vector<ComparedRun> runs;
  std::vector<PlotSource> sources;
  for (const CompareVariant& v : compare_variants(o.baselines_observer)) {
    const core::sim::Scenario scenario = variant_scenario(base, v);
    const core::sim::Scenario fault_free = variant_scenario(base_fault_free, v);
    ComparedRun cr{v.name, {}, {}};
    const auto result = compared_run(scenario, v.name, cr.metrics);
    compared_run(fault_free, v.name, cr.fault_free);
    const fs::path dir = staged.dir() / v.name;
    staged.register_path(dir);
    fs::create_directory(dir);
    RunProvenance r = run;
    r.overrides.insert(r.overrides.end(), v.overrides.begin(), v.overrides.end());
    if (result) {
      write_run(staged, dir, scenario, *result, r, o.plots, gnuplot);
      sources.push_back({dir, result->trace.columns(), v.name});
    } else {
      staged.register_path(dir / "metrics.json");
      write_text_file(dir / "metrics.json", metrics_json(cr.metrics, r));
    }
    RunProvenance rf = r;
    rf.overrides.push_back("(fault-free variant: actuator/sensor faults and delays/disturbances with onset > 0 removed)");
    staged.register_path(dir / "fault_free_metrics.json");
    write_text_file(dir / "fault_free_metrics.json", metrics_json(cr.fault_free, rf));
    runs.push_back(std::move(cr));
  }

  staged.register_path(staged.dir() / "comparison.json");
  write_text_file(staged.dir() / "comparison.json", comparison_json(runs, run));
  if (o.plots && !sources.empty())
    plot(staged, staged.dir(), comparison_plot_files(),
         comparison_plot_script(sources, base.name + " (comparison)"), gnuplot);
  staged.commit();
  std::printf("%s\nptsurg: wrote %s\n", comparison_table(runs).c_str(), o.out_dir.c_str());
  return 0;
}

int run_tune(const TuneCliOptions& o) {
  core::sim::TuneOptions t;
  if (o.controller == "smc")
    t.kind = core::controller::ControllerKind::kSmc;
  else if (o.controller == "pid")
    t.kind = core::controller::ControllerKind::kPid;
  else
    throw UsageError(fmt::format("--controller: '{}' is not tuned (allowed: smc, pid)", o.controller));
  t.budget = o.budget;
  t.effort_weight = o.effort_weight;
  try {
    t.validate();
  } catch (const core::ConfigError& e) {
    throw UsageError(e.what());
  }
  if (!o.out_file.empty()) {
    const fs::path out(o.out_file);
    const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(parent, ec))
      throw UsageError(fmt::format("--out {}: parent directory {} does not exist", o.out_file, parent.string()));
    if (fs::is_directory(out, ec)) throw UsageError(fmt::format("--out {}: is a directory", o.out_file));
    if (fs::exists(out, ec) && !o.force)
      throw UsageError(fmt::format("--out {}: exists (give --force to replace it)", o.out_file));
  }
  RunOptions ro;
  ro.scenario_file = o.scenario_file;
  ro.overrides = o.overrides;
  const core::sim::Scenario scenario = load(ro);
  const core::sim::TuneResult r = core::sim::tune(scenario, t);

  std::string cmd = fmt::format("ptsurg tune {} --controller {} --budget {} --effort-weight {:g}",
                                o.scenario_file, o.controller, o.budget, o.effort_weight);
  for (const auto& s : o.overrides) cmd += " --set " + s;
  const auto describe_j = [](const core::sim::Objective& j) {
    return j.diverged ? fmt::format("J = {:.6g} (diverged: {})", j.j, j.diverged_reason)
                      : fmt::format("J = {:.6g} (ISE {:.6g} rad^2 s, int u^2 {:.6g} N^2 m^2 s)", j.j,
                                    j.ise, j.integral_u2);
  };
  std::string gains_start, gains_best, sets;
  for (std::size_t i = 0; i < r.params.size(); ++i) {
    const std::string leaf = r.params[i].key.substr(r.params[i].key.rfind('.') + 1);
    gains_start += fmt::format("{}{} {:.6g}", i ? ", " : "", leaf, r.start[i]);
    gains_best += fmt::format("{}{} {:.6g}", i ? ", " : "", leaf, r.best[i]);
    sets += fmt::format(" --set {}={:.6g}", r.params[i].key, r.best[i]);
  }
  std::string yaml = fmt::format(
      "# Baseline gains found by:\n#   {}\n"
      "# objective J = ISE(theta - r) + w_u * int |u_s|^2 dt on the scenario's own faults and delays\n"
      "#   (diverged: J >= {:g}); w_u = {:g}; core/sim/tuning.hpp, docs/control-design.md section 6\n"
      "# start: {}: {}\n# found: {}: {}\n# simulations: {}\n"
      "# apply: paste under the scenario's controller section, or{}\n",
      cmd, t.divergence_penalty, t.effort_weight, gains_start, describe_j(r.start_objective), gains_best,
      describe_j(r.best_objective), r.evaluations, sets);
  yaml += fmt::format("controller:\n  {}:\n", o.controller);
  for (std::size_t i = 0; i < r.params.size(); ++i)
    yaml += fmt::format("    {}: {:.6g}\n", r.params[i].key.substr(r.params[i].key.rfind('.') + 1), r.best[i]);
  if (!o.out_file.empty()) write_text_file(o.out_file, yaml);
  std::printf("%s", yaml.c_str());
  if (!o.out_file.empty()) std::printf("ptsurg: wrote %s\n", o.out_file.c_str());
  return 0;
}

}  // namespace ptsurg::cli
