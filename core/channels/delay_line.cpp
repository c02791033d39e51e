// Ring-buffer history for a time-varying delay (see delay_line.hpp).
//
// Samples are kept oldest → newest in a ring of fixed capacity; read(t) finds
// the bracketing pair [t_k, t_{k+1}] ∋ t by bisection over the kept samples and
// interpolates linearly:
//
//   x(t) = x_k + (t − t_k)/(t_{k+1} − t_k) · (x_{k+1} − x_k)
//
// (exact, up to round-off, on data linear in t). Outside the kept span:
//   t < t_first (the first push since construction/reset)  → initial value
//   t_first ≤ t < t_oldest (dropped from the ring)          → oldest kept sample
//   t ≥ t_newest                                            → newest sample (no extrapolation)

#include "core/channels/delay_line.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ptsurg::core::channels {

namespace {

/// Longest history a delay line accepts, in samples (guards absurd max_delay/dt).
constexpr double kMaxCapacity = 1.0e7;

std::size_t capacity_for(double max_delay_s, double dt_s) {
  if (!std::isfinite(dt_s) || !(dt_s > 0.0))
    throw std::invalid_argument("DelayLine: dt_s must be finite and > 0 (got " +
                                std::to_string(dt_s) + ")");
  if (!std::isfinite(max_delay_s) || !(max_delay_s >= 0.0))
    throw std::invalid_argument("DelayLine: max_delay_s must be finite and >= 0 (got " +
                                std::to_string(max_delay_s) + ")");
  // Span (capacity − 1)·dt ≥ max_delay + 2·dt: a read at up to one period past the
  // newest sample, delayed by max_delay, still falls inside the kept samples.
  const double samples = std::ceil(max_delay_s / dt_s) + DelayLine::kSpareSamples;
  if (!(samples <= kMaxCapacity))
    throw std::invalid_argument("DelayLine: max_delay_s / dt_s = " +
                                std::to_string(max_delay_s / dt_s) + " samples is too long");
  return static_cast<std::size_t>(samples);
}

}  // namespace

DelayLine::DelayLine(double max_delay_s, double dt_s, const Vec2& initial)
    : dt_s_(dt_s),
      capacity_(capacity_for(max_delay_s, dt_s)),
      values_(capacity_, Vec2::Zero()),
      times_(capacity_, 0.0),
      initial_(initial) {}

void DelayLine::reset(const Vec2& initial) {
  head_ = 0;
  count_ = 0;
  dropped_ = 0;
  first_time_s_ = 0.0;
  initial_ = initial;
}

void DelayLine::push(double t_s, const Vec2& value) {
  if (count_ > 0) {
    const std::size_t newest = slot(count_ - 1);
    if (t_s == times_[newest]) {  // same instant pushed again: the newer value wins
      values_[newest] = value;
      return;
    }
    if (!(t_s > times_[newest])) {  // out of order or NaN: keep the history monotone
      ++dropped_;
      return;
    }
  } else {
    if (!std::isfinite(t_s)) {
      ++dropped_;
      return;
    }
    first_time_s_ = t_s;
  }
  values_[head_] = value;
  times_[head_] = t_s;
  head_ = (head_ + 1) % capacity_;
  if (count_ < capacity_) ++count_;
}

void DelayLine::locate(double t_s, std::size_t& lo_slot, std::size_t& hi_slot, double& w) const {
  // Caller guarantees count_ > 0 and t_s ≥ first_time_s_.
  std::size_t lo = 0;
  std::size_t hi = count_ - 1;
  if (t_s <= times_[slot(lo)]) {
    lo_slot = hi_slot = slot(lo);
    w = 0.0;
    return;
  }
  if (t_s >= times_[slot(hi)]) {
    lo_slot = hi_slot = slot(hi);
    w = 0.0;
    return;
  }
  // Invariant: t(lo) < t_s < t(hi).
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (times_[slot(mid)] <= t_s)
      lo = mid;
    else
      hi = mid;
  }
  lo_slot = slot(lo);
  hi_slot = slot(hi);
  w = (t_s - times_[lo_slot]) / (times_[hi_slot] - times_[lo_slot]);
}

Vec2 DelayLine::read(double t_s) const {
  if (count_ == 0 || !(t_s >= first_time_s_)) return initial_;  // also NaN t
  std::size_t lo = 0, hi = 0;
  double w = 0.0;
  locate(t_s, lo, hi, w);
  return values_[lo] + w * (values_[hi] - values_[lo]);
}

double DelayLine::read(double t_s, int channel) const {
  const auto c = static_cast<Eigen::Index>(channel);
  if (count_ == 0 || !(t_s >= first_time_s_)) return initial_(c);
  std::size_t lo = 0, hi = 0;
  double w = 0.0;
  locate(t_s, lo, hi, w);
  return values_[lo](c) + w * (values_[hi](c) - values_[lo](c));
}

}  // namespace ptsurg::core::channels
