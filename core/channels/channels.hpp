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

struct ChannelsConfig {
  Vec2 u_max_nm{12.0, 12.0};   ///< saturation level per joint
  Profile2 actuator_fault_nm{};
  Profile2 sensor_fault_rad{};
  Profile2 input_delay_s{};
  Profile2 output_delay_s{};
  Profile2 disturbance_nm{};

  void validate(const std::string& prefix = "channels") const;  ///< delays ≥ 0, u_max > 0
  double max_input_delay_s() const;
  double max_output_delay_s() const;
};

/// Per-joint saturation: sat(u)_i = clamp(u_i, −u_max_i, u_max_i).       (35)
inline Vec2 saturate(const Vec2& u, const Vec2& u_max) {
  return u.cwiseMax(-u_max).cwiseMin(u_max);
}

/// Realises F(t) = sat(u(t − τ(t))) + f_a(t) + ω(t). Push the controller's
/// command each control step, then read the force applied at any later time.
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

/// Realises y(t) = θ(t − h(t)) + f_s(t). Push the true θ each step.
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
