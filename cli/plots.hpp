#pragma once
// PNG plots of a run, drawn by gnuplot from trace.csv (the paper's Figs. 3-13):
//   tracking.png      r and θ per joint
//   error.png         e = θ − r per joint
//   control.png       commanded u and applied (delayed, saturated) u_s per joint
//   states.png        true vs estimated θ and θ̇ per joint
//   sensor_fault.png  true ξ_fs vs estimated f̂_s per joint
// and, for compare, the same tracking / error / control figures with one curve
// per controller. The gnuplot script is kept beside the plots (plots.gp) so
// they can be redrawn. Column numbers come from the trace's header; curves
// whose columns are absent are left out.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ptsurg::cli {

/// Absolute path of `gnuplot` on PATH, if any.
std::optional<std::filesystem::path> find_gnuplot();

/// One trace to plot: its directory (holding trace.csv), column names and a legend label.
struct PlotSource {
  std::filesystem::path dir;
  std::vector<std::string> columns;
  std::string label;
};

/// The gnuplot script for one run's figures, with paths relative to `src.dir`.
std::string run_plot_script(const PlotSource& src, const std::string& title);

/// The gnuplot script for the comparison figures, run in `dir`; traces are at
/// `<label>/trace.csv` relative to it.
std::string comparison_plot_script(const std::vector<PlotSource>& runs, const std::string& title);

/// Runs `gnuplot` on dir/plots.gp with dir as working directory. Returns a
/// one-line warning if it fails, nothing on success.
std::optional<std::string> run_gnuplot(const std::filesystem::path& gnuplot,
                                       const std::filesystem::path& dir);

/// The PNG file names a run / a comparison produces.
std::vector<std::string> run_plot_files();
std::vector<std::string> comparison_plot_files();

}  // namespace ptsurg::cli
