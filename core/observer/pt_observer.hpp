#pragma once
// Prescribed-time descriptor observer (eqs. 31–47).
//
// Augmented state ξ̄ = [θ; θ̇; ξ_fs] ∈ R⁶, where ξ_fs = θ(t − h) − θ(t) + f_s is the
// sensor delay/fault term, and the measured output ξ_o = y = S̄ ξ̄, S̄ = [I 0 I].
// With J = [0; Y], H = E + J S̄ and π = ξ̄ − H⁻¹J y (= [θ; θ̇; −θ]), the observer is
//
//   π̂' = H⁻¹ [ f₀(ξ̂, u_s); −ξ̂_fs ]                       Ā ξ̂ + Ḡ₁u_s + Ḡ_ϖ ϖ(ξ̂)   (33)
//        − H⁻¹ L (S̄ξ̂ − y) + H⁻¹ (L̂ − L) y                 output injection, L̂ of (46)
//        − ρ_o Π (S̄ξ̂ − y)                                   prescribed-time term (−ρ_oΠξ̂ of (33))
//        + Ḡ₁ (v₁ + v₂ + v₃) + H⁻¹ v_ε + M̄ v₄              compensation terms (36)–(40)
//        + Ŵᵀ Φ(ξ̂, u_s)                                    RBFNN (16), (47)
//   f̂_a' = −l_fa (S̄ξ̂ − y)       (f̂_a enters f₀ beside u_s: the actuator-fault channel)
//   ξ̂  = π̂ + H⁻¹ J y                                                             (34)
//
// f₀ = [θ̂̇; M̄(θ̂)⁻¹(u_s − C̄θ̂̇ − K̄(θ̂) − D̄θ̂̇)] is the nominal model (or [θ̂̇; 0]
// when ObserverConfig::nominal_model is false). The residual s = S̄ξ̂ − y = S̄ē is the
// only measurable error; e_y = y − ξ̂_fs − Sξ̂ = −s feeds the controller (78)–(79).
// Choices that depart from the printed equations are listed, with reasons, in
// docs/control-design.md (the ρ_oΠ term acts through the residual; sign(·) has an
// optional boundary layer; L̂ leaks toward L; Q-matrices are q·I with explicit signs).
//
// Inputs:  t_s, y_rad (2, the faulty delayed measurement), u_s_nm (2, saturated command)
// Outputs: xi_hat (θ̂, θ̂̇), fs_hat (ξ̂_fs), e_y, rho_o, adaptive bounds

#include "core/model/robot_model.hpp"
#include "core/observer/observer_config.hpp"
#include "core/timebase/time_base.hpp"

#include <array>
#include <cstdint>

namespace ptsurg::core::observer {

struct ObserverInput {
  double t_s = 0.0;
  Vec2 y_rad = Vec2::Zero();
  Vec2 u_s_nm = Vec2::Zero();
};

struct ObserverOutput {
  Vec4 xi_hat = Vec4::Zero();   ///< [θ̂; θ̂̇]
  Vec2 fs_hat = Vec2::Zero();   ///< ξ̂_fs
  Vec2 fa_hat = Vec2::Zero();   ///< f̂_a, estimated actuator fault (N·m)
  Vec2 e_y = Vec2::Zero();      ///< y − ξ̂_fs − Sξ̂
  double rho_o = 0.0;
  /// ρ̂_u, ρ̂_ω, ρ̂_f, ρ̂_ε, ρ̂_fs of (41)–(45)
  std::array<double, 5> bounds{};
};

/// Result of the numerical check of condition (54): P Ā_L + Ā_Lᵀ P = −Q, Q = I.
struct LyapunovCheck {
  bool ok = false;
  double min_eig_p = 0.0;       ///< smallest eigenvalue of P
  double max_real_eig_al = 0.0; ///< spectral abscissa of Ā_L
  Mat6 p = Mat6::Zero();
};

class PtObserver {
 public:
  /// Validates the config and refuses gains for which (54) has no P > 0
  /// (throws ConfigError on key "observer.l_theta").
  PtObserver(const ObserverConfig& config, const model::RobotParams& nominal);

