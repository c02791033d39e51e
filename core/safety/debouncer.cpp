#include "core/safety/debouncer.hpp"

#include <cmath>

namespace ptsurg::core::safety {

Debouncer::Edge Debouncer::step(double t_s, bool above, bool below) {
  Edge e;
  if (!active_) {
    if (!above) {
      above_since_s_ = std::numeric_limits<double>::quiet_NaN();
      return e;
    }
    if (std::isnan(above_since_s_)) above_since_s_ = t_s;
    if (t_s - above_since_s_ >= persistence_s_ - kTimeTolerance_s) {
      active_ = true;
      below_since_s_ = std::numeric_limits<double>::quiet_NaN();
      e.raised = true;
      e.onset_s = above_since_s_;
    }
    return e;
  }
  if (!below) {
    below_since_s_ = std::numeric_limits<double>::quiet_NaN();
    return e;
  }
  if (std::isnan(below_since_s_)) below_since_s_ = t_s;
  if (t_s - below_since_s_ >= clear_persistence_s_ - kTimeTolerance_s) {
    active_ = false;
    above_since_s_ = std::numeric_limits<double>::quiet_NaN();
    e.cleared = true;
  }
  return e;
}

Debouncer::Edge Debouncer::step_abs(double t_s, double x, double on_threshold, double off_threshold) {
  if (std::isnan(x)) return {};
  const double a = std::abs(x);
  return step(t_s, a > on_threshold, a < off_threshold);
}

Debouncer::Edge Debouncer::raise_now(double t_s, double onset_s) {
  Edge e;
  if (active_) return e;
  active_ = true;
  below_since_s_ = std::numeric_limits<double>::quiet_NaN();
  e.raised = true;
  e.onset_s = std::isnan(onset_s) ? t_s : onset_s;
  return e;
}

void Debouncer::reset() {
  active_ = false;
  above_since_s_ = std::numeric_limits<double>::quiet_NaN();
  below_since_s_ = std::numeric_limits<double>::quiet_NaN();
}

}  // namespace ptsurg::core::safety
