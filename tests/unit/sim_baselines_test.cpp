// The fair-comparison machinery of issue 9: divergence flagged instead of averaged,
// the fault-free variant, min-jerk reference shaping, baselines fed the observer,
// the DNN ablation (Γ = 0) and the `ptsurg tune` search.

#include "core/controller/baseline_controllers.hpp"
#include "core/controller/dnn.hpp"
#include "core/sim/metrics.hpp"
#include "core/sim/simulator.hpp"
#include "core/sim/tuning.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace ptsurg::core;

namespace {

/// A trace with the simulator's columns: θ_1 follows `theta1(t)`, θ̇_1 its slope; the
/// rest at zero; r = 0; u_s = 1 on both joints.
template <class F>
sim::Trace ramp_trace(const sim::Scenario& s, F theta1) {
  sim::Trace tr(sim::trace_columns());
  const long n = std::lround(s.sim.duration_s / s.sim.dt_s);
  std::vector<double> row(tr.cols(), 0.0);
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * s.sim.dt_s;
    std::fill(row.begin(), row.end(), 0.0);
    row[tr.column("t_s")] = t;
    row[tr.column("theta_1")] = theta1(t);
    row[tr.column("e_1")] = theta1(t);
    row[tr.column("theta_dot_1")] = (theta1(t + 1e-6) - theta1(t - 1e-6)) / 2e-6;
    row[tr.column("u_s_1")] = row[tr.column("u_s_2")] = 1.0;
    tr.append(row.begin(), row.end());
  }
  return tr;
}

sim::Scenario short_scenario() {
  sim::Scenario s;
  s.sim.duration_s = 2.0;
  s.reference.steps = {{0.0, Vec2(0.1, 0.1)}, {1.0, Vec2(0.3, 0.3)}};
  s.channels = {};
  return s;
}

}  // namespace

TEST_CASE("a run whose angle leaves the physical range is diverged, its figures NaN") {
  const sim::Scenario s = short_scenario();
  // θ_1 grows 4 rad/s: crosses π at t = π/4 s.
  const sim::Metrics out = sim::compute_metrics(s, ramp_trace(s, [](double t) { return 4.0 * t; }));
  CHECK(out.diverged);
  CHECK(std::abs(out.diverged_at_s - std::ceil(M_PI / 4 / s.sim.dt_s) * s.sim.dt_s) < 1.5 * s.sim.dt_s);
  CHECK(out.diverged_reason.find("theta_1") != std::string::npos);
  CHECK(out.diverged_reason.find("physical_theta_max_rad") != std::string::npos);
  CHECK(std::isnan(out.tracking_rms_rad(0)));
  CHECK(std::isnan(out.effort_rms(0)));
  CHECK(std::isnan(out.integral_u2));
  CHECK(std::isnan(out.settling_max_s));
  CHECK(out.settling_per_event.empty());

  // The same ramp, stopped at 3 rad (inside [−π, π]), is an ordinary run: u_s = 1 gives
  // ∫‖u_s‖² dt = 2 T and an effort RMS of 1 on each joint.
  const sim::Metrics in = sim::compute_metrics(s, ramp_trace(s, [](double t) { return std::min(4.0 * t, 3.0); }));
  CHECK_FALSE(in.diverged);
  CHECK(std::isnan(in.diverged_at_s));
  CHECK(in.integral_u2 == Approx(2.0 * s.sim.duration_s));
  CHECK(in.effort_rms(0) == Approx(1.0));
  CHECK(in.tracking_rms_rad(0) > 2.0);
  CHECK(in.theta_dot_max_abs_rad_s(0) == Approx(4.0).epsilon(1e-3));
}

TEST_CASE("a rate beyond physical_theta_dot_max_rad_s is diverged too") {
  sim::Scenario s = short_scenario();
  s.metrics.physical_theta_dot_max_rad_s = 50.0;
  // 0.2 sin(300 t): |θ| ≤ 0.2 rad but |θ̇| up to 60 rad/s.
  const sim::Metrics m = sim::compute_metrics(s, ramp_trace(s, [](double t) { return 0.2 * std::sin(300.0 * t); }));
  CHECK(m.diverged);
  CHECK(m.diverged_reason.find("theta_dot_1") != std::string::npos);
  s.metrics.physical_theta_dot_max_rad_s = 70.0;
  CHECK_FALSE(sim::compute_metrics(s, ramp_trace(s, [](double t) { return 0.2 * std::sin(300.0 * t); })).diverged);
}

TEST_CASE("the simulator's own blow-up becomes diverged metrics, not a crash") {
  const sim::Scenario s = short_scenario();
  const sim::Metrics m = sim::diverged_metrics(s, "non-finite control input u at step 3");
  CHECK(m.diverged);
  CHECK(m.diverged_reason == "non-finite control input u at step 3");
  CHECK(std::isnan(m.tracking_rms_rad(1)));
  CHECK(std::isnan(m.integral_u2));
}

