#pragma once
// The plant guard: what the plant applies each step — the controller's command, the
// last valid one, or the hold law's — and its run/hold mode (docs/safety.md §8).
// Pure logic, the one place of this policy: the plant service (services/plant) and
// the single-process loop (core/sim/simulator.cpp, through PlantStage) both run it.
//
// Modes (they mirror idl::PlantMode):
//   kRun                  the controller's command of the step, if valid; without one,
//                         the last valid command (the step is "held": command_held)
//   kHoldSupervisor       a SafetyCommand HOLD; only RESUME lifts it
//   kHoldCommandDeadline  no valid command for the command deadline; a supervisor
//                         HOLD takes it over (then RESUME lifts it), RESUME lifts it
// While held, the plant applies core::safety::HoldLaw engaged at the posture it
// measured when the hold began, and ignores the controller. After a hold the
// fallback for a step without a valid command is the hold command, never the
// controller's command from before the hold.
//
// The command deadline is checked on the caller's clock (wall time in a realtime
// plant service; loop time t_k in `ptsurg sim`): deadline_expired(now) is true
// when running and no valid command has arrived for longer than the deadline.
//
// Inputs:  the step's command (u, u_s) or none, the measured posture y at a hold,
//          HOLD / RESUME, the clock
// Outputs: u and u_s to apply, whether the step was held, the mode

#include "core/common.hpp"
#include "core/model/robot_model.hpp"
#include "core/safety/hold_law.hpp"

#include <cstdint>
#include <limits>
#include <string>

namespace ptsurg::core::loop {

enum class PlantMode : std::uint8_t { kRun = 0, kHoldSupervisor = 1, kHoldCommandDeadline = 2 };

std::string_view to_string(PlantMode mode);

struct PlantGuardConfig {
  model::RobotParams nominal;  ///< the hold law's model
  Vec2 u_max_nm = Vec2::Constant(std::numeric_limits<double>::infinity());
  /// No valid command for this long (on the caller's clock) holds the plant; +inf: never.
  double command_deadline_s = std::numeric_limits<double>::infinity();

  /// ConfigError naming the key (prefix.command_deadline_s, prefix.u_max_nm).
  void validate(const std::string& prefix = "plant_guard") const;
};

class PlantGuard {
 public:
  struct State {
    PlantMode mode = PlantMode::kRun;
    Vec2 last_valid_u = Vec2::Zero();    ///< the fallback command
    Vec2 last_valid_u_s = Vec2::Zero();  ///< its u_s
    double last_valid_command_s = 0.0;   ///< when the last valid command arrived (caller's clock)
    std::uint64_t holds_entered = 0;
    std::uint64_t commands_held = 0;     ///< steps without the controller's command applied
  };
  struct Applied {
    Vec2 u = Vec2::Zero();    ///< pushed into the actuator channel
    Vec2 u_s = Vec2::Zero();  ///< the controller's saturated command, or the hold command
    bool held = false;        ///< not the controller's command of this step
  };

  explicit PlantGuard(const PlantGuardConfig& config);

  /// Back to kRun with zero fallback; `now_s` starts the command deadline.
  void reset(double now_s = 0.0);

  /// Enters `mode` (a hold mode), engaging the hold law at y_rad if not held yet.
  /// A supervisor hold is not downgraded to a deadline hold. Returns true if the mode changed.
  bool hold(PlantMode mode, const Vec2& y_rad);
  /// Lifts a hold; `now_s` restarts the command deadline. Returns true if it was held.
  bool resume(double now_s);
  /// Running and no valid command for longer than the deadline at now_s.
  bool deadline_expired(double now_s) const;

  /// The step's command: `u`/`u_s` the controller's valid command, or nullptr if
  /// none arrived; received_s is when it arrived (restarts the deadline).
  Applied apply(const Vec2* u, const Vec2* u_s, double received_s);

  bool holding() const { return state_.mode != PlantMode::kRun; }
  PlantMode mode() const { return state_.mode; }
  const State& state() const { return state_; }
  const safety::HoldLaw& hold_law() const { return hold_law_; }
  const PlantGuardConfig& config() const { return config_; }

 private:
  PlantGuardConfig config_;
  safety::HoldLaw hold_law_;
  State state_;
};

}  // namespace ptsurg::core::loop
