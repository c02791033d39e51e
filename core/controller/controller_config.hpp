#pragma once
// Configuration of the three controllers ptsurg runs on the same loop:
// the composite-DNN prescribed-time controller (eqs. 56–79) and the two
// baselines, a boundary-layer sliding-mode controller and a PID.

#include "core/common.hpp"
#include "core/controller/dnn.hpp"
#include "core/controller/fault_predictor.hpp"
#include "core/timebase/time_base.hpp"

namespace ptsurg::core::controller {

enum class ControllerKind { kPtftc, kSmc, kPid };
ControllerKind controller_kind_from_string(const std::string& key, const std::string& name);
std::string to_string(ControllerKind k);

/// How ρ enters the prescribed-time term of (77): kLinear −ρ K_r ẑ as printed;
/// kTimeScaled −K_r diag(ν², ν, ν³) ẑ over [θ, θ̇, σ] inside the window, ν = ρ/T_p clipped
/// at pt_max_rate_dt/dt, 0 outside: the poles of A_r scaled by ν (docs/control-design.md §0).
using PtForm = timebase::PtForm;

enum class ReferenceModelMode {
  kSetpoint,  ///< x_m = [r; ṙ; 0]: A_m shapes the error dynamics (default, docs/control-design.md)
  kFilter     ///< x_m integrates (59) driven by r, as written in the paper
};

/// What the DNN of (75) is fed and what it learns (docs/control-design.md §2.5).
enum class DnnInput {
  kTrackingError,  ///< φ̂(ẑ) as printed in (75)/(77), trained by (79) on ℬᵀPẑ + 𝓜e_y
  kPosture         ///< φ̂(θ) (N·m, scaled by dnn_output_scale): the posture-dependent force the
                   ///< nominal model misses, learnt from the observer's f̂_a (prediction error
                   ///< f̂_a − φ̂(θ̂) while quasi-static) plus (79)'s tracking term, fed forward at r
};

struct PtftcConfig {
  /// ρ of (29) for the controller (T_p, g, k of Table 2).
  timebase::TimeBaseConfig timebase{1.0, 1.0, 3.0, 20.0, timebase::AfterWindow::kHold};
  /// A_m of (59)/(86), 6×6 over x = [θ; θ̇; σ]. Rows 1,2,5,6 must equal those of 𝒜.
  Mat6 a_m = Mat6::Zero();
  /// A_r = 𝒜 − ℬ K_r (Appendix F), 6×6.
  Mat6 a_r = Mat6::Zero();
  double k_i = 1.0;  ///< K_I of (56)
  PtForm pt_form = PtForm::kLinear;
  /// kTimeScaled: the clip of ν, as ν·dt (the fastest scaled pole of A_r moves ≤ this
  /// fraction of itself per step; docs/control-design.md §0).
  double pt_max_rate_dt = 0.1;
  ReferenceModelMode reference_model = ReferenceModelMode::kSetpoint;
  DnnConfig dnn{};
  DnnInput dnn_input = DnnInput::kTrackingError;
  double dnn_output_scale = 1.0;       ///< kPosture: N·m per unit of network output
  double dnn_prediction_gain = 1.0;    ///< kPosture: weight of f̂_a − φ̂(θ̂) in the drive g
  double dnn_tracking_gain = 1.0;      ///< weight of (79)'s ℬᵀPẑ + 𝓜e_y in the drive g
  double dnn_quasi_static_rad_s = 0.5; ///< kPosture: the prediction term learns while ‖θ̂̇‖∞ < this
  Mat2 m_gain = (Mat2() << -0.3373, -0.3444, -0.3444, -0.3381).finished();  ///< 𝓜 (Appendix F)
  double k_delta = 1.0, gamma_delta = 1.0, sigma_delta = 1.0, alpha6 = 1.0;  ///< (78)
  double delta_min = 1.0e-6;  ///< guard of (78) at ‖Δ‖ → 0
  /// The baseline F(ξ) of (18) includes the nominal model: u = M̄ v + K(θ̂) + M̄ r̈.
  bool nominal_feedforward = true;
  /// Active fault compensation: subtract the observer's f̂_a from u.
  bool compensate_actuator_fault = true;
  /// With compensate_actuator_fault: subtract f̂_a predicted over the input delay
  /// instead (core/controller/fault_predictor.hpp).
  FaultPredictorConfig fa_predictor{};

  void validate(const std::string& prefix = "controller.ptftc") const;
};

/// Boundary-layer sliding mode on s = ė + λ e (per joint), fed measured θ and a
/// filtered-difference velocity: u = M̄(−λ ė − η sat(s/φ)) + K(y).
struct SmcConfig {
  double lambda = 4.0;          ///< sliding-surface slope, 1/s
  double eta = 30.0;            ///< switching gain, rad/s²
  double phi = 0.5;             ///< boundary layer, rad/s
  double velocity_cutoff_hz = 20.0;
  bool nominal_feedforward = true;
  /// Fed the observer's ξ̂ = [θ̂; θ̂̇] instead of y and the filtered difference, so a
  /// comparison isolates the control law (`ptsurg compare --baselines-observer`).
  bool use_observer = false;
  void validate(const std::string& prefix = "controller.smc") const;
};

/// PID on e = r − y with filtered derivative and conditional integration (anti-windup),
/// scaled by the nominal inertia M̄(0): u = M̄(0)(k_p e + k_i ∫e + k_d ė) + K̄(r).
struct PidConfig {
  double kp = 400.0, ki = 400.0, kd = 40.0;  ///< 1/s², 1/s³, 1/s
  double velocity_cutoff_hz = 20.0;
  bool nominal_feedforward = true;  ///< adds K̄(r), the nominal elastic + gravity load
  bool use_observer = false;  ///< fed ξ̂ of the observer, as SmcConfig::use_observer
  void validate(const std::string& prefix = "controller.pid") const;
};

}  // namespace ptsurg::core::controller
