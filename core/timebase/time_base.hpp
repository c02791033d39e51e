#pragma once
// Time-base generator of the prescribed-time design (eqs. 29–30):
//
//   ρ(t, t0)  = k_ρ (T_p / (T_p + t0 − t))^ϑ                              (29)
//   ρ₁(t, t0) = k_ρ T_p/(ϑ − 1) [ (T_p / (T_p + t0 − t))^(ϑ−1) − 1 ]      (30)
//
// ρ ≥ k_ρ on [t0, t0 + T_p) and ρ₁ → ∞ as t → t0 + T_p. In discrete time ρ is
// clipped at ρ_max (the blow-up is not representable) and, at and after
// t0 + T_p, either held at ρ_max (`hold`) or released back to k_ρ (`release`).
// restart(t0) begins a new window at an event (reference step, fault onset).
// Before t0 the window has not begun: ρ = ρ_unclipped = k_ρ and ρ₁ = 0.
// See docs/control-design.md.

#include "core/common.hpp"

namespace ptsurg::core::timebase {

enum class AfterWindow { kHold, kRelease };

/// How a block's prescribed-time term uses the time base.
enum class PtForm {
  kLinear,     ///< gain × ρ(t, t0), as printed in (33) and (77)
  kTimeScaled  ///< gains as a polynomial in the rate ν = ρ/T_p (time scaling s → s/ν), see rate()
};

struct TimeBaseConfig {
  double tp_s = 1.0;         ///< prescribed time T_p > 0
  double k_rho = 1.0;        ///< scale k_ρ > 0
  double exponent = 3.0;     ///< ϑ ≥ 2
  double rho_max = 1.0e3;    ///< clip ≥ k_ρ
  AfterWindow after_window = AfterWindow::kHold;

  void validate(const std::string& prefix) const;
};

class TimeBaseGenerator {
 public:
  explicit TimeBaseGenerator(const TimeBaseConfig& config);  // validates (key prefix "timebase")

  void restart(double t0_s) { t0_s_ = t0_s; }
  double t0_s() const { return t0_s_; }
  bool in_window(double t_s) const { return t_s >= t0_s_ && t_s < t0_s_ + config_.tp_s; }

  /// Clipped ρ(t, t0) ∈ [k_ρ, ρ_max] as used by the observer and controller:
  /// k_ρ before t0, clamp(ρ_unclipped, k_ρ, ρ_max) on [t0, t0 + T_p), and ρ_max
  /// (kHold) or k_ρ (kRelease) at and after t0 + T_p.
  double rho(double t_s) const;
  /// Unclipped ρ(t, t0) of (29); +inf at and after t0 + T_p.
  double rho_unclipped(double t_s) const;
  /// Unclipped ρ₁(t, t0) of (30); +inf at and after t0 + T_p.
  double rho1(double t_s) const;

  /// Prescribed-time rate ν(t) = ρ(t, t0)/T_p (1/s) inside the window [t0, t0 + T_p),
  /// clipped at nu_max_per_s (the largest rate the discretisation resolves: the caller
  /// passes pt_max_rate_dt / dt); 0 before t0 and at and after t0 + T_p. A linear law
  /// whose gains are scaled as a polynomial in ν (time scaling s → s/ν) drives its error
  /// to zero within T_p, since ∫ν dt diverges at t0 + T_p (docs/control-design.md §0).
  double rate(double t_s, double nu_max_per_s) const;

  const TimeBaseConfig& config() const { return config_; }

 private:
  TimeBaseConfig config_;
  double t0_s_ = 0.0;
};

}  // namespace ptsurg::core::timebase
