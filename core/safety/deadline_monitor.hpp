#pragma once
// Prescribed-time deadline monitor. After each event at t0 — a time-base restart,
// a reference step, a detected fault onset — the promise of the prescribed-time
// design is that the errors are inside their bounds by t0 + T_p:
//
//   observer residual   ‖e_y(t)‖ ≤ e_y_bound_rad          at t = t0 + T_p,o
//   tracking error      ‖ẑ(t)‖ = ‖θ̂ − r‖ ≤ tracking_bound_rad at t = t0 + T_p,c
//
// (T_p,o of the observer's time base, T_p,c of the controller's.) A check fails when
// the error is above its bound at the deadline and stays above it for persistence_s
// (0: the first sample at or after the deadline decides). A failure raises the
// channel (observer or tracking) with the event, T_p and the error reached; the
// channel clears when its error stays below its clear value for clear_persistence_s.
// Up to kMaxPending checks are outstanding; beyond that the oldest is dropped (counted).
//
// Inputs:  on_event(kind, t0); step(t_s, ‖e_y‖, ‖ẑ‖)
// Outputs: per channel a raise/clear edge and the failed check

#include "core/common.hpp"
#include "core/safety/debouncer.hpp"

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>

namespace ptsurg::core::safety {

struct PtDeadlineConfig {
  double e_y_bound_rad = 0.02;        ///< bound on ‖e_y‖ at t0 + T_p,o
  double e_y_clear_rad = 0.01;        ///< ‖e_y‖ below this clears; < e_y_bound_rad
  double tracking_bound_rad = 0.02;   ///< bound on ‖θ̂ − r‖ at t0 + T_p,c
  double tracking_clear_rad = 0.01;   ///< ‖θ̂ − r‖ below this clears; < tracking_bound_rad
  double persistence_s = 0.0;         ///< the error must stay above the bound this long
  double clear_persistence_s = 0.5;   ///< below the clear value this long clears

  void validate(const std::string& prefix = "safety.pt_deadline") const;
};

enum class PtEvent : std::uint8_t { kTimebaseRestart, kReferenceStep, kFaultOnset };
std::string_view to_string(PtEvent e);

class DeadlineMonitor {
 public:
  static constexpr std::size_t kMaxPending = 8;
  enum Channel : std::size_t { kObserver = 0, kTracking = 1, kChannels = 2 };

  struct Failure {
    PtEvent event = PtEvent::kTimebaseRestart;
    double t0_s = 0.0;
    double tp_s = 0.0;
    double error_rad = 0.0;  ///< at the deadline
    double bound_rad = 0.0;
  };
  struct ChannelResult {
    Debouncer::Edge edge;
    Failure failure;  ///< with edge.raised
    double error_rad = 0.0;
  };
  using Result = std::array<ChannelResult, kChannels>;

  DeadlineMonitor(const PtDeadlineConfig& config, double observer_tp_s, double controller_tp_s);

  /// Schedules the checks of an event at t0_s.
  void on_event(PtEvent event, double t0_s);
  const Result& step(double t_s, double e_y_norm_rad, double tracking_norm_rad);

  std::size_t pending() const;
  /// Drops the outstanding checks of one channel (e.g. tracking while the plant is
  /// held: the promise is not being attempted, so it is neither kept nor broken).
  void drop_pending(Channel ch);
  std::size_t dropped() const { return dropped_; }
  bool active(Channel c) const { return channels_[c].active(); }
  void reset();

 private:
  struct Check {
    bool used = false;
    PtEvent event = PtEvent::kTimebaseRestart;
    double t0_s = 0.0;
    std::array<bool, kChannels> done{};
    std::array<bool, kChannels> recorded{};
    std::array<double, kChannels> error_at_deadline{};
  };

  PtDeadlineConfig config_;
  std::array<double, kChannels> tp_s_{};
  std::array<double, kChannels> bound_{};
  std::array<double, kChannels> clear_{};
  std::array<Check, kMaxPending> checks_{};
  std::array<Debouncer, kChannels> channels_{};
  std::size_t dropped_ = 0;
  Result result_{};
};

}  // namespace ptsurg::core::safety
