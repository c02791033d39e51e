#pragma once
// The control-law interface shared by the composite-DNN controller and the
// baselines, so the simulator and the controller service run any of them.
//
// Inputs (ControlInput):  t_s, reference r/ṙ/r̈ (rad, rad/s, rad/s²), the measurement
//   y (rad), and the observer's ξ̂ = [θ̂; θ̂̇], ξ̂_fs, e_y (used by ptftc only).
// Outputs (ControlOutput): u (unsaturated, N·m), u_s = sat(u) (35), the auxiliary
//   compensator state Δ, the controller's ρ and the state estimate it used.

#include "core/common.hpp"

namespace ptsurg::core::controller {

struct ControlInput {
  double t_s = 0.0;
  Vec2 r_rad = Vec2::Zero();
  Vec2 r_dot_rad_s = Vec2::Zero();
  Vec2 r_ddot_rad_s2 = Vec2::Zero();
  Vec2 y_rad = Vec2::Zero();
  Vec4 xi_hat = Vec4::Zero();
  Vec2 fs_hat = Vec2::Zero();
  Vec2 fa_hat = Vec2::Zero();  ///< estimated actuator fault (N·m)
  Vec2 e_y = Vec2::Zero();
};

struct ControlOutput {
  Vec2 u_nm = Vec2::Zero();
  Vec2 u_s_nm = Vec2::Zero();
  Vec2 delta = Vec2::Zero();
  double rho = 0.0;
  Vec2 theta_hat_rad = Vec2::Zero();       ///< the position estimate the law used
  Vec2 theta_dot_hat_rad_s = Vec2::Zero(); ///< the velocity estimate the law used
  std::array<bool, 2> saturated{false, false};
  double dnn_output_norm = 0.0;  ///< ‖φ̂‖ as applied (acceleration units for ẑ input, N·m for posture)
  double dnn_weight_norm = 0.0;  ///< Frobenius norm of the DNN's weights
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual void reset(double t0_s, const Vec2& y0_rad) = 0;
  /// A reference step (or another event) at t_s: restarts the time-base generator.
  virtual void on_event(double /*t_s*/) {}
  virtual const ControlOutput& step(const ControlInput& in, double dt_s) = 0;
};

/// First-order low-pass filtered finite difference: the "standard velocity
/// estimate" the baselines use, v_k = a v_{k−1} + (1 − a)(y_k − y_{k−1})/dt, a = e^{−2π f_c dt}.
class VelocityFilter {
 public:
  explicit VelocityFilter(double cutoff_hz) : cutoff_hz_(cutoff_hz) {}
  void reset(const Vec2& y0) { prev_ = y0; v_.setZero(); first_ = true; }
  const Vec2& step(const Vec2& y, double dt_s) {
    if (dt_s > 0.0 && !first_) {
      const double a = std::exp(-2.0 * M_PI * cutoff_hz_ * dt_s);
      v_ = a * v_ + (1.0 - a) * (y - prev_) / dt_s;
    }
    first_ = false;
    prev_ = y;
    return v_;
  }

 private:
  double cutoff_hz_;
  Vec2 prev_ = Vec2::Zero();
  Vec2 v_ = Vec2::Zero();
  bool first_ = true;
};

}  // namespace ptsurg::core::controller
