#pragma once
// What the browser console shows, kept by `ptsurg console` (console_server.hpp):
// the open alarms, the plant's mode and the supervisor's answers, each service's
// heartbeat, the loop's samples for the plots, the open prescribed-time windows and
// the loop's health. Fed samples (from DDS threads), read as JSON (by the HTTP
// threads); every member function locks, so any thread may call any of them.
//
// Inputs:  on_alarm, on_safety_command, on_heartbeat (ptsurg/alarm, safety_command,
//          heartbeat); on_measurements, on_estimates, on_commands, on_truths (the loop taps)
// Outputs: snapshot() the page's state (JSON); points_since(seq) the plot rows after seq
//
// Plot rows: one per `plot_every_steps` steps, joined by step k from the four taps:
//   [t_s, θ1, θ2, r1, r2, θ̂1, θ̂2, y1, y2, f̂a1, f̂a2, f̂s1, f̂s2, u1, u2, us1, us2]
// (rad, N·m; null where a tap did not deliver that step within one second, e.g.
// GroundTruth without a simulated plant). The last `history_rows` are kept.
//
// Prescribed-time windows: a window opens at t0 when a time-base gain restarts (the
// controller's ρ or the observer's ρ_o drops below its previous value: a reference
// step or a fault onset restarted it, and it grows again at the next step: a gain
// released after its window drops and stays) and closes at t0 + T_p; it checks the bound
// of safety.pt_deadline (‖θ̂ − r‖ for the controller, ‖e_y‖ for the observer) as
// core/safety/deadline_monitor.hpp does. Only the gains' restarts are seen, so the
// window is the one the loop's blocks apply, not a copy of the supervisor's logic.

#include "core/sim/scenario.hpp"
#include "idl/alarm.h"
#include "idl/heartbeat.h"
#include "idl/safety.h"
#include "idl/tap.h"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace ptsurg::services::console {

/// The limits the page draws, from the run's scenario (defaults: the config structs').
struct ConsoleLimits {
  double actuator_threshold_nm = 0.03;  ///< safety.actuator_fault.threshold_nm
  double sensor_threshold_rad = 0.03;   ///< safety.sensor_fault.threshold_rad (before its motion margin)
  std::array<double, 2> u_max_nm{12.0, 12.0};  ///< channels.u_max_nm
  double controller_tp_s = 1.0;         ///< ptftc.timebase.tp_s
  double observer_tp_s = 1.0;           ///< observer.timebase.tp_s
  double tracking_bound_rad = 0.02;     ///< safety.pt_deadline.tracking_bound_rad
  double e_y_bound_rad = 0.02;          ///< safety.pt_deadline.e_y_bound_rad
  double dt_s = 0.001;                  ///< sim.dt_s
  double audio_pause_s = 120.0;         ///< safety.alarms.audio_pause_s

  static ConsoleLimits from(const core::sim::Scenario& s);
  nlohmann::json to_json() const;
};

class ConsoleState {
 public:
  static constexpr std::size_t kColumns = 17;
  using Row = std::array<double, kColumns>;  ///< NaN: not delivered (null in JSON)

  explicit ConsoleState(ConsoleLimits limits, std::size_t plot_every_steps = 20, std::size_t history_rows = 1500);

  void on_alarm(const idl::Alarm& a);
  void on_safety_command(const idl::SafetyCommand& c, std::int64_t source_ns);
  void on_heartbeat(const idl::Heartbeat& hb, std::int64_t now_ns);
  void on_measurements(const idl::JointMeasurementTap& tap);
  void on_estimates(const idl::StateEstimateTap& tap);
  void on_commands(const idl::ActuatorCommandTap& tap);
  void on_truths(const idl::GroundTruthTap& tap);
  void set_supervisor_present(bool present);

  /// Everything but the plot rows: alarms (open ones, highest priority first, then
  /// oldest), plant, supervisor, services, windows, loop health, limits.
  nlohmann::json snapshot(std::int64_t now_ns) const;
  /// Plot rows with sequence number > seq, and the newest sequence number.
  nlohmann::json points_since(std::uint64_t seq, std::uint64_t* newest) const;

  /// Bumped by every change the page shows as text (not by plot rows).
  std::uint64_t generation() const;

  /// An alarm by id (nullopt: never seen).
  std::optional<idl::Alarm> alarm(std::uint32_t id) const;
  /// The first SafetyCommand from `operator_id` written at or after `since_ns`
  /// (source time, ns since the epoch) that answers a RESUME (RESUME or NONE).
  std::optional<idl::SafetyCommand> resume_answer(const std::string& operator_id, std::int64_t since_ns) const;

 private:
  struct Pending {
    Row row;
    std::uint8_t parts = 0;  ///< bit per tap
    std::int64_t first_ns = 0;
  };
  struct Window {
    std::string block;  ///< "controller" | "observer"
    double t0_s = 0.0, tp_s = 0.0, bound_rad = 0.0, error_rad = 0.0;
  };
  struct Gain {
    double previous = 0.0;
    double drop_t_s = -1.0;  ///< the step of a drop not yet confirmed as a restart
  };
  struct ServiceSeen {
    idl::Heartbeat last;
    std::int64_t seen_ns = 0;
  };

  Pending& pending(std::uint64_t k, std::int64_t now_ns);  // under mutex_
  void flush_pending(std::int64_t now_ns, bool all);        // under mutex_
  void note_t(double t_s);                                  // under mutex_
  void restart_check(const char* block, double gain, Gain& g, double t_s, double tp_s, double bound);
  template <class Tap>
  void note_readers(const Tap& tap);

  ConsoleLimits limits_;
  std::size_t every_;
  std::size_t history_rows_;
  mutable std::mutex mutex_;
  std::uint64_t generation_ = 0;
  bool supervisor_present_ = false;
  std::map<std::uint32_t, idl::Alarm> alarms_;
  std::deque<std::pair<idl::SafetyCommand, std::int64_t>> commands_;
  std::map<std::string, ServiceSeen> services_;
  std::map<std::uint64_t, Pending> pending_;
  std::deque<std::pair<std::uint64_t, Row>> rows_;
  std::uint64_t seq_ = 0;
  double t_now_s_ = 0.0;
  Gain rho_c_, rho_o_;
  std::vector<Window> windows_;  ///< the last few, open or closed
  double audio_paused_until_s_ = -1.0;  ///< loop time; < 0: not paused
  double tracking_err_rad_ = 0.0, e_y_err_rad_ = 0.0;
  int plant_mode_ = -1;  ///< idl::PlantMode of the newest measurement, -1 none
  std::map<std::string, idl::ReaderHealth> readers_;  ///< by "writer/topic"
  std::deque<std::int64_t> jitter_ns_, latency_ns_;   ///< the last second of GroundTruth
  std::uint64_t periods_missed_ = 0, truths_ = 0;
};

}  // namespace ptsurg::services::console
