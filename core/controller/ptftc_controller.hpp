#pragma once
// Composite deep-learning near-optimal prescribed-time controller (eqs. 56–79).
//
//   σ' = K_I (Sξ̂ − r)                                               (56)
//   x̂ = [ξ̂; σ],  ẑ = x̂ − x_m                                        (60)
//   x_m = [r; ṙ; 0]            (setpoint mode)   or  x_m' = A_m x_m + B_m r   (59)
//   v  = −K x̄ − ρ K_r ẑ + K_Δ Δ − φ̂(ẑ_a)                             (77)
//        with x̄ = ẑ (setpoint) or x̂ (filter), K, K_r from A_m = 𝒜 − ℬK, A_r = 𝒜 − ℬK_r
//   u  = M̄(θ̂)(v + r̈) + C̄(θ̂, θ̂̇)θ̂̇ + K̄(r) + D̄θ̂̇ − f̂_a   (nominal_feedforward; else u = M̄(0) v − f̂_a)
//        f̂_a → f̂_a(t + h) predicted over the input delay when fa_predictor.enabled
//   u_s = sat(u)                                                        (35)
//   Δ' = Γ_Δ(−σ_Δ Δ − ρΔ − Δ (‖ẑᵀPℬΔu‖ + ‖e_yᵀ𝓜ᵀΔu‖ + α₆‖𝓜ᵀΔu‖²)/‖Δ‖² + Δu)  (78)
//   Vec(ϑ̂_j)' = Γ_ϑ(−σ_ϑ Vec(ϑ̂_j) − ρ Vec(ϑ̂_j) + Ψ_jᵀℬᵀPẑ + Ψ_jᵀ𝓜e_y)          (79)
//
// ℬ = [0; I; 0] in acceleration units, Δu = M̄⁻¹(u_s − u), P solves A_mᵀP + PA_m = −I.
// The "+Δu" drive of (78) and the other choices are explained in docs/control-design.md.

#include "core/controller/controller.hpp"
#include "core/controller/controller_config.hpp"
#include "core/controller/dnn.hpp"
#include "core/controller/fault_predictor.hpp"
#include "core/model/robot_model.hpp"
#include "core/timebase/time_base.hpp"

namespace ptsurg::core::controller {

class PtftcController final : public Controller {
 public:
  /// Validates; throws ConfigError if A_m is not of the form 𝒜 − ℬK or not Hurwitz.
  PtftcController(const PtftcConfig& config, const model::RobotParams& nominal, const Vec2& u_max_nm);

  void reset(double t0_s, const Vec2& y0_rad) override;
  void on_event(double t_s) override { tbg_.restart(t_s); }
  const ControlOutput& step(const ControlInput& in, double dt_s) override;

  const Eigen::Matrix<double, 2, 6>& k() const { return k_; }
  const Eigen::Matrix<double, 2, 6>& k_r() const { return k_r_; }
  const Mat6& p() const { return p_; }
  const Dnn& dnn() const { return dnn_; }
  const Vec6& z_hat() const { return z_hat_; }
  const FaultPredictor& fa_predictor() const { return fa_predictor_; }

 private:
  PtftcConfig config_;
  model::RobotModel model_;
  Vec2 u_max_;
  timebase::TimeBaseGenerator tbg_;
  Dnn dnn_;
  FaultPredictor fa_predictor_;
  Eigen::Matrix<double, 2, 6> k_, k_r_;
  Mat6 p_;
  Mat6 a_m_;
  Vec2 sigma_ = Vec2::Zero();
  Vec6 x_m_ = Vec6::Zero();
  Vec2 delta_ = Vec2::Zero();
  Vec6 z_hat_ = Vec6::Zero();
  double nu_ = 0.0;  // kTimeScaled: the rate ν of the present step
  ControlOutput out_;
};

}  // namespace ptsurg::core::controller
