#include "core/safety/actuator_fault_detector.hpp"

#include <cmath>

namespace ptsurg::core::safety {

void ActuatorFaultConfig::validate(const std::string& prefix) const {
  check::positive(prefix + ".threshold_nm", threshold_nm);
  check::non_negative(prefix + ".clear_nm", clear_nm);
  if (!(clear_nm < threshold_nm))
    throw ConfigError(prefix + ".clear_nm", "must be < threshold_nm (hysteresis; got " +
                                                std::to_string(clear_nm) + " >= " +
                                                std::to_string(threshold_nm) + ")");
  check::non_negative(prefix + ".persistence_s", persistence_s);
  check::non_negative(prefix + ".clear_persistence_s", clear_persistence_s);
}

ActuatorFaultDetector::ActuatorFaultDetector(const ActuatorFaultConfig& config) : config_(config) {
  config_.validate();
  reset();
}

void ActuatorFaultDetector::reset() {
  for (auto& d : debounce_) d = Debouncer(config_.persistence_s, config_.clear_persistence_s);
  reported_.fill(false);
  onset_s_.fill(0.0);
  result_ = {};
}

const ActuatorFaultDetector::Result& ActuatorFaultDetector::step(
    double t_s, const Vec2& fa_hat_nm, const std::array<bool, kJoints>& inhibit) {
  for (std::size_t j = 0; j < static_cast<std::size_t>(kJoints); ++j) {
    JointResult& r = result_[j];
    r.edge = {};
    r.estimate_nm = fa_hat_nm(static_cast<int>(j));
    const Debouncer::Edge e =
        debounce_[j].step_abs(t_s, r.estimate_nm, config_.threshold_nm, config_.clear_nm);
    if (e.raised) onset_s_[j] = e.onset_s;
    // Reported while the evidence holds: after an inhibition, only if f̂_a is still above
    // the threshold (not merely inside the hysteresis band).
    if (debounce_[j].active() && !reported_[j] && !inhibit[j] &&
        std::abs(r.estimate_nm) > config_.threshold_nm) {
      reported_[j] = true;
      r.edge.raised = true;
      r.edge.onset_s = onset_s_[j];
    } else if (!debounce_[j].active() && reported_[j]) {
      reported_[j] = false;
      r.edge.cleared = true;
    }
  }
  return result_;
}

}  // namespace ptsurg::core::safety
