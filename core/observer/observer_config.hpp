#pragma once
// Configuration of the prescribed-time descriptor observer (eqs. 31–47).
// Gains are per joint (every matrix of the paper is block-diagonal over the two
// joints here): see docs/control-design.md for the mapping and the choices.

#include "core/common.hpp"
#include "core/timebase/time_base.hpp"

namespace ptsurg::core::observer {

/// Which actuator signal the observer's model is driven with.
enum class ObserverInputSource {
  kCommanded,  ///< u_s = sat(u(t)), the controller's output (the paper: τ(t) is unknown)
  kApplied     ///< u_τ = sat(u(t − τ(t))) as reported by the actuator drive with each measurement
};

/// Where the observer's initial state estimate comes from.
enum class InitialEstimateSource {
  kMeasurement,  ///< θ̂(0) = y(0), θ̂̇(0) = 0 (the healthy-sensor prior)
  kValues        ///< θ̂(0), θ̂̇(0) as given: an initial estimation error the window must remove
};

struct InitialEstimate {
  InitialEstimateSource from = InitialEstimateSource::kMeasurement;
  Vec2 theta_rad = Vec2::Zero();        ///< kValues: θ̂(0)
  Vec2 theta_dot_rad_s = Vec2::Zero();  ///< kValues: θ̂̇(0)
  /// [θ̂(0); θ̂̇(0)] for a first measurement y0.
  Vec4 xi_hat0(const Vec2& y0_rad) const {
    Vec4 x;
    if (from == InitialEstimateSource::kValues)
      x << theta_rad, theta_dot_rad_s;
    else
      x << y0_rad, Vec2::Zero();
    return x;
  }
};

struct ObserverConfig {
  /// ρ_o of (29) with T_{p,o}, k_o, g_o. Released to k_o after the window by default.
  timebase::TimeBaseConfig timebase{1.0, 1.0e-10, 3.0, 1.0e3, timebase::AfterWindow::kRelease};
  double y_gain = 1.0;  ///< Y = y·I_p of J = [0; Y] (transform π = ξ̄ − H⁻¹ J ξ_o), > 0
  /// L = [l_theta·I; l_omega·I; l_fs·I] (6×2): nominal output injection of Ā_L.
  double l_theta = 60.0, l_omega = 1200.0, l_fs = 60.0;
  /// Actuator-fault channel: f̂_a' = −l_fa·(S̄ξ̂ − y) (N·m/(rad·s)), entering the
  /// nominal model with u_s; 0 disables it (the paper's v₃ alone). See docs/control-design.md.
  double l_fa = 0.0;
  /// Π: prescribed-time injection, scaled by ρ_o: [pi_theta·I; pi_omega·I; pi_fs·I].
  double pi_theta = 1.0e-3, pi_omega = 1.0e-3, pi_fs = 0.0;
  /// kLinear: −ρ_o Π s as printed (Π of Table 2 is 1e-3: inert). kTimeScaled: inside the
  /// window [t0, t0 + T_p) the output injection is a prescribed-time extended-state
  /// observer on [θ̂, θ̂̇, f̂_a]: gains pi_theta·ν, pi_omega·ν², pi_fa·ν³ (ν = ρ_o/T_p clipped
  /// at pt_max_rate_dt/dt), ξ̂_fs held at its value at t0 (docs/control-design.md §0).
  timebase::PtForm pt_form = timebase::PtForm::kLinear;
  double pi_fa = 0.0;            ///< kTimeScaled: the f̂_a coefficient (pi_* = 6, 12, 8 is (s + 2ν)³)
  double pt_max_rate_dt = 0.1;   ///< kTimeScaled: clip of ν as ν·dt
  InitialEstimate initial_estimate{};
  /// kTimeScaled: a new window at each reference step as well as at the start (the paper's
  /// events); off, the window is the start-up one only (docs/control-design.md §0).
  bool restart_at_reference_steps = false;
  double gamma_l = 1.0e-3;  ///< Γ_L of (46)
  int rbf_centres = 10;     ///< l of (16)
  double rbf_width = 1.0;   ///< ϱ of the Gaussian basis
  double rbf_span_rad = 1.6;  ///< centres spread over [−span, span] on θ, scaled for θ̇ and u
  double gamma_w = 1.0e-3;  ///< Γ_w of (47)
  double gamma_u = 1.0e-3, gamma_omega = 1.0e-6, gamma_f = 1.0e-3, gamma_eps = 1.0e-3,
         gamma_fs = 1.0e-3;  ///< γ of (41)–(45)
  double q_u = 1.0, q_omega = 1.0, q_f = 1.0, q_eps = 1.0, q_fs = 1.0;  ///< Q_i = q·I of (36)–(40)
  double boundary_layer_rad = 1.0e-3;  ///< sign(s) → sat(s/ε); 0 = pure sign
  /// The observer's drift uses the nominal robot model (M, C, K, D at ξ̂);
  /// false keeps only the double integrator Λ of (8) and leaves ϖ to the RBFNN.
  bool nominal_model = true;
  ObserverInputSource input = ObserverInputSource::kCommanded;
  /// Inside a prescribed-time window [t0, t0 + T_p) the sensor is presumed healthy:
  /// ξ̂_fs is held at 0 and f̂_a is frozen, so the residual is the state error and the
  /// ρ_o-scaled injection converges the state (docs/control-design.md).
  bool healthy_sensor_in_window = true;

  void validate(const std::string& prefix = "observer") const;
};

}  // namespace ptsurg::core::observer
