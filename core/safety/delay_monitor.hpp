#pragma once
// Delay-bound monitor per timed topic. The stability guarantee assumes every delay
// inside the delay model's [d_min, d_max]; a violation is
//
//   a sample whose age (receive time − source time) exceeds d_max + margin_s, or
//   an increase of the topic's requested-deadline-miss count (reported by DDS).
//
// One violation raises the topic's delay-bound alarm (medium); it clears after
// clear_persistence_s without a violation. repeat_count violations within
// repeat_window_s raise the "repeated" alarm (high: the guarantee is void, the
// supervisor service commands HOLD); it clears after repeat_window_s without one.
// The miss count is cumulative; its first value seen is the baseline (a restarted
// supervisor does not count old misses again).
//
// Inputs:  per topic age_s (NaN: no new sample this step) and deadline_misses
// Outputs: per topic raise/clear edges of both alarms, the age and the d_max

#include "core/common.hpp"
#include "core/safety/debouncer.hpp"

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace ptsurg::core::safety {

struct DelayBoundConfig {
  double margin_s = 0.0;             ///< tolerance on top of d_max
  double clear_persistence_s = 1.0;  ///< no violation this long clears
  int repeat_count = 3;              ///< violations within repeat_window_s that are "repeated"
  double repeat_window_s = 1.0;

  void validate(const std::string& prefix = "safety.delay") const;
};

/// A timed topic: its name and the delay model's d_max (+inf: only deadline misses count).
struct TimedTopic {
  std::string name;
  double d_max_s = std::numeric_limits<double>::infinity();
};

/// What the supervisor's adapter knows about one topic this step.
struct TopicHealth {
  double age_s = std::numeric_limits<double>::quiet_NaN();  ///< of the newest sample, NaN if none
  std::uint64_t deadline_misses = 0;  ///< cumulative requested-deadline misses
  std::uint64_t invalid_samples = 0;  ///< cumulative samples dropped as invalid
};

class DelayMonitor {
 public:
  struct TopicResult {
    Debouncer::Edge bound;     ///< delay bound exceeded
    Debouncer::Edge repeated;  ///< repeated violations
    bool violation = false;    ///< this step
    double age_s = std::numeric_limits<double>::quiet_NaN();
    std::uint64_t new_misses = 0;
  };

  DelayMonitor(const DelayBoundConfig& config, std::vector<TimedTopic> topics);

  /// health is indexed like topics(); a shorter span leaves the rest unobserved.
  std::span<const TopicResult> step(double t_s, std::span<const TopicHealth> health);
  const std::vector<TimedTopic>& topics() const { return topics_; }
  void reset();

 private:
  struct State {
    bool seen = false;
    std::uint64_t misses = 0;
    Debouncer bound;
    Debouncer repeated;
    std::vector<double> recent;  // ring of the last repeat_count violation times
    std::size_t next = 0;
  };

  DelayBoundConfig config_;
  std::vector<TimedTopic> topics_;
  std::vector<State> state_;
  std::vector<TopicResult> result_;
};

}  // namespace ptsurg::core::safety