TEST_CASE("the fault-free variant drops the faults and the delays that start later, keeps the rest") {
  sim::Scenario s = short_scenario();
  s.channels.actuator_fault_nm[0] = {0.0, INFINITY, 0.1, 0.0, 0.0, 0.0};
  s.channels.sensor_fault_rad[1] = {0.5, INFINITY, 0.0, 0.1, 1.0, 0.0};
  s.channels.input_delay_s[0] = {0.0, INFINITY, 0.002, 0.0, 0.0, 0.0};   // nominal, from t = 0
  s.channels.input_delay_s[1] = {0.5, INFINITY, 0.2, 0.1, 0.5, 0.0};     // a fault event
  s.channels.disturbance_nm[0] = {0.0, INFINITY, 0.0, 0.02, 2.0, 0.0};   // standing
  const sim::Scenario f = sim::fault_free_variant(s);
  CHECK(f.channels.actuator_fault_nm[0].is_zero());
  CHECK(f.channels.sensor_fault_rad[1].is_zero());
  CHECK(f.channels.input_delay_s[0].offset == 0.002);
  CHECK(f.channels.input_delay_s[1].is_zero());
  CHECK(f.channels.disturbance_nm[0].amplitude == 0.02);
  // Nothing left for the metrics to book as a fault.
  f.validate();
  const sim::Metrics m = sim::compute_metrics(f, ramp_trace(f, [](double) { return 0.0; }));
  CHECK(m.faults.empty());
}

TEST_CASE("min_jerk shaping: ends on the target, respects the rate and acceleration bounds") {
  sim::ReferenceConfig r;
  r.steps = {{0.0, Vec2(0.0, 0.1)}, {1.0, Vec2(1.2, 0.4)}, {5.0, Vec2(0.2, 0.4)}};
  r.shaping = sim::ReferenceConfig::Shaping::kMinJerk;
  r.max_speed_rad_s = 1.0;
  r.max_accel_rad_s2 = 10.0;
  r.validate();
  // Step 1: joint 1 moves 1.2 rad, rate-limited: T = 1.875 · 1.2 / 1 = 2.25 s.
  const double T = r.transition_s(1);
  CHECK(T == Approx(2.25));
  CHECK((r.value(1.0) - Vec2(0.0, 0.1)).norm() < 1e-15);
  CHECK((r.value(1.0 + T) - Vec2(1.2, 0.4)).norm() < 1e-15);
  CHECK((r.step_value(1.5) - Vec2(1.2, 0.4)).norm() == 0.0);  // the target
  // Both joints arrive together: half-way in time is half-way in angle (the move is symmetric).
  CHECK((r.value(1.0 + T / 2) - Vec2(0.6, 0.25)).norm() < 1e-12);
  double vmax = 0.0, amax = 0.0, worst_dv = 0.0, worst_da = 0.0;
  const double h = 1e-5;
  for (double t = 0.9; t < 4.0; t += 0.001) {
    vmax = std::max(vmax, r.velocity(t).cwiseAbs().maxCoeff());
    amax = std::max(amax, r.acceleration(t).cwiseAbs().maxCoeff());
    // ṙ and r̈ are the derivatives of r (central differences, away from the move's ends).
    if (t > 1.0 + 2 * h && t < 1.0 + T - 2 * h) {
      worst_dv = std::max(worst_dv, ((r.value(t + h) - r.value(t - h)) / (2 * h) - r.velocity(t)).norm());
      worst_da = std::max(worst_da, ((r.velocity(t + h) - r.velocity(t - h)) / (2 * h) - r.acceleration(t)).norm());
    }
  }
  CHECK(vmax <= 1.0 + 1e-12);
  CHECK(vmax > 0.999);  // the rate bound is the active one
  CHECK(amax <= 10.0);
  CHECK(worst_dv < 1e-6);
  CHECK(worst_da < 1e-5);
  // Step 2: 1 rad back, T = 1.875 s, over before t = 5 + T.
  CHECK(r.transition_s(2) == Approx(1.875));
  CHECK(r.velocity(5.0 + 1.875 + 0.01).norm() == 0.0);

  // Unshaped: the steps as printed.
  r.shaping = sim::ReferenceConfig::Shaping::kNone;
  CHECK((r.value(1.0) - Vec2(1.2, 0.4)).norm() == 0.0);
  CHECK(r.velocity(1.5).norm() == 0.0);
}

TEST_CASE("min_jerk shaping: a move that outlasts the next step is refused naming the key") {
  sim::ReferenceConfig r;
  r.steps = {{0.0, Vec2(0.0, 0.0)}, {1.0, Vec2(1.0, 0.0)}, {2.0, Vec2(0.0, 0.0)}};
  r.shaping = sim::ReferenceConfig::Shaping::kMinJerk;
  r.max_speed_rad_s = 1.0;  // T = 1.875 s > 1 s between the steps
  try {
    r.validate();
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(e.key() == "reference.steps[2].t_s");
  }
  r.max_speed_rad_s = 2.0;  // T = max(0.94, sqrt(0.577)) s < 1 s
  CHECK_NOTHROW(r.validate());
  r.max_speed_rad_s = 0.0;
  CHECK_THROWS_AS(r.validate(), ConfigError);
}

