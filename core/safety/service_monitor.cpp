#include "core/safety/service_monitor.hpp"

#include <cmath>

namespace ptsurg::core::safety {

void ServiceConfig::validate(const std::string& prefix) const {
  check::positive(prefix + ".heartbeat_timeout_s", heartbeat_timeout_s);
  check::positive(prefix + ".startup_timeout_s", startup_timeout_s);
}

ServiceMonitor::ServiceMonitor(const ServiceConfig& config, std::vector<std::string> services)
    : config_(config), services_(std::move(services)) {
  config_.validate();
  lost_.resize(services_.size());
  never_.resize(services_.size());
  result_.resize(services_.size());
  reset();
}

void ServiceMonitor::reset() {
  for (auto& d : lost_) d = Debouncer(0.0, 0.0);
  for (auto& d : never_) d = Debouncer(0.0, 0.0);
  t_start_s_ = std::numeric_limits<double>::quiet_NaN();
}

void ServiceMonitor::start(double t_s) { t_start_s_ = t_s; }

std::span<const ServiceMonitor::ServiceResult> ServiceMonitor::step(
    double t_s, std::span<const double> heartbeat_s) {
  if (std::isnan(t_start_s_)) t_start_s_ = t_s;
  for (std::size_t i = 0; i < services_.size(); ++i) {
    ServiceResult& r = result_[i];
    const double last = i < heartbeat_s.size() ? heartbeat_s[i]
                                               : std::numeric_limits<double>::quiet_NaN();
    const bool heard = std::isfinite(last);
    r.silence_s = heard ? t_s - last : t_s - t_start_s_;
    const bool silent = heard && r.silence_s > config_.heartbeat_timeout_s;
    r.lost = lost_[i].step(t_s, silent, heard && !silent);
    if (r.lost.raised) r.lost.onset_s = last + config_.heartbeat_timeout_s;
    const bool late = !heard && t_s - t_start_s_ > config_.startup_timeout_s;
    r.never_appeared = never_[i].step(t_s, late, heard);
    if (r.never_appeared.raised) r.never_appeared.onset_s = t_start_s_ + config_.startup_timeout_s;
  }
  return result_;
}

}  // namespace ptsurg::core::safety
