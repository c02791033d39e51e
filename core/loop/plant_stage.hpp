#pragma once
// PlantStage: the plant's share of the loop — the robot (core::sim::Plant, RK4 of
// eqs. 5–7), its actuator and sensor channels (eq. 9) and the plant guard
// (plant_guard.hpp: run/hold modes, last valid command, command deadline). The
// plant service (services/plant) is this stage on the bus; `ptsurg sim` composes it
// with the other stages in one process (core/sim/simulator.cpp).
//
// Per control step k (t_k = k·dt), in this order:
//   measure(t_k, safety)  a pending SafetyAction (HOLD / RESUME) takes effect, then
//                         y_k = θ(t_k − h) + f_s                  → Measurement k
//   step(command k, dt)   a step without its command past the command deadline
//                         holds the plant (kHoldCommandDeadline); the guard picks
//                         u_k; push u_k into the actuator; ground truth k; the
//                         plant integrates over [t_k, t_k + dt]   → Truth k
// Measurement and Truth mirror idl::JointMeasurement and idl::GroundTruth field for
// field (same names, same units). diverged() is the loop's one divergence rule:
// a non-finite state or |θ| beyond 4π.
//
// Inputs:  ActuatorCommand k (u, u_s) or none, SafetyAction, the loop clock t_k
// Outputs: JointMeasurement k, GroundTruth k

#include "core/channels/channels.hpp"
#include "core/loop/plant_guard.hpp"
#include "core/sim/plant.hpp"

#include <memory>

namespace ptsurg::core::loop {

enum class SafetyAction : std::uint8_t { kNone = 0, kHold = 1, kResume = 2 };

struct PlantStageConfig {
  model::RobotParams plant;  ///< the true plant
  int substeps = 4;
  channels::ChannelsConfig channels;
  double dt_s = 1e-3;
  Vec2 theta0_rad = Vec2::Zero();
  Vec2 theta_dot0_rad_s = Vec2::Zero();
  PlantGuardConfig guard;  ///< command_deadline_s on the loop clock

  void validate() const;  ///< ConfigError naming the key
};

class PlantStage {
 public:
  struct Command {  ///< idl::ActuatorCommand's share for the plant
    Vec2 u_nm = Vec2::Zero();
    Vec2 u_s_nm = Vec2::Zero();
  };
  struct Measurement {  ///< idl::JointMeasurement
    double t_s = 0.0;
    Vec2 y_rad = Vec2::Zero();
    Vec2 u_applied_nm = Vec2::Zero();  ///< u_τ(t_{k−1}), the signal the actuator applied at k − 1
    Vec2 u_s_nm = Vec2::Zero();        ///< the u_s the plant took for step k − 1
    PlantMode mode = PlantMode::kRun;
  };
  struct Truth {  ///< idl::GroundTruth (simulation only)
    double t_s = 0.0;
    Vec2 theta_rad = Vec2::Zero(), theta_dot_rad_s = Vec2::Zero();
    Vec2 f_a_nm = Vec2::Zero(), f_s_rad = Vec2::Zero();
    Vec2 tau_s = Vec2::Zero(), h_s = Vec2::Zero();
    Vec2 force_nm = Vec2::Zero();
    Vec3 tip_m = Vec3::Zero();
    bool command_held = false;  ///< not the controller's command of this step
    PlantGuard::Applied applied;  ///< what the actuator was given
  };
  struct State {
    Measurement last;  ///< the measurement of the current step
    Vec2 u_applied_prev = Vec2::Zero();
    Vec2 u_s_prev = Vec2::Zero();
  };

  explicit PlantStage(const PlantStageConfig& config);
  void reset();

  /// The start of step k at t_s: applies `safety`, then measures.
  const Measurement& measure(double t_s, SafetyAction safety = SafetyAction::kNone);
  /// The rest of step k: `command` is the controller's valid command of the step,
  /// nullptr if none arrived. Integrates the plant over [t, t + dt_s].
  const Truth& step(const Command* command, double dt_s);

  /// The loop's divergence rule: non-finite θ or θ̇, or |θ| beyond 4π.
  bool diverged() const;

  const PlantGuard& guard() const { return guard_; }
  const State& state() const { return state_; }
  const sim::Plant& plant() const { return plant_; }
  const channels::ActuatorChannel& actuator() const { return actuator_; }
  const channels::SensorChannel& sensor() const { return sensor_; }

 private:
  PlantStageConfig config_;
  sim::Plant plant_;
  channels::ActuatorChannel actuator_;
  channels::SensorChannel sensor_;
  PlantGuard guard_;
  State state_;
  Truth truth_;
};

}  // namespace ptsurg::core::loop
