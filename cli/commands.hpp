#pragma once
// The subcommands of `ptsurg`. Each returns the process exit code and throws
// UsageError / config::ScenarioError (exit 2), core::sim::SimulationDiverged
// (exit 3) or std::runtime_error (exit 1); main() turns those into one line.

#include <optional>
#include <string>
#include <vector>

namespace ptsurg::cli {

struct RunOptions {
  std::string scenario_file;
  std::vector<std::string> overrides;  ///< --set, in order
  std::optional<std::string> controller;  ///< --controller (sim only)
  std::string out_dir;
  bool force = false;
  bool plots = true;  ///< --no-plots turns them off
  bool baselines_observer = false;  ///< compare: smc and pid fed the observer's estimate
};

struct TuneCliOptions {
  std::string scenario_file;
  std::vector<std::string> overrides;  ///< --set, in order, before tuning
  std::string controller;              ///< --controller smc|pid
  std::string out_file;                ///< --out FILE (empty: stdout only)
  int budget = 40;                     ///< --budget
  double effort_weight = 1.0e-5;       ///< --effort-weight
  bool force = false;                  ///< --force: replace an existing FILE
};

/// ptsurg sim: one run → DIR/{trace.csv, metrics.json, scenario.yaml, *.png, plots.gp}.
int run_sim(const RunOptions& options);

/// ptsurg compare: ptftc, ptftc-nolearn (DNN learning off), smc and pid on the same
/// scenario and on its fault-free variant → DIR/<controller>/…,
/// DIR/comparison.json, DIR/*_comparison.png; the table on stdout.
int run_compare(const RunOptions& options);

/// ptsurg tune: core::sim::tune on the scenario; prints and (with --out) writes the
/// gains found as a YAML fragment (controller.<kind>.…) with the command in a comment.
int run_tune(const TuneCliOptions& options);

}  // namespace ptsurg::cli
