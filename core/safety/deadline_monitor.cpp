#include "core/safety/deadline_monitor.hpp"

#include <cmath>

namespace ptsurg::core::safety {

void PtDeadlineConfig::validate(const std::string& prefix) const {
  check::positive(prefix + ".e_y_bound_rad", e_y_bound_rad);
  check::non_negative(prefix + ".e_y_clear_rad", e_y_clear_rad);
  if (!(e_y_clear_rad < e_y_bound_rad))
    throw ConfigError(prefix + ".e_y_clear_rad", "must be < e_y_bound_rad (hysteresis)");
  check::positive(prefix + ".tracking_bound_rad", tracking_bound_rad);
  check::non_negative(prefix + ".tracking_clear_rad", tracking_clear_rad);
  if (!(tracking_clear_rad < tracking_bound_rad))
    throw ConfigError(prefix + ".tracking_clear_rad", "must be < tracking_bound_rad (hysteresis)");
  check::non_negative(prefix + ".persistence_s", persistence_s);
  check::non_negative(prefix + ".clear_persistence_s", clear_persistence_s);
}

std::string_view to_string(PtEvent e) {
  switch (e) {
    case PtEvent::kTimebaseRestart: return "time-base restart";
    case PtEvent::kReferenceStep: return "reference step";
    case PtEvent::kFaultOnset: return "fault onset";
  }
  return "?";
}

DeadlineMonitor::DeadlineMonitor(const PtDeadlineConfig& config, double observer_tp_s,
                                 double controller_tp_s)
    : config_(config) {
  config_.validate();
  check::positive("observer.timebase.tp_s", observer_tp_s);
  check::positive("controller.ptftc.timebase.tp_s", controller_tp_s);
  tp_s_ = {observer_tp_s, controller_tp_s};
  bound_ = {config_.e_y_bound_rad, config_.tracking_bound_rad};
  clear_ = {config_.e_y_clear_rad, config_.tracking_clear_rad};
  reset();
}

void DeadlineMonitor::reset() {
  checks_ = {};
  for (auto& c : channels_) c = Debouncer(0.0, config_.clear_persistence_s);
  dropped_ = 0;
  result_ = {};
}

void DeadlineMonitor::on_event(PtEvent event, double t0_s) {
  Check* slot = nullptr;
  for (Check& c : checks_)
    if (!c.used) {
      slot = &c;
      break;
    }
  if (slot == nullptr) {  // full: drop the oldest
    slot = &checks_[0];
    for (Check& c : checks_)
      if (c.t0_s < slot->t0_s) slot = &c;
    ++dropped_;
  }
  *slot = Check{};
  slot->used = true;
  slot->event = event;
  slot->t0_s = t0_s;
}

std::size_t DeadlineMonitor::pending() const {
  std::size_t n = 0;
  for (const Check& c : checks_) n += c.used ? 1 : 0;
  return n;
}

void DeadlineMonitor::drop_pending(Channel ch) {
  for (Check& c : checks_)
    if (c.used) c.done[ch] = true;
  for (Check& c : checks_)
    if (c.used && c.done[kObserver] && c.done[kTracking]) c.used = false;
}

const DeadlineMonitor::Result& DeadlineMonitor::step(double t_s, double e_y_norm_rad,
                                                     double tracking_norm_rad) {
  const std::array<double, kChannels> err{e_y_norm_rad, tracking_norm_rad};
  for (std::size_t ch = 0; ch < kChannels; ++ch) {
    ChannelResult& r = result_[ch];
    r.edge = {};
    r.error_rad = err[ch];
    if (std::isnan(err[ch])) continue;
    for (Check& c : checks_) {
      if (!c.used || c.done[ch]) continue;
      const double deadline = c.t0_s + tp_s_[ch];
      if (t_s < deadline - kTimeTolerance_s) continue;
      if (!c.recorded[ch]) {  // the first sample at or after the deadline
        c.recorded[ch] = true;
        c.error_at_deadline[ch] = err[ch];
      }
      if (!(err[ch] > bound_[ch])) {
        c.done[ch] = true;  // inside the bound: the promise is kept
        continue;
      }
      if (t_s - deadline < config_.persistence_s - kTimeTolerance_s) continue;  // confirming
      c.done[ch] = true;
      const Debouncer::Edge e = channels_[ch].raise_now(t_s, c.t0_s);
      if (e.raised) {
        r.edge = e;
        r.failure = {c.event, c.t0_s, tp_s_[ch], c.error_at_deadline[ch], bound_[ch]};
      }
    }
    if (!r.edge.raised) {
      const Debouncer::Edge e = channels_[ch].step(t_s, false, err[ch] < clear_[ch]);
      if (e.cleared) r.edge = e;
    }
  }
  for (Check& c : checks_)
    if (c.used && c.done[kObserver] && c.done[kTracking]) c.used = false;
  return result_;
}

}  // namespace ptsurg::core::safety
