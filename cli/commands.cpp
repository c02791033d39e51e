#include "cli/commands.hpp"

#include "cli/plots.hpp"
#include "cli/run_outputs.hpp"
#include "cli/staged_output.hpp"
#include "config/scenario_loader.hpp"
#include "config/scenario_writer.hpp"
#include "core/controller/controller_config.hpp"
#include "core/sim/simulator.hpp"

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

int run_compare(const RunOptions& o) {
  const core::sim::Scenario base = load(o);
  StagedOutput staged(o.out_dir, o.force);
  const auto gnuplot = plotter(o);
  const RunProvenance run = provenance(o);

  std::vector<ComparedRun> runs;
  std::vector<PlotSource> sources;
  for (const auto& name : config::controller_names()) {
    core::sim::Scenario scenario = base;
    scenario.controller = core::controller::controller_kind_from_string("controller.kind", name);
    const core::sim::SimResult result = [&] {
      try {
        return timed_simulation(scenario);
      } catch (const core::sim::SimulationDiverged& e) {
        throw core::sim::SimulationDiverged(fmt::format("{}: {}", name, e.what()));
      }
    }();
    const fs::path dir = staged.dir() / name;
    staged.register_path(dir);
    fs::create_directory(dir);
    RunProvenance r = run;
    r.overrides.push_back("controller.kind=" + name);
    write_run(staged, dir, scenario, result, r, o.plots, gnuplot);
    runs.push_back({name, result.metrics});
    sources.push_back({dir, result.trace.columns(), name});
  }

  staged.register_path(staged.dir() / "comparison.json");
  write_text_file(staged.dir() / "comparison.json", comparison_json(runs, run));
  if (o.plots)
    plot(staged, staged.dir(), comparison_plot_files(),
         comparison_plot_script(sources, base.name + " (comparison)"), gnuplot);
  staged.commit();
  std::printf("%s\nptsurg: wrote %s\n", comparison_table(runs).c_str(), o.out_dir.c_str());
  return 0;
}

}  // namespace ptsurg::cli
