#pragma once
// The simulated robot: the true dynamics (5)–(7) integrated with RK4 over a
// control period in `substeps` steps, with the applied generalised force read
// from the actuator channel at every RK4 stage time (so τ(t), f_a(t), ω(t) act
// inside the period, not only at its start).
//
// Inputs:  the actuator channel (commands already pushed up to t), t_s, dt_s
// Outputs: θ, θ̇ at t + dt; the force at t

#include "core/channels/channels.hpp"
#include "core/model/robot_model.hpp"

namespace ptsurg::core::sim {

class Plant {
 public:
  Plant(const model::RobotParams& params, int substeps);

  void reset(const Vec2& theta0_rad, const Vec2& theta_dot0_rad_s);
  /// Integrates over [t, t + dt].
  void advance(const channels::ActuatorChannel& actuator, double t_s, double dt_s);

  const Vec2& theta_rad() const { return theta_; }
  const Vec2& theta_dot_rad_s() const { return theta_dot_; }
  const model::RobotModel& model() const { return model_; }

 private:
  model::RobotModel model_;
  int substeps_;
  Vec2 theta_ = Vec2::Zero();
  Vec2 theta_dot_ = Vec2::Zero();
};

}  // namespace ptsurg::core::sim
