#pragma once
// The plant's local hold law (safe hold, docs/safety.md): what the plant applies
// instead of the controller's command while it is in HOLD, computed from its own
// measurement y only — no estimator, no controller, no network.
//
//   engage(y)    θ_h = y, the measured posture when the hold begins
//   command()    u = sat( K̄(θ_h) )
//
// K̄(θ_h) is the nominal model's static force at θ_h (gravity + elastic bending,
// eqs. 5–7 with θ̇ = θ̈ = 0): the held posture is an equilibrium of the nominal
// model, and the robot comes to rest there, or next to it by the static effect of
// model error and of a constant actuator fault (J⁻¹ δf, J the stiffness).
//
// Why open loop: the robot is elastic and damped, so a constant force is stable by
// itself, for every input and output delay — the hold must stay safe exactly when
// the delay bounds of the controller's design no longer hold. Feedback on the
// delayed measurement is not: the bending modes are lightly damped (the nominal
// damping is 0.01 N·m·s/rad), so even a proportional gain of a quarter of the
// elastic stiffness made the held robot oscillate without bound with a 0.35 s
// input delay or a 1 s output delay (tests/unit/hold_test_law.cpp keeps the open
// law's stability over that range). A velocity from a delayed measurement would
// add phase, not damping.
//
// Inputs:  y (rad) at engage, the nominal robot, u_max
// Outputs: u (N·m), saturated

#include "core/common.hpp"
#include "core/model/robot_model.hpp"

namespace ptsurg::core::safety {

class HoldLaw {
 public:
  HoldLaw(const model::RobotParams& nominal, const Vec2& u_max_nm);

  /// Holds the posture y_rad; a non-finite y_rad keeps the previous posture (or
  /// θ = 0 if none was held yet).
  void engage(const Vec2& y_rad);
  /// The hold command, sat(K̄(θ_h)).
  const Vec2& command() const { return command_; }

  bool engaged() const { return engaged_; }
  const Vec2& posture_rad() const { return theta_hold_; }

 private:
  model::RobotModel model_;
  Vec2 u_max_;
  Vec2 theta_hold_ = Vec2::Zero();
  Vec2 command_ = Vec2::Zero();
  bool engaged_ = false;
};

}  // namespace ptsurg::core::safety
