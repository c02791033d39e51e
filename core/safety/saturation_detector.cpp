#include "core/safety/saturation_detector.hpp"

namespace ptsurg::core::safety {

void SaturationConfig::validate(const std::string& prefix) const {
  check::non_negative(prefix + ".persistence_s", persistence_s);
  check::non_negative(prefix + ".clear_persistence_s", clear_persistence_s);
}

SaturationDetector::SaturationDetector(const SaturationConfig& config) : config_(config) {
  config_.validate();
  reset();
}

void SaturationDetector::reset() {
  for (auto& d : debounce_) d = Debouncer(config_.persistence_s, config_.clear_persistence_s);
  result_ = {};
}

const SaturationDetector::Result& SaturationDetector::step(
    double t_s, const std::array<bool, kJoints>& saturated) {
  for (std::size_t j = 0; j < debounce_.size(); ++j)
    result_[j] = debounce_[j].step(t_s, saturated[j], !saturated[j]);
  return result_;
}

}  // namespace ptsurg::core::safety
