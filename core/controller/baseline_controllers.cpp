#include "core/controller/baseline_controllers.hpp"

#include "core/channels/channels.hpp"

namespace ptsurg::core::controller {

SmcController::SmcController(const SmcConfig& config, const model::RobotParams& nominal,
                             const Vec2& u_max_nm)
    : config_((config.validate(), config)),
      model_(nominal),
      u_max_(u_max_nm),
      velocity_(config.velocity_cutoff_hz) {}

void SmcController::reset(double /*t0_s*/, const Vec2& y0_rad) {
  velocity_.reset(y0_rad);
  out_ = ControlOutput{};
}

const ControlOutput& SmcController::step(const ControlInput& in, double dt_s) {
  const Vec2 y = config_.use_observer ? Vec2(in.xi_hat.head<2>()) : in.y_rad;
  const Vec2 yd = config_.use_observer ? Vec2(in.xi_hat.tail<2>()) : velocity_.step(y, dt_s);
  const Vec2 e = y - in.r_rad;
  const Vec2 ed = yd - in.r_dot_rad_s;
  const Vec2 s = ed + config_.lambda * e;
  Vec2 sw;
  for (int i = 0; i < 2; ++i) sw(i) = std::clamp(s(i) / config_.phi, -1.0, 1.0);
  const Vec2 v = in.r_ddot_rad_s2 - config_.lambda * ed - config_.eta * sw;
  Vec2 u;
  if (config_.nominal_feedforward)
    u = model_.inertia(y) * v + model_.potential_force(in.r_rad) + model_.damping_force(yd);
  else
    u = model_.inertia(Vec2::Zero()) * v;
  out_.u_nm = u;
  out_.u_s_nm = channels::saturate(u, u_max_);
  out_.theta_hat_rad = y;
  out_.theta_dot_hat_rad_s = yd;
  for (int i = 0; i < 2; ++i)
    out_.saturated[static_cast<std::size_t>(i)] = out_.u_s_nm(i) != u(i);
  return out_;
}

PidController::PidController(const PidConfig& config, const model::RobotParams& nominal,
                             const Vec2& u_max_nm)
    : config_((config.validate(), config)),
      model_(nominal),
      u_max_(u_max_nm),
      velocity_(config.velocity_cutoff_hz),
      m0_(model_.inertia(Vec2::Zero())) {}

void PidController::reset(double /*t0_s*/, const Vec2& y0_rad) {
  velocity_.reset(y0_rad);
  integral_.setZero();
  out_ = ControlOutput{};
}

const ControlOutput& PidController::step(const ControlInput& in, double dt_s) {
  const Vec2 y = config_.use_observer ? Vec2(in.xi_hat.head<2>()) : in.y_rad;
  const Vec2 yd = config_.use_observer ? Vec2(in.xi_hat.tail<2>()) : velocity_.step(y, dt_s);
  const Vec2 e = in.r_rad - y;
  const Vec2 ed = in.r_dot_rad_s - yd;
  // Gains act in acceleration units through the nominal inertia at θ = 0, so one
  // set of gains suits both joints (their inertias differ by 17×).
  Vec2 u = m0_ * (config_.kp * e + config_.ki * integral_ + config_.kd * ed);
  if (config_.nominal_feedforward) u += model_.potential_force(in.r_rad);
  const Vec2 u_s = channels::saturate(u, u_max_);
  // Anti-windup: integrate only while the output is not pushed further into saturation.
  for (int i = 0; i < 2; ++i) {
    const bool sat_hi = u(i) > u_max_(i) && e(i) > 0.0;
    const bool sat_lo = u(i) < -u_max_(i) && e(i) < 0.0;
    // (e > 0 raises u on joint i: the diagonal of M̄(0) is positive)
    if (!sat_hi && !sat_lo) integral_(i) += dt_s * e(i);
  }
  out_.u_nm = u;
  out_.u_s_nm = u_s;
  out_.theta_hat_rad = y;
  out_.theta_dot_hat_rad_s = yd;
  for (int i = 0; i < 2; ++i) out_.saturated[static_cast<std::size_t>(i)] = u_s(i) != u(i);
  return out_;
}

}  // namespace ptsurg::core::controller
