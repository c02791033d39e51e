#include "services/common/timing_qos.hpp"

#include "services/common/topics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ptsurg::services {

DelayBounds profile_bounds(const core::channels::Profile& p, double duration_s) {
  const double start = std::max(p.onset_s, 0.0);
  const double end = std::min(p.until_s, duration_s);
  if (!(end > start) || p.is_zero()) return {0.0, 0.0};
  const double lo = p.offset - std::abs(p.amplitude);
  const double hi = p.offset + std::abs(p.amplitude);
  const bool covers_run = start <= 0.0 && end >= duration_s;
  if (covers_run) return {lo, hi};
  return {std::min(lo, 0.0), std::max(hi, 0.0)};
}

DelayBounds profile_bounds(const core::channels::Profile2& p, double duration_s) {
  const DelayBounds a = profile_bounds(p[0], duration_s);
  const DelayBounds b = profile_bounds(p[1], duration_s);
  return {std::min(a.min_s, b.min_s), std::max(a.max_s, b.max_s)};
}

TopicTiming topic_timing(const std::string& topic, double period_s, DelayBounds delay,
                         double margin_s) {
  if (!std::isfinite(period_s) || !(period_s > 0.0))
    throw std::invalid_argument(fmt::format("{}: period must be > 0 s (got {})", topic, period_s));
  if (!std::isfinite(margin_s) || !(margin_s >= 0.0))
    throw std::invalid_argument(fmt::format("{}: QoS margin must be >= 0 s (got {})", topic, margin_s));
  if (!std::isfinite(delay.min_s) || !std::isfinite(delay.max_s) || !(delay.min_s >= 0.0) ||
      !(delay.max_s >= delay.min_s))
    throw std::invalid_argument(fmt::format("{}: delay bounds must satisfy 0 <= min <= max (got [{}, {}] s)",
                                            topic, delay.min_s, delay.max_s));
  TopicTiming t;
  t.topic = topic;
  t.period_s = period_s;
  t.delay = delay;
  t.margin_s = margin_s;
  t.deadline_s = period_s + (delay.max_s - delay.min_s) + margin_s;
  t.lifespan_s = delay.max_s + margin_s;
  return t;
}

TopicTiming measurement_timing(const core::sim::Scenario& s, double margin_s) {
  return topic_timing(topics::kJointMeasurement, s.sim.dt_s,
                      profile_bounds(s.channels.output_delay_s, s.sim.duration_s), margin_s);
}

TopicTiming estimate_timing(const core::sim::Scenario& s, double margin_s) {
  return topic_timing(topics::kStateEstimate, s.sim.dt_s, {}, margin_s);
}

TopicTiming command_timing(const core::sim::Scenario& s, double margin_s) {
  return topic_timing(topics::kActuatorCommand, s.sim.dt_s,
                      profile_bounds(s.channels.input_delay_s, s.sim.duration_s), margin_s);
}

TopicTiming ground_truth_timing(const core::sim::Scenario& s, double margin_s) {
  return topic_timing(topics::kGroundTruth, s.sim.dt_s, {}, margin_s);
}

std::vector<TopicTiming> loop_timing(const core::sim::Scenario& s, double margin_s) {
  return {measurement_timing(s, margin_s), estimate_timing(s, margin_s), command_timing(s, margin_s),
          ground_truth_timing(s, margin_s)};
}

TopicTiming tap_timing(const TopicTiming& loop, const std::string& tap_topic, std::size_t every) {
  if (every == 0) throw std::invalid_argument(fmt::format("{}: a tap batch needs at least 1 step", tap_topic));
  return topic_timing(tap_topic, static_cast<double>(every) * loop.period_s, loop.delay, loop.margin_s);
}

std::string describe(const TopicTiming& t) {
  return fmt::format("{}: T_s {:g} ms, delay [{:g}, {:g}] ms, margin {:g} ms -> deadline {:g} ms, lifespan {:g} ms",
                     t.topic, 1e3 * t.period_s, 1e3 * t.delay.min_s, 1e3 * t.delay.max_s,
                     1e3 * t.margin_s, 1e3 * t.deadline_s, 1e3 * t.lifespan_s);
}

}  // namespace ptsurg::services
