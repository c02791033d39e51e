// Time-base generator of the prescribed-time design, eqs. (29)–(30).
//
// Numerics. With s = (t0 + T_p) − t > 0 the time left in the window and
// e = t − t0 ≥ 0 the time elapsed, the ratio of (29)–(30) is
//
//   T_p / (T_p + t0 − t) = 1 + e / s  ≥ 1,
//
// so the power base is never negative, and
//
//   (1 + e/s)^ϑ         = exp(ϑ · log1p(e/s))
//   (1 + e/s)^(ϑ−1) − 1 = expm1((ϑ − 1) · log1p(e/s))
//
// are accurate near t0 (no cancellation in ρ₁) and overflow to +inf, never NaN,
// as s → 0⁺. Before t0 the window has not begun: ρ = k_ρ and ρ₁ = 0.

#include "core/timebase/time_base.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ptsurg::core::timebase {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

void TimeBaseConfig::validate(const std::string& prefix) const {
  check::positive(prefix + ".tp_s", tp_s);
  check::positive(prefix + ".k_rho", k_rho);
  check::at_least(prefix + ".exponent", exponent, 2.0);
  check::finite(prefix + ".rho_max", rho_max);
  if (!(rho_max >= k_rho))
    throw ConfigError(prefix + ".rho_max", "must be >= k_rho = " + std::to_string(k_rho) +
                                               " (got " + std::to_string(rho_max) + ")");
  if (after_window != AfterWindow::kHold && after_window != AfterWindow::kRelease)
    throw ConfigError(prefix + ".after_window", "must be hold or release");
}

TimeBaseGenerator::TimeBaseGenerator(const TimeBaseConfig& config) : config_(config) {
  config_.validate("timebase");
}

double TimeBaseGenerator::rho_unclipped(double t_s) const {
  if (t_s < t0_s_) return config_.k_rho;
  const double t_end = t0_s_ + config_.tp_s;
  if (!(t_s < t_end)) return kInf;  // at/after the window end (and NaN t)
  const double left = t_end - t_s;  // > 0: t_s < t_end exactly
  const double elapsed = t_s - t0_s_;
  return config_.k_rho * std::exp(config_.exponent * std::log1p(elapsed / left));
}

double TimeBaseGenerator::rho1(double t_s) const {
  if (t_s < t0_s_) return 0.0;
  const double t_end = t0_s_ + config_.tp_s;
  if (!(t_s < t_end)) return kInf;
  const double left = t_end - t_s;
  const double elapsed = t_s - t0_s_;
  const double m = config_.exponent - 1.0;  // ≥ 1
  return config_.k_rho * config_.tp_s / m * std::expm1(m * std::log1p(elapsed / left));
}

double TimeBaseGenerator::rho(double t_s) const {
  if (t_s < t0_s_) return config_.k_rho;
  if (!in_window(t_s))
    return config_.after_window == AfterWindow::kHold ? config_.rho_max : config_.k_rho;
  return std::clamp(rho_unclipped(t_s), config_.k_rho, config_.rho_max);
}

double TimeBaseGenerator::rate(double t_s, double nu_max_per_s) const {
  if (!in_window(t_s)) return 0.0;
  return std::min(rho_unclipped(t_s) / config_.tp_s, nu_max_per_s);
}

}  // namespace ptsurg::core::timebase
