#pragma once
// Sensor-fault detector, isolated per joint, from the observer's ξ̂_fs.
//
// ξ_fs = θ(t − h) − θ(t) + f_s mixes the output-delay component with the fault.
// The delay component is ≈ −h θ̇, so the fault estimate per joint j is
//
//   f̂_s,j = ξ̂_fs,j + h_j θ̂̇_j                      (h_j: nominal h of the delay model)
//
// What −h θ̂̇ misses (the observer's velocity error, higher-order terms of the delay
// during the bending-mode ringing after a reference step) scales with the motion, so
// both thresholds grow with an envelope of the estimated speed:
//
//   m_j   = motion_margin · h_j · v_j,   v_j = max(|θ̂̇_j|, v_j⁻ e^{−Δt/motion_window_s})
//   on_j  = threshold_rad + m_j,         off_j = clear_rad + m_j
//
// At onset a sensor fault and an actuator fault are distinguishable
// (docs/control-design.md §1.1): a sensor fault moves the measurement in one sample
// (physically impossible motion) and the descriptor observer books that jump into
// ξ̂_fs at once; an actuator fault acts through the plant's dynamics and appears
// smoothly, transiently also in ξ̂_fs until f̂_a takes it over. Hence two raise paths:
//
//   jump    |Δf̂_s,j| > jump_rad + m_j in one sample with |f̂_s,j| > on_j, and
//           |f̂_s,j| > on_j for persistence_s after it         (onset = the jump)
//   smooth  |f̂_s,j| > on_j continuously for slow_persistence_s (a drifting sensor;
//           long enough that the transient of an actuator-fault onset does not pass)
//
// Clear: |f̂_s,j| < off_j for clear_persistence_s.
//
// Inputs:  t_s, ξ̂_fs (rad), θ̂̇ (rad/s)
// Outputs: per joint a raise/clear edge, f̂_s,j (rad), whether the raise was a jump

#include "core/common.hpp"
#include "core/safety/debouncer.hpp"

#include <array>
#include <limits>
#include <string>

namespace ptsurg::core::safety {

struct SensorFaultConfig {
  double threshold_rad = 0.03;       ///< |f̂_s| above this (plus the motion margin) is evidence
  double clear_rad = 0.015;          ///< … below this clears (hysteresis); < threshold_rad
  double jump_rad = 0.02;            ///< one-sample step of f̂_s that marks a measurement jump
  double persistence_s = 0.005;      ///< confirmation after a jump
  double slow_persistence_s = 0.3;   ///< persistence without a jump (smooth sensor fault)
  double clear_persistence_s = 0.5;  ///< below clear_rad this long clears
  double motion_margin = 1.0;        ///< thresholds grow by motion_margin·h·|θ̂̇|-envelope
  double motion_window_s = 0.1;      ///< decay time of the |θ̂̇| envelope

  void validate(const std::string& prefix = "safety.sensor_fault") const;
};

class SensorFaultDetector {
 public:
  struct JointResult {
    Debouncer::Edge edge;
    double estimate_rad = 0.0;  ///< f̂_s,j
    double margin_rad = 0.0;    ///< m_j
    bool by_jump = false;       ///< the raise (if any) came from the jump path
  };
  using Result = std::array<JointResult, kJoints>;

  /// h_nominal_s: nominal output delay per joint (the delay model's h, ≥ 0).
  SensorFaultDetector(const SensorFaultConfig& config, const Vec2& h_nominal_s);

  const Result& step(double t_s, const Vec2& fs_hat_rad, const Vec2& theta_dot_hat_rad_s);
  bool active(int joint) const { return joints_[static_cast<std::size_t>(joint)].debounce.active(); }
  void reset();

 private:
  struct Joint {
    Debouncer debounce;            // smooth path and clearing
    double speed_envelope = 0.0;
    double prev_estimate = std::numeric_limits<double>::quiet_NaN();
    double jump_s = std::numeric_limits<double>::quiet_NaN();  // pending jump confirmation
  };

  SensorFaultConfig config_;
  Vec2 h_s_;
  std::array<Joint, kJoints> joints_{};
  double prev_t_s_ = std::numeric_limits<double>::quiet_NaN();
  Result result_{};
};

}  // namespace ptsurg::core::safety
