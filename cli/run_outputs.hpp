#pragma once
// The files of one run (design.md "Output contract"): trace.csv, metrics.json,
// scenario.yaml (the effective scenario), and the comparison.json of `compare`.

#include "core/sim/metrics.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/trace.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace ptsurg::cli {

/// How a run was asked for; recorded in metrics.json under "run".
struct RunProvenance {
  std::string scenario_file;
  std::vector<std::string> overrides;
};

/// Header row = trace.columns(); one row per step; every value "{:.17g}".
void write_trace_csv(const std::filesystem::path& file, const core::sim::Trace& trace);

/// metrics.json with every Metrics field under the contract's keys; NaN → null.
std::string metrics_json(const core::sim::Metrics& m, const RunProvenance& run);

/// One controller's result for compare.
struct ComparedRun {
  std::string controller;
  core::sim::Metrics metrics;     ///< the scenario as given (faults on)
  core::sim::Metrics fault_free;  ///< its fault-free variant (core::sim::fault_free_variant)
};

/// Ratio baseline / proposed; NaN when either is not a positive finite number.
double ratio(double baseline, double proposed);

std::string comparison_json(const std::vector<ComparedRun>& runs, const RunProvenance& run);

/// The side-by-side table printed by compare.
std::string comparison_table(const std::vector<ComparedRun>& runs);

/// Writes `text` to `file`; throws std::runtime_error naming the file on failure.
void write_text_file(const std::filesystem::path& file, const std::string& text);

}  // namespace ptsurg::cli
