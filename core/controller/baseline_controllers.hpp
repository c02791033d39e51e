#pragma once
// The baselines the paper compares against ("a representative robust baseline"),
// fed the same faulty, delayed measurement y and a filtered-difference velocity,
// with no fault observer (or, with use_observer, the observer's estimate).
// Gains: `ptsurg tune` (core/sim/tuning.hpp, docs/control-design.md §6).
//
// SMC (boundary layer):  e = y − r,  ė = ŷ̇ − ṙ,  s = ė + λe,
//   u = M̄(y)(r̈ − λė − η·sat(s/φ)) + K̄(r) + D̄ŷ̇        (nominal_feedforward; else M̄(0)(…))
// PID:  e = r − y,  u = M̄(0)(k_p e + k_i ∫e + k_d (ṙ − ŷ̇)) + K̄(r), conditional
//   integration while saturated (anti-windup). Gains in acceleration units (1/s², 1/s³, 1/s).
// With use_observer, y and ŷ̇ above are the observer's θ̂ and θ̂̇ (ControlInput::xi_hat).

#include "core/controller/controller.hpp"
#include "core/controller/controller_config.hpp"
#include "core/model/robot_model.hpp"

namespace ptsurg::core::controller {

class SmcController final : public Controller {
 public:
  SmcController(const SmcConfig& config, const model::RobotParams& nominal, const Vec2& u_max_nm);
  void reset(double t0_s, const Vec2& y0_rad) override;
  const ControlOutput& step(const ControlInput& in, double dt_s) override;

 private:
  SmcConfig config_;
  model::RobotModel model_;
  Vec2 u_max_;
  VelocityFilter velocity_;
  ControlOutput out_;
};

class PidController final : public Controller {
 public:
  PidController(const PidConfig& config, const model::RobotParams& nominal, const Vec2& u_max_nm);
  void reset(double t0_s, const Vec2& y0_rad) override;
  const ControlOutput& step(const ControlInput& in, double dt_s) override;

 private:
  PidConfig config_;
  model::RobotModel model_;
  Vec2 u_max_;
  VelocityFilter velocity_;
  Mat2 m0_;
  Vec2 integral_ = Vec2::Zero();
  ControlOutput out_;
};

}  // namespace ptsurg::core::controller
