#include "core/safety/invalid_data_monitor.hpp"

namespace ptsurg::core::safety {

void InvalidDataConfig::validate(const std::string& prefix) const {
  check::non_negative(prefix + ".clear_persistence_s", clear_persistence_s);
}

InvalidDataMonitor::InvalidDataMonitor(const InvalidDataConfig& config,
                                       std::vector<std::string> sources)
    : config_(config), sources_(std::move(sources)) {
  config_.validate();
  pending_.resize(sources_.size());
  debounce_.resize(sources_.size());
  result_.resize(sources_.size());
  reset();
}

void InvalidDataMonitor::reset() {
  for (auto& d : debounce_) d = Debouncer(0.0, config_.clear_persistence_s);
  for (auto& p : pending_) p = 0;
  for (auto& r : result_) r = SourceResult{};
}

std::span<const InvalidDataMonitor::SourceResult> InvalidDataMonitor::step(double t_s) {
  for (std::size_t i = 0; i < sources_.size(); ++i) {
    SourceResult& r = result_[i];
    r.invalid = pending_[i];
    r.total += pending_[i];
    pending_[i] = 0;
    r.edge = debounce_[i].step(t_s, r.invalid > 0, r.invalid == 0);
  }
  return result_;
}

}  // namespace ptsurg::core::safety