  /// Starts at t0 with ξ̂(0) = [θ̂0; θ̂̇0; 0] (healthy-sensor prior) and restarts ρ_o at t0.
  void reset(double t0_s, const Vec2& y0_rad, const Vec4& xi_hat0);
  /// Restarts the time-base generator at an event (with kTimeScaled a new window in which
  /// ξ̂_fs is held at its present value).
  void restart_timebase(double t0_s) {
    tbg_.restart(t0_s);
    fs_hold_ = out_.fs_hat;
  }
  /// The prescribed-time rate ν of the present step (kTimeScaled; 0 outside a window).
  double pt_rate() const { return nu_; }

  const ObserverOutput& step(const ObserverInput& in, double dt_s);
  /// Starts from config().initial_estimate at the first measurement y0.
  void reset(double t0_s, const Vec2& y0_rad) { reset(t0_s, y0_rad, config_.initial_estimate.xi_hat0(y0_rad)); }
  /// Steps over a gap of n periods of dt_s whose measurements were missed (a
  /// realtime loop that fell behind): y and u_s of `in` held, n steps of dt_s,
  /// each at its own time in.t_s − (n − i)·dt_s, so the stiff mode is integrated
  /// at the step size it is stable at (one step over n·dt_s is not: it jumps).
  /// Gaps longer than kMaxGapSteps periods take kMaxGapSteps equal steps.
  /// n ≤ 1 is step(in, dt_s).
  const ObserverOutput& step_over_gap(const ObserverInput& in, double dt_s, std::uint64_t n);
  static constexpr std::uint64_t kMaxGapSteps = 1000;
  const ObserverOutput& output() const { return out_; }

  /// Ā_L = H⁻¹(Ā − L S̄) for the configured gains.
  static Mat6 a_l(const ObserverConfig& config);
  static LyapunovCheck check_gains(const ObserverConfig& config);

  const ObserverConfig& config() const { return config_; }

 private:
  using RbfWeights = Eigen::Matrix<double, Eigen::Dynamic, 6>;

  Vec6 drift(const Vec6& xi_hat, const Vec2& force) const;
  void rbf_features(const Vec6& xi_hat, const Vec2& u_s);
  double sgn(double s) const;

  ObserverConfig config_;
  model::RobotModel model_;
  timebase::TimeBaseGenerator tbg_;

  // Constant matrices of the transform (built once).
  Mat6 h_inv_ = Mat6::Identity();
  Mat62 l_ = Mat62::Zero();      // L
  Mat62 pi_ = Mat62::Zero();     // Π (injection form)
  Mat62 q_y_ = Mat62::Zero();    // Q_y = Q_ε
  Mat62 q_w_ = Mat62::Zero();    // Q_w = H Q_y
  Mat62 g1_ = Mat62::Zero();     // Ḡ₁ = [0; M̄(0)⁻¹; 0]
  Mat62 m_bar_ = Mat62::Zero();  // M̄ = H⁻¹ N̄

  // RBF centres (l × 6 inputs: θ, θ̇, u normalised) and scratch.
  Eigen::Matrix<double, Eigen::Dynamic, 6> centres_;
  Eigen::VectorXd phi_;
  Vec6 rbf_scale_ = Vec6::Ones();

  // State.
  Vec6 pi_hat_ = Vec6::Zero();
  Vec2 fa_hat_ = Vec2::Zero();
  Vec2 fs_hold_ = Vec2::Zero();  // kTimeScaled: ξ̂_fs held through the window
  double nu_ = 0.0;
  Mat62 l_hat_ = Mat62::Zero();
  RbfWeights w_hat_;
  std::array<double, 5> rho_hat_{};
  ObserverOutput out_;
};

}  // namespace ptsurg::core::observer
