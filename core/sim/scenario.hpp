#pragma once
// A scenario fully specifies one closed-loop run: the robot, the uncertainty of
// the nominal model, the reference, the fault/delay/saturation channels, the
// observer, the controllers and the metric definitions. It is what a scenario
// file (deploy/scenarios/*.yaml) is loaded into; every key of the file is a
// field here with the same name. validate() names the dotted key on failure.

#include "core/channels/channels.hpp"
#include "core/controller/controller_config.hpp"
#include "core/model/robot_model.hpp"
#include "core/observer/observer_config.hpp"
#include "core/safety/safety_config.hpp"

#include <string>
#include <vector>

namespace ptsurg::core::sim {

struct SimConfig {
  double duration_s = 30.0;
  double dt_s = 1.0e-3;   ///< control period
  int plant_substeps = 4; ///< RK4 substeps of the plant per control period
  /// A lost-command drill for `ptsurg sim`: the ActuatorCommands of the steps with
  /// command_loss_s(0) <= t_k < command_loss_s(1) never reach the plant (each is one
  /// deadline miss of the plant's ActuatorCommand reader). [0, 0]: none.
  Vec2 command_loss_s = Vec2::Zero();
  bool command_lost(double t_s) const { return t_s >= command_loss_s(0) && t_s < command_loss_s(1); }
  void validate(const std::string& prefix = "sim") const;
};

/// Multiplicative mismatch between the true plant and the nominal model the
/// observer and controllers use (the paper's "parametric uncertainties").
struct Uncertainty {
  double mass_scale = 1.0;
  double stiffness_scale = 1.0;
  double damping_scale = 1.0;
  void validate(const std::string& prefix = "uncertainty") const;  ///< each in [0.1, 10]
};

struct ReferenceStep {
  double t_s = 0.0;
  Vec2 value_rad = Vec2::Zero();
};

/// r(t): piecewise-constant steps, or per-joint sinusoids offset + a·sin(ω t + φ).
///
/// Shaping (steps only), as a master console would send a commanded move:
///   none      the steps as printed (r jumps at t_i; ṙ = r̈ = 0)
///   min_jerk  each step i ≥ 1 becomes a minimum-jerk move from the previous target
///             r_{i−1} to r_i over T_i starting at t_i, s = (t − t_i)/T_i ∈ [0, 1]:
///               r = r_{i−1} + Δ(10s³ − 15s⁴ + 6s⁵),  ṙ = Δ/T (30s² − 60s³ + 30s⁴),
///               r̈ = Δ/T² (60s − 180s² + 120s³),   Δ = r_i − r_{i−1}
///             with one T_i for both joints (a coordinated move), the shortest that
///             keeps |ṙ_j| ≤ max_speed_rad_s and |r̈_j| ≤ max_accel_rad_s2:
///               T_i = max_j max(1.875 |Δ_j| / v_max, sqrt(5.7735 |Δ_j| / a_max))
///             (1.875 and 10/√3 are the peak velocity and acceleration of the unit move).
///             A move must end before the next step starts (validate()).
struct ReferenceConfig {
  enum class Kind { kSteps, kSinusoid };
  enum class Shaping { kNone, kMinJerk };
  Kind kind = Kind::kSteps;
  std::vector<ReferenceStep> steps{};     ///< sorted by t_s, first at t = 0
  channels::Profile2 sinusoid{};          ///< onset/until ignored
  Shaping shaping = Shaping::kNone;
  double max_speed_rad_s = 1.0;           ///< min_jerk: peak joint rate of a move
  double max_accel_rad_s2 = 10.0;         ///< min_jerk: peak joint acceleration of a move

  /// Duration T_i of step i's move (0 without shaping or for i = 0).
  double transition_s(std::size_t i) const;
  /// The target: the unshaped step value at t (= value() without shaping).
  Vec2 step_value(double t_s) const;
  Vec2 value(double t_s) const;
  Vec2 velocity(double t_s) const;        ///< 0 for unshaped steps (events instead)
  Vec2 acceleration(double t_s) const;
  /// Times after t = 0 where r jumps (the reference-step events of the metrics).
  std::vector<double> event_times() const;
  void validate(const std::string& prefix = "reference") const;
};

struct MetricsConfig {
  double settling_fraction = 0.02;   ///< band = fraction · |step| per joint
  double settling_floor_rad = 0.005; ///< … but never narrower than this
  double recovery_band_rad = 0.02;   ///< |θ − r| band defining recovery from a fault
  double transient_s = 1.0;          ///< excluded after each event for max_abs_after_transient
  double pt_error_bound_rad = 0.02;  ///< bound on ‖e_y‖, ‖ẑ‖ checked at t0 + T_p
  /// The physical range of the state: a run with |θ_j| > physical_theta_max_rad or
  /// |θ̇_j| > physical_theta_dot_max_rad_s at any step is flagged as diverged and
  /// left out of the settling, tracking and effort figures (docs/control-design.md §6).
  double physical_theta_max_rad = M_PI;
  double physical_theta_dot_max_rad_s = 1000.0;
  void validate(const std::string& prefix = "metrics") const;
};

struct Scenario {
  std::string name = "unnamed";
  std::string description;
  SimConfig sim{};
  model::RobotParams robot{};
  Uncertainty uncertainty{};
  Vec2 initial_theta_rad = Vec2::Zero();
  Vec2 initial_theta_dot_rad_s = Vec2::Zero();
  ReferenceConfig reference{};
  channels::ChannelsConfig channels{};
  observer::ObserverConfig observer{};
  controller::ControllerKind controller = controller::ControllerKind::kPtftc;
  controller::PtftcConfig ptftc{};
  controller::SmcConfig smc{};
  controller::PidConfig pid{};
  MetricsConfig metrics{};
  safety::SafetyConfig safety{};  ///< the supervisor's alarm model and detectors

  /// The true plant: robot with the uncertainty applied.
  model::RobotParams plant_params() const;
  /// The observer runs: ptftc, or a baseline with use_observer.
  bool uses_observer() const;
  void validate() const;  ///< throws ConfigError(dotted key, reason)
  /// Prescribed times that cannot be met (docs/control-design.md §0): a T_p shorter than the
  /// delay bound its loop must cross, or than the time the actuator limit allows for the
  /// largest reference step. One message per problem, naming the key and the bound.
  std::vector<std::string> feasibility_warnings() const;
};

/// The fault-free variant of a scenario (`ptsurg compare`): the same scenario with
/// the actuator and sensor faults removed and every delay or disturbance profile
/// that starts after t = 0 (the events the metrics book as faults) removed too.
/// Profiles active from t = 0 (the nominal delays, a standing disturbance) stay.
Scenario fault_free_variant(const Scenario& scenario);

}  // namespace ptsurg::core::sim
