#include "core/sim/plant.hpp"

namespace ptsurg::core::sim {

Plant::Plant(const model::RobotParams& params, int substeps) : model_(params), substeps_(substeps) {}

void Plant::reset(const Vec2& theta0_rad, const Vec2& theta_dot0_rad_s) {
  theta_ = theta0_rad;
  theta_dot_ = theta_dot0_rad_s;
}

void Plant::advance(const channels::ActuatorChannel& actuator, double t_s, double dt_s) {
  const double h = dt_s / substeps_;
  auto acc = [&](double t, const Vec2& q, const Vec2& qd) {
    return model_.acceleration(q, qd, actuator.applied_force(t));
  };
  for (int i = 0; i < substeps_; ++i) {
    const double t = t_s + i * h;
    const Vec2 q = theta_, qd = theta_dot_;
    const Vec2 k1q = qd, k1v = acc(t, q, qd);
    const Vec2 k2q = qd + 0.5 * h * k1v, k2v = acc(t + 0.5 * h, q + 0.5 * h * k1q, k2q);
    const Vec2 k3q = qd + 0.5 * h * k2v, k3v = acc(t + 0.5 * h, q + 0.5 * h * k2q, k3q);
    const Vec2 k4q = qd + h * k3v, k4v = acc(t + h, q + h * k3q, k4q);
    theta_ = q + h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
    theta_dot_ = qd + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
}

}  // namespace ptsurg::core::sim
