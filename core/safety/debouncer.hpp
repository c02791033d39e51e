#pragma once
// Persistence and clearing hysteresis of one detector signal:
//
//   raise  when `above` has held continuously for persistence_s
//          (onset = the first sample of that run)
//   clear  when `below` has held continuously for clear_persistence_s
//
// `above` and `below` come from two thresholds on_threshold > off_threshold (the
// hysteresis band between them resets both timers' runs but changes nothing).
// Time is the caller's: samples may be irregular; a persistence of 0 acts on the
// first sample.

#include <limits>

namespace ptsurg::core::safety {

class Debouncer {
 public:
  struct Edge {
    bool raised = false;
    bool cleared = false;
    double onset_s = std::numeric_limits<double>::quiet_NaN();  ///< with `raised`
  };

  Debouncer() = default;
  Debouncer(double persistence_s, double clear_persistence_s)
      : persistence_s_(persistence_s), clear_persistence_s_(clear_persistence_s) {}

  Edge step(double t_s, bool above, bool below);
  /// |x| against on/off thresholds; a NaN x changes nothing (the sample is invalid).
  Edge step_abs(double t_s, double x, double on_threshold, double off_threshold);
  /// Raises now, without waiting for the persistence (a second, faster evidence path
  /// confirmed the condition); clearing then runs as usual. No edge if already active.
  Edge raise_now(double t_s, double onset_s);

  bool active() const { return active_; }
  /// Start of the current run above the on-threshold (NaN if none).
  double above_since_s() const { return above_since_s_; }
  void reset();

 private:
  double persistence_s_ = 0.0;
  double clear_persistence_s_ = 0.0;
  bool active_ = false;
  double above_since_s_ = std::numeric_limits<double>::quiet_NaN();
  double below_since_s_ = std::numeric_limits<double>::quiet_NaN();
};

/// Tolerance of the persistence comparisons (time is a sum of control periods).
inline constexpr double kTimeTolerance_s = 1e-9;

}  // namespace ptsurg::core::safety
