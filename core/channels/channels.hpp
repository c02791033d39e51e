#pragma once
// The actuator and sensor channels between controller and robot (eq. 9):
//
//   actuator:  F(t)  = sat(u(t − τ(t))) + f_a(t) + ω(t)            (9), (35), (87), (88)
//   sensor:    y(t)  = θ(t − h(t)) + f_s(t)                          (9), (89)
//
// f_a and ω are generalised forces (N·m) entering through M⁻¹ like u (G_fa = G_ω = G,
// see docs/parameters.md); f_s in rad; τ, h in s; sat(·) is per-joint ±u_max.

#include "core/channels/delay_line.hpp"
#include "core/channels/profile.hpp"

namespace ptsurg::core::channels {

/// Largest delay τ or h a channel accepts, s (sizes the history buffers).
inline constexpr double kMaxChannelDelay_s = 2.0;

struct ChannelsConfig {
  Vec2 u_max_nm{12.0, 12.0};   ///< saturation level per joint
  Profile2 actuator_fault_nm{};
  Profile2 sensor_fault_rad{};
  Profile2 input_delay_s{};
  Profile2 output_delay_s{};
  Profile2 disturbance_nm{};

  /// u_max > 0 finite per joint; every profile valid (Profile::validate); delay profiles
  /// within [0, kMaxChannelDelay_s] for all t. Keys: prefix + ".u_max_nm[i]",
  /// prefix + ".input_delay_s[i]" (+ ".offset" … for a profile field).
  void validate(const std::string& prefix = "channels") const;
  double max_input_delay_s() const;   ///< max over joints and t of τ_i(t)
  double max_output_delay_s() const;  ///< max over joints and t of h_i(t)
};

/// Per-joint saturation: sat(u)_i = clamp(u_i, −u_max_i, u_max_i).       (35)
inline Vec2 saturate(const Vec2& u, const Vec2& u_max) {
  return u.cwiseMax(-u_max).cwiseMin(u_max);
}

/// Realises F(t) = sat(u(t − τ(t))) + f_a(t) + ω(t), per joint i with its own τ_i(t):
/// u_τ,i(t) = sat(u_i(t − τ_i(t))). Push the controller's command each control step,
/// then read the force applied at any later time. The input history before the
/// first command is 0 (section 2.2). The constructor validates the config.
class ActuatorChannel {
 public:
  ActuatorChannel(const ChannelsConfig& config, double dt_s);
  void reset();
  void push_command(double t_s, const Vec2& u);  ///< unsaturated command u(t)
  Vec2 delayed_saturated(double t_s) const;      ///< u_τ = sat(u(t − τ(t)))
  Vec2 fault(double t_s) const;                  ///< f_a(t)
  Vec2 disturbance(double t_s) const;            ///< ω(t)
  Vec2 applied_force(double t_s) const;          ///< u_τ + f_a + ω
  Vec2 delay(double t_s) const;                  ///< τ(t)

 private:
  ChannelsConfig config_;
  DelayLine history_;
};

/// Realises y_i(t) = θ_i(t − h_i(t)) + f_s,i(t). Push the true θ each step; the
/// history before the first sample is θ0 (section 2.2). The constructor validates.
class SensorChannel {
 public:
  SensorChannel(const ChannelsConfig& config, double dt_s, const Vec2& theta0);
  void reset(const Vec2& theta0);
  void push_truth(double t_s, const Vec2& theta_rad);
  Vec2 measure(double t_s) const;  ///< y(t)
  Vec2 fault(double t_s) const;    ///< f_s(t)
  Vec2 delay(double t_s) const;    ///< h(t)

 private:
  ChannelsConfig config_;
  DelayLine history_;
};

}  // namespace ptsurg::core::channels
