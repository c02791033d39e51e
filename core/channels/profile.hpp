#pragma once
// One scalar time profile of a fault, delay or disturbance channel:
//
//   p(t) = offset + amplitude · sin(freq · t + phase)   for onset ≤ t < until
//   p(t) = 0                                            otherwise
//
// With absolute time t, eq. (87) is offset = π/15, amplitude = π/30, freq = 3,
// phase = π/2, onset = 20 s; eq. (88) is offset 0.2, amplitude 0.15, freq 0.5;
// eq. (89) is amplitude π/30, freq π/2, onset 35 s.

#include "core/common.hpp"

#include <array>
#include <limits>

namespace ptsurg::core::channels {

struct Profile {
  double onset_s = 0.0;
  double until_s = std::numeric_limits<double>::infinity();
  double offset = 0.0;
  double amplitude = 0.0;
  double freq_rad_s = 0.0;
  double phase_rad = 0.0;

  double value(double t_s) const {
    if (t_s < onset_s || t_s >= until_s) return 0.0;
    return offset + amplitude * std::sin(freq_rad_s * t_s + phase_rad);
  }
  bool active(double t_s) const { return t_s >= onset_s && t_s < until_s && !is_zero(); }
  bool is_zero() const { return offset == 0.0 && amplitude == 0.0; }
  /// Bounds of p over all t (0 is included: the profile is 0 outside its window).
  double min_value() const { return std::min(0.0, offset - std::abs(amplitude)); }
  double max_value() const { return std::max(0.0, offset + std::abs(amplitude)); }

  /// until_s may be +inf; everything else finite; until_s > onset_s.
  void validate(const std::string& key) const;
};

/// One profile per joint.
using Profile2 = std::array<Profile, 2>;

inline Vec2 value(const Profile2& p, double t_s) { return {p[0].value(t_s), p[1].value(t_s)}; }

}  // namespace ptsurg::core::channels
