#pragma once
// History buffer for a time-varying delay: x_delayed(t) = x(t − d(t)).
//
// Samples are pushed at a fixed period dt_s into a ring buffer sized at
// construction for the largest delay (no allocation after construction).
// read(t − d) interpolates linearly between the two neighbouring samples.
// Before the first sample, and for t − d earlier than the oldest kept sample,
// the initial value is returned: the paper initialises the input history to
// zero and the delayed output to the measured output (section 2.2).

#include "core/common.hpp"

#include <vector>

namespace ptsurg::core::channels {

class DelayLine {
 public:
  /// `max_delay_s` ≥ 0, `dt_s` > 0; `initial` is returned for times before the first sample.
  DelayLine(double max_delay_s, double dt_s, const Vec2& initial = Vec2::Zero());

  void reset(const Vec2& initial);
  /// Push the value at time t_s; times must increase by dt_s.
  void push(double t_s, const Vec2& value);
  /// Value at time t_s (per-channel times allowed: one read per channel).
  Vec2 read(double t_s) const;
  double read(double t_s, int channel) const;

 private:
  double dt_s_;
  std::size_t capacity_;
  std::vector<Vec2> values_;
  std::vector<double> times_;
  std::size_t head_ = 0;   // index of the next write
  std::size_t count_ = 0;  // number of valid samples
  Vec2 initial_;
};

}  // namespace ptsurg::core::channels