TEST_CASE("a baseline with use_observer acts on the observer's estimate, not on y") {
  const model::RobotParams robot{};
  controller::PidConfig cfg;
  cfg.ki = 0.0;
  cfg.kd = 0.0;
  cfg.nominal_feedforward = false;
  controller::ControlInput in;
  in.r_rad = Vec2(0.2, 0.2);
  in.y_rad = Vec2(0.2, 0.2);                 // measurement on the reference
  in.xi_hat << 0.1, 0.1, 0.0, 0.0;           // estimate 0.1 rad short of it
  controller::PidController on_y(cfg, robot, Vec2(100.0, 100.0));
  on_y.reset(0.0, in.y_rad);
  CHECK(on_y.step(in, 1e-3).u_nm.norm() == 0.0);
  cfg.use_observer = true;
  controller::PidController on_estimate(cfg, robot, Vec2(100.0, 100.0));
  on_estimate.reset(0.0, in.y_rad);
  const Vec2 u = on_estimate.step(in, 1e-3).u_nm;
  const model::RobotModel m(robot);
  CHECK((u - m.inertia(Vec2::Zero()) * (cfg.kp * Vec2(0.1, 0.1))).norm() < 1e-12);

  controller::SmcConfig smc;
  smc.use_observer = true;
  smc.nominal_feedforward = false;
  controller::SmcController sm(smc, robot, Vec2(100.0, 100.0));
  sm.reset(0.0, in.y_rad);
  CHECK(sm.step(in, 1e-3).u_nm.norm() > 0.0);
  CHECK((sm.step(in, 1e-3).theta_hat_rad - Vec2(0.1, 0.1)).norm() == 0.0);
}

TEST_CASE("dnn.gamma = 0 is accepted and freezes the weights (learning off)") {
  controller::DnnConfig cfg;
  cfg.layers = {4, 4, 2};  // x of dimension 3 plus the bias
  cfg.activations = {controller::Activation::kTanh, controller::Activation::kLinear};
  cfg.gamma = 0.0;
  REQUIRE_NOTHROW(cfg.validate("dnn"));
  controller::Dnn off(cfg);
  cfg.gamma = 1.0;
  controller::Dnn on(cfg);
  const Eigen::Vector3d z(0.3, -0.2, 1.0);
  const Eigen::VectorXd before = off.forward(z);
  for (int k = 0; k < 10; ++k) {
    off.forward(z);
    off.update(Eigen::Vector2d(1.0, -1.0), 0.0, 1e-3);
    on.forward(z);
    on.update(Eigen::Vector2d(1.0, -1.0), 0.0, 1e-3);
  }
  CHECK((off.forward(z) - before).norm() == 0.0);
  CHECK((on.forward(z) - before).norm() > 1e-6);  // the same network with Γ > 0 does learn
  cfg.gamma = -1.0;
  CHECK_THROWS_AS(cfg.validate("dnn"), ConfigError);
}

TEST_CASE("tune: from a deliberately bad start the search lowers the objective") {
  sim::Scenario s = short_scenario();
  s.sim.duration_s = 3.0;
  s.reference.steps = {{0.0, Vec2(0.3, 0.3)}, {1.0, Vec2(0.6, 0.6)}, {2.0, Vec2(0.4, 0.4)}};
  s.pid.kp = 4.0;  // far too soft: the loop barely moves in a second
  s.pid.ki = 0.5;
  s.pid.kd = 1.0;
  sim::TuneOptions o;
  o.kind = controller::ControllerKind::kPid;
  o.budget = 15;
  const sim::TuneResult r = sim::tune(s, o);
  CHECK(r.evaluations <= o.budget);
  CHECK(r.start == std::vector<double>{4.0, 0.5, 1.0});
  INFO("J start " << r.start_objective.j << ", tuned " << r.best_objective.j);
  CHECK_FALSE(r.best_objective.diverged);
  CHECK(r.best_objective.j < 0.5 * r.start_objective.j);
  // The reported J is the objective of the reported gains.
  sim::Scenario tuned = s;
  for (std::size_t i = 0; i < 3; ++i) sim::set_gain(tuned, o.kind, i, r.best[i]);
  CHECK(sim::evaluate_objective(tuned, o).j == r.best_objective.j);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(r.best[i] >= r.params[i].lo);
    CHECK(r.best[i] <= r.params[i].hi);
  }
}

TEST_CASE("tune: a diverged run scores worse than any run in range") {
  sim::Scenario s = short_scenario();
  s.metrics.physical_theta_max_rad = 0.05;  // the reference itself (0.1 rad) is out of range
  sim::TuneOptions o;
  o.kind = controller::ControllerKind::kSmc;
  const sim::Objective j = sim::evaluate_objective(s, o);
  CHECK(j.diverged);
  CHECK(j.j >= o.divergence_penalty);
  CHECK(std::isnan(j.ise));
}

TEST_CASE("tune: bad options name the option") {
  sim::TuneOptions o;
  o.kind = controller::ControllerKind::kPtftc;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("--controller"));
  o.kind = controller::ControllerKind::kPid;
  o.budget = 1;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("--budget"));
  o.budget = 10;
  o.effort_weight = -1.0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("--effort-weight"));
}
