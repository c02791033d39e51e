#pragma once
// The safety supervisor: the detectors composed with the alarm model. Pure logic:
// fed one sample of everything it watches per step, it returns the alarm
// transitions of that step. The supervisor service (services/supervisor) and the
// single-process simulator (core/sim) both run it; the journal (safety_journal/)
// records its transitions before they are published.
//
// Inputs (SupervisorInput, one per step):
//   StateEstimate     ξ̂ = [θ̂; θ̂̇], ξ̂_fs, f̂_a, e_y           → sensor / actuator fault,
//                                                             prescribed-time deadline
//   reference         r                                       → tracking error ẑ = θ̂ − r
//   ActuatorCommand   u, saturation flags                     → persistent saturation
//   events            reference step, time-base restart      → prescribed-time deadline
//   health            last heartbeat per service, age / deadline misses / invalid
//                     count per topic                          → service lost, delay bound,
//                                                             invalid data
// Output: the transitions of the step (AlarmTransition), valid until the next call.
//
// Alarms (condition code × channel), registered at construction:
//   sensor_fault, actuator_fault, saturation_persistent   × joint  "theta_1", "theta_2"
//   pt_deadline_missed     × "observer_residual", "tracking_error"
//   delay_bound_exceeded, delay_bound_repeated             × timed topic
//   service_lost, service_never_appeared                   × service
//   invalid_data           × "StateEstimate", "ActuatorCommand", "ReferenceCommand", topics
//   journal_failure        × "journal"
// docs/safety.md lists each with its priority, trigger, latching and action.
//
// While the plant is held (SupervisorInput::plant_held) the consequences of the hold
// raise nothing: persistent saturation (the held plant ignores the command) and the
// tracking-error deadline (reference steps while held are not tracked, checks that
// fall due are not judged). Causes and independent faults still raise: delay bound,
// service lost, sensor and actuator faults, the observer residual, invalid data.
//
// step() does not allocate (checked by tests/unit/safety_test_supervisor.cpp).

#include "core/safety/alarm_model.hpp"
#include "core/safety/safety_config.hpp"

#include <array>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ptsurg::core::safety {

/// What the supervisor is built for: taken from the scenario (core/sim) or from the
/// services' configuration; not a scenario section of its own.
struct SupervisorSetup {
  double observer_tp_s = 1.0;                   ///< T_p,o (observer.timebase.tp_s)
  double controller_tp_s = 1.0;                 ///< T_p,c (controller.ptftc.timebase.tp_s)
  Vec2 output_delay_nominal_s = Vec2::Zero();   ///< nominal h per joint of the delay model
  std::vector<std::string> services;            ///< watched by heartbeat
  std::vector<TimedTopic> topics;               ///< with the delay model's d_max
};

struct SupervisorInput {
  bool has_estimate = false;  ///< a StateEstimate sample this step
  Vec4 xi_hat = Vec4::Zero();
  Vec2 fs_hat = Vec2::Zero();
  Vec2 fa_hat = Vec2::Zero();
  Vec2 e_y = Vec2::Zero();

  bool has_reference = false;
  Vec2 r_rad = Vec2::Zero();

  bool has_command = false;  ///< an ActuatorCommand sample this step
  Vec2 u_nm = Vec2::Zero();
  std::array<bool, kJoints> saturated{};

  bool reference_step = false;    ///< r jumped at this step
  bool timebase_restart = false;  ///< a time-base generator was restarted at this step

  /// The plant is in a safe hold (JointMeasurement mode != RUN): it applies its hold
  /// law and ignores the controller. Consequences of the hold are not new alarms
  /// (docs/safety.md "Alarms while held"): the controller's saturation is not the
  /// actuator's, and tracking is not attempted (no tracking-error deadline).
  bool plant_held = false;

  std::span<const double> heartbeat_s;     ///< per SupervisorSetup::services, NaN = never
  std::span<const TopicHealth> topics;     ///< per SupervisorSetup::topics
};

class Supervisor {
 public:
  /// Validates config and setup (ConfigError with the dotted key).
  Supervisor(const SafetyConfig& config, const SupervisorSetup& setup);

  /// One sample at t_s (non-decreasing; an earlier t_s is ignored and counted).
  std::span<const AlarmTransition> step(const SupervisorInput& in, double t_s);

  /// Operator commands; each returns its own transitions.
  std::span<const AlarmTransition> acknowledge(AlarmId id, double t_s);
  std::span<const AlarmTransition> pause_audio(double t_s);
  /// Journaled alarms after a restart (AlarmModel::restore rules).
  std::span<const AlarmTransition> restore(std::span<const Alarm> saved, double t_s);
  /// The journal failed (or recovered). Appends to the transitions of the current
  /// batch, so that the caller publishes them with the ones it could not journal.
  std::span<const AlarmTransition> set_journal_fault(bool failed, double t_s, std::string_view reason);

  const AlarmModel& model() const { return model_; }
  std::span<const AlarmTransition> transitions() const { return model_.transitions(); }
  std::size_t out_of_order_steps() const { return out_of_order_; }
  /// Joint channel names, "theta_1", "theta_2".
  static std::string_view joint_channel(int joint);

 private:
  void fault_edge(std::size_t slot, const Debouncer::Edge& e, double t_s, double value,
                  std::string_view message);

  SafetyConfig config_;
  SupervisorSetup setup_;
  AlarmModel model_;
  SensorFaultDetector sensor_;
  ActuatorFaultDetector actuator_;
  double last_reference_step_s_ = -std::numeric_limits<double>::infinity();
  DeadlineMonitor deadline_;
  DelayMonitor delay_;
  ServiceMonitor services_;
  SaturationDetector saturation_;
  InvalidDataMonitor invalid_;

  std::array<std::size_t, kJoints> sensor_slot_{}, actuator_slot_{}, saturation_slot_{};
  std::array<std::size_t, DeadlineMonitor::kChannels> deadline_slot_{};
  std::vector<std::size_t> delay_slot_, repeated_slot_, lost_slot_, never_slot_, invalid_slot_;
  std::vector<std::size_t> topic_source_;  // invalid-data source of each topic
  std::size_t journal_slot_ = 0;
  std::size_t src_estimate_ = 0, src_command_ = 0, src_reference_ = 0;
  std::vector<std::uint64_t> topic_invalid_;  // last cumulative count per topic
  std::vector<bool> topic_invalid_seen_;
  double last_t_s_ = -std::numeric_limits<double>::infinity();
  std::size_t out_of_order_ = 0;
  AlarmMessage msg_;  // scratch for formatting
};

}  // namespace ptsurg::core::safety
