// The plant's local hold law (core/safety/hold_law.hpp) on the true plant of the
// scenarios: it brings a moving robot to rest at the posture measured when the
// hold began, for input and output delays well beyond the controller's design
// bounds; with an exact model exactly there, and under a constant actuator fault
// off by the offset the linearised statics predict (the model's stiffness by
// finite differences); never beyond the saturation.

#include "config/scenario_loader.hpp"
#include "core/channels/channels.hpp"
#include "core/safety/hold_law.hpp"
#include "core/sim/plant.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace ptsurg::core;

namespace {

const std::string kScenario = std::string(PTSURG_SOURCE_DIR) + "/deploy/scenarios/fault-resilience.yaml";

struct HoldRun {
  Vec2 theta_hold = Vec2::Zero();
  Vec2 theta_end = Vec2::Zero();
  double swing_last_s = 0.0;  ///< max |θ(t) − θ(t_end)| over the last second
  double u_peak = 0.0;
  bool finite = true;
};

/// The plant starts at θ0 with velocity θ̇0 and is held from t = 0 on its delayed
/// measurement y(t) = θ(t − h); the hold's command reaches it τ later.
HoldRun run_hold(const model::RobotParams& plant_params, const model::RobotParams& nominal, double tau_s,
                 double h_s, const Vec2& fault_nm, double duration_s) {
  const double dt = 1e-3;
  channels::ChannelsConfig ch;
  for (int j = 0; j < 2; ++j) {
    const auto u = static_cast<std::size_t>(j);
    ch.input_delay_s[u].offset = tau_s;
    ch.output_delay_s[u].offset = h_s;
    ch.actuator_fault_nm[u].offset = fault_nm(j);
  }
  const Vec2 theta0(0.5, -0.3), theta_dot0(3.0, -2.0);
  sim::Plant plant(plant_params, 4);
  plant.reset(theta0, theta_dot0);
  channels::ActuatorChannel actuator(ch, dt);
  channels::SensorChannel sensor(ch, dt, theta0);
  safety::HoldLaw hold(nominal, ch.u_max_nm);

  HoldRun r;
  const auto steps = static_cast<std::size_t>(std::llround(duration_s / dt));
  std::vector<Vec2> theta(steps);
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    sensor.push_truth(t, plant.theta_rad());
    const Vec2 y = sensor.measure(t);
    if (k == 0) {
      hold.engage(y);
      r.theta_hold = y;
    }
    const Vec2 u = hold.command();
    r.u_peak = std::max(r.u_peak, u.cwiseAbs().maxCoeff());
    actuator.push_command(t, u);
    plant.advance(actuator, t, dt);
    theta[k] = plant.theta_rad();
    if (!theta[k].allFinite()) {
      r.finite = false;
      return r;
    }
  }
  r.theta_end = theta.back();
  for (std::size_t k = steps - 1000; k < steps; ++k)
    r.swing_last_s = std::max(r.swing_last_s, (theta[k] - r.theta_end).cwiseAbs().maxCoeff());
  return r;
}

}  // namespace

TEST_CASE("the hold law brings a moving robot to rest at the held posture under any delay", "[hold]") {
  const sim::Scenario s = ptsurg::config::load_scenario(kScenario, {});
  const double tau = GENERATE(0.0, 0.35, 1.0);
  const double h = GENERATE(0.0, 0.2, 1.0);
  CAPTURE(tau, h);
  // The true plant of the scenario (mass, stiffness, damping off the nominal model).
  const HoldRun r = run_hold(s.plant_params(), s.robot, tau, h, Vec2::Zero(), 20.0);
  REQUIRE(r.finite);
  CHECK(r.swing_last_s < 1e-3);  // at rest
  // Held where it was measured; the nominal/true mismatch moves the rest posture by
  // a fraction of the posture itself, not by the motion it had.
  CHECK((r.theta_end - r.theta_hold).cwiseAbs().maxCoeff() < 0.2 * r.theta_hold.cwiseAbs().maxCoeff());
  CHECK(r.u_peak <= s.channels.u_max_nm.maxCoeff() + 1e-12);
}

TEST_CASE("with an exact model the hold is exact, and a constant actuator fault leaves the predicted offset", "[hold]") {
  const sim::Scenario s = ptsurg::config::load_scenario(kScenario, {});
  const HoldRun exact = run_hold(s.robot, s.robot, 0.35, 0.2, Vec2::Zero(), 20.0);
  REQUIRE(exact.finite);
  CHECK((exact.theta_end - exact.theta_hold).cwiseAbs().maxCoeff() < 1e-4);

  const Vec2 f(0.05, -0.03);
  const HoldRun faulty = run_hold(s.robot, s.robot, 0.35, 0.2, f, 20.0);
  REQUIRE(faulty.finite);
  // Statics at rest: K(θ) = K(θ_h) + f. Linearised about θ_h with the model's
  // stiffness matrix by central differences: e = (∂K/∂θ)⁻¹ f.
  const model::RobotModel m(s.robot);
  Mat2 J;
  const double d = 1e-6;
  for (int j = 0; j < 2; ++j) {
    Vec2 dp = faulty.theta_hold, dm = faulty.theta_hold;
    dp(j) += d;
    dm(j) -= d;
    J.col(j) = (m.potential_force(dp) - m.potential_force(dm)) / (2 * d);
  }
  const Vec2 predicted = J.inverse() * f;
  const Vec2 e = faulty.theta_end - faulty.theta_hold;
  CAPTURE(e.transpose(), predicted.transpose());
  CHECK((e - predicted).cwiseAbs().maxCoeff() < 0.05 * predicted.cwiseAbs().maxCoeff());
}

TEST_CASE("the hold command is saturated and a non-finite measurement keeps the posture", "[hold]") {
  const sim::Scenario s = ptsurg::config::load_scenario(kScenario, {});
  safety::HoldLaw hold(s.robot, s.channels.u_max_nm);
  CHECK_FALSE(hold.engaged());
  hold.engage(Vec2(0.2, 0.1));
  CHECK(hold.engaged());
  const Vec2 at_posture = hold.command();
  CHECK(at_posture.isApprox(model::RobotModel(s.robot).potential_force(Vec2(0.2, 0.1))));
  hold.engage(Vec2(std::nan(""), 0.0));
  CHECK(hold.command() == at_posture);
  CHECK(hold.posture_rad() == Vec2(0.2, 0.1));
  safety::HoldLaw weak(s.robot, Vec2(0.5, 0.5));
  weak.engage(Vec2(1.5, -1.5));  // beyond what 0.5 N·m holds
  CHECK(weak.command() == Vec2(0.5, -0.5));
}
