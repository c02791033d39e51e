#pragma once
// Delay-compensating predictor of the actuator-fault estimate (not in the paper;
// docs/control-design.md §2, choice 7).
//
// The controller cancels f̂_a in u, but u reaches the joint τ(t) later (eq. 88), so
// a periodic fault is cancelled with a phase lag ωτ. The predictor splits f̂_a into
// what it can predict — one harmonic, of unknown frequency — and the rest, and
// advances only the harmonic by the horizon h:
//
//   ẏ_d  = ω_d (f̂_a − y_d),  d = ω_d (f̂_a − y_d)       band-limited derivative of f̂_a
//   ε    = d − v
//   v'   = ω̂ (k ε − q),  q' = ω̂ v                      SOGI on d (in-phase v, quadrature q)
//   ω̂'  = −Γ ε q ω̂ / (v² + q² + a²),  ω̂ ∈ [ω_min, ω_max]   frequency-locked loop
//   x_h(t + θ/ω̂) = (q cos(θ + φ) + v sin(θ + φ)) / (g ω̂)    the harmonic of f̂_a,
//        φ = atan(ω̂/ω_d), g = 1/√(1 + (ω̂/ω_d)²) (the derivative filter's lag and gain)
//   f̂_a,pred = f̂_a + x_h(t + h) − x_h(t)
//
// Differentiating first makes the SOGI's input free of the fault's bias, so a step
// in f̂_a (a fault onset) does not bias the frequency estimate. Whatever is not the
// locked harmonic (a step, a transient) passes through unchanged, as without the
// predictor. Per joint; no allocation, no exceptions in step().
//
// Inputs:  f̂_a (2, N·m) from the observer, dt_s
// Outputs: f̂_a(t + h) predicted (2, N·m); ω̂ (2, rad/s)

#include "core/common.hpp"

namespace ptsurg::core::controller {

struct FaultPredictorConfig {
  bool enabled = false;
  double horizon_s = 0.0;               ///< h, the input delay the prediction covers
  double omega0_rad_s = 2.0;            ///< ω̂ at start
  double omega_min_rad_s = 0.5;         ///< lower clip of ω̂
  double omega_max_rad_s = 20.0;        ///< upper clip of ω̂ (below the first bending mode)
  double sogi_gain = 1.4;               ///< k: band-pass width of the SOGI (k ω̂ rad/s)
  double fll_gain = 2.0;                ///< Γ of the normalised frequency-locked loop
  double derivative_cutoff_rad_s = 10.0;  ///< ω_d of the band-limited derivative
  double amplitude_floor_nm_s = 0.05;   ///< a: normalisation floor of the FLL (units of d)

  void validate(const std::string& prefix = "controller.ptftc.fa_predictor") const;
};

class FaultPredictor {
 public:
  explicit FaultPredictor(const FaultPredictorConfig& config);

  void reset();
  /// Returns f̂_a(t + h) (f̂_a itself when disabled or on the first call).
  Vec2 step(const Vec2& fa_hat_nm, double dt_s);
  const Vec2& omega_hat_rad_s() const { return omega_; }

 private:
  FaultPredictorConfig config_;
  bool first_ = true;
  Vec2 y_d_ = Vec2::Zero();   // derivative filter state
  Vec2 v_ = Vec2::Zero(), q_ = Vec2::Zero();
  Vec2 omega_ = Vec2::Zero();
};

}  // namespace ptsurg::core::controller
