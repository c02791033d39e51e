#include "core/safety/delay_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace ptsurg::core::safety {

void DelayBoundConfig::validate(const std::string& prefix) const {
  check::non_negative(prefix + ".margin_s", margin_s);
  check::non_negative(prefix + ".clear_persistence_s", clear_persistence_s);
  if (repeat_count < 1 || repeat_count > 1000)
    throw ConfigError(prefix + ".repeat_count",
                      "must be an integer in [1, 1000] (got " + std::to_string(repeat_count) + ")");
  check::positive(prefix + ".repeat_window_s", repeat_window_s);
}

DelayMonitor::DelayMonitor(const DelayBoundConfig& config, std::vector<TimedTopic> topics)
    : config_(config), topics_(std::move(topics)) {
  config_.validate();
  for (const auto& t : topics_)
    if (std::isnan(t.d_max_s) || t.d_max_s < 0.0)
      throw ConfigError("channels", "d_max of topic '" + t.name + "' must be >= 0 or +inf");
  state_.resize(topics_.size());
  result_.resize(topics_.size());
  reset();
}

void DelayMonitor::reset() {
  for (State& s : state_) {
    s.seen = false;
    s.misses = 0;
    s.bound = Debouncer(0.0, config_.clear_persistence_s);
    s.repeated = Debouncer(0.0, config_.repeat_window_s);
    s.recent.assign(static_cast<std::size_t>(config_.repeat_count),
                    -std::numeric_limits<double>::infinity());
    s.next = 0;
  }
}

std::span<const DelayMonitor::TopicResult> DelayMonitor::step(double t_s,
                                                             std::span<const TopicHealth> health) {
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    TopicResult& r = result_[i];
    State& s = state_[i];
    r = TopicResult{};
    if (i >= health.size()) continue;
    const TopicHealth& h = health[i];
    r.age_s = h.age_s;
    if (!s.seen) {
      s.seen = true;
      s.misses = h.deadline_misses;
    }
    if (h.deadline_misses > s.misses) r.new_misses = h.deadline_misses - s.misses;
    s.misses = std::max(s.misses, h.deadline_misses);
    const bool late = std::isfinite(h.age_s) && h.age_s > topics_[i].d_max_s + config_.margin_s;
    const std::uint64_t violations = r.new_misses + (late ? 1 : 0);
    r.violation = violations > 0;

    r.bound = s.bound.step(t_s, r.violation, !r.violation);  // persistence 0: raises at once
    const auto n = std::min<std::uint64_t>(violations, s.recent.size());
    for (std::uint64_t k = 0; k < n; ++k) {
      s.recent[s.next] = t_s;
      s.next = (s.next + 1) % s.recent.size();
    }
    // The oldest of the last repeat_count violations is at s.recent[s.next].
    const bool repeated = r.violation && t_s - s.recent[s.next] <= config_.repeat_window_s;
    r.repeated = s.repeated.step(t_s, repeated, !r.violation);
  }
  return result_;
}

}  // namespace ptsurg::core::safety
