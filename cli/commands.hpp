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
};

/// ptsurg sim: one run → DIR/{trace.csv, metrics.json, scenario.yaml, *.png, plots.gp}.
int run_sim(const RunOptions& options);

/// ptsurg compare: ptftc, smc and pid on the same scenario → DIR/<controller>/…,
/// DIR/comparison.json, DIR/*_comparison.png; the table on stdout.
int run_compare(const RunOptions& options);

}  // namespace ptsurg::cli
