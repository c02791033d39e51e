#pragma once
// History buffer for a time-varying delay: x_delayed(t) = x(t − d(t)).
//
// Samples are pushed at a fixed period dt_s into a ring buffer sized at
// construction for the largest delay (no allocation after construction).
// read(t − d) interpolates linearly between the two neighbouring samples.
// Before the first sample the initial value is returned: the paper initialises
// the input history to zero and the delayed output to the measured output
// (section 2.2). A time after the first push but older than the oldest kept
// sample (a delay longer than the line was sized for) reads the oldest kept
// sample; a time at or after the newest sample reads the newest (no extrapolation).

#include "core/common.hpp"

#include <vector>

namespace ptsurg::core::channels {

class DelayLine {
 public:
  /// `max_delay_s` ≥ 0, `dt_s` > 0; `initial` is returned for times before the first sample.
  DelayLine(double max_delay_s, double dt_s, const Vec2& initial = Vec2::Zero());

  void reset(const Vec2& initial);
  /// Push the value at time t_s; times must increase by dt_s. A push at the newest
  /// sample's time replaces its value; an earlier (or NaN) time is dropped and counted.
  void push(double t_s, const Vec2& value);
  /// Value at time t_s (per-channel times allowed: one read per channel).
  Vec2 read(double t_s) const;
  double read(double t_s, int channel) const;

  /// Samples kept beyond ceil(max_delay / dt): capacity = ceil(max_delay/dt) + kSpareSamples,
  /// so the kept span (capacity − 1)·dt ≥ max_delay + 2·dt.
  static constexpr int kSpareSamples = 3;
  std::size_t capacity() const { return capacity_; }
  std::size_t size() const { return count_; }
  std::size_t dropped() const { return dropped_; }  ///< out-of-order pushes ignored
  double dt_s() const { return dt_s_; }

 private:
  std::size_t slot(std::size_t i) const { return (head_ + capacity_ - count_ + i) % capacity_; }
  /// Bracketing slots and weight of t_s among the kept samples (count_ > 0).
  void locate(double t_s, std::size_t& lo_slot, std::size_t& hi_slot, double& w) const;

  double dt_s_;
  std::size_t capacity_;
  std::vector<Vec2> values_;
  std::vector<double> times_;
  std::size_t head_ = 0;   // index of the next write
  std::size_t count_ = 0;  // number of valid samples
  std::size_t dropped_ = 0;
  double first_time_s_ = 0.0;  // time of the first push since construction/reset
  Vec2 initial_;
};

}  // namespace ptsurg::core::channels
