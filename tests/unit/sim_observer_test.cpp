// The prescribed-time descriptor observer (eqs. 31–47) against the plant it observes:
// convergence within T_p from initial errors spanning two orders of magnitude, the
// sensor-fault estimate of eq. (89), and the numerical check of condition (54).

#include "config/scenario_loader.hpp"
#include "core/linalg.hpp"
#include "core/observer/pt_observer.hpp"
#include "core/sim/plant.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>
#include <random>
#include <string>

using namespace ptsurg::core;

namespace {

sim::Scenario scenario(const std::string& name) {
  return ptsurg::config::load_scenario(std::string(PTSURG_SOURCE_DIR) + "/deploy/scenarios/" + name, {});
}

struct Probe {
  double error_at_tp = 0.0;   ///< ‖θ̂ − θ‖ at t0 + T_p
  double initial_error = 0.0; ///< ‖θ̂ − θ‖ at t0
  double fs_rms_error = 0.0;  ///< RMS of ξ̂_fs − ξ_fs after the fault onset + T_p
  double fs_rms = 0.0;        ///< RMS of ξ_fs over the same window
};

// Open loop: the plant held near θ0 by its static load plus a small excitation, the
// sensor channel of the scenario, the observer started with ξ̂(0) = [θ0 + e_θ; e_ω].
Probe run(const sim::Scenario& s, const Vec2& e_theta, const Vec2& e_omega, double t_end_s,
          const channels::ChannelsConfig& ch) {
  const double dt = s.sim.dt_s;
  const model::RobotModel model(s.plant_params());
  sim::Plant plant(s.plant_params(), s.sim.plant_substeps);
  const Vec2 th0(M_PI / 8, M_PI / 8);
  plant.reset(th0, Vec2::Zero());
  channels::ActuatorChannel actuator(ch, dt);
  channels::SensorChannel sensor(ch, dt, th0);
  observer::PtObserver obs(s.observer, s.robot);
  const double tp = s.observer.timebase.tp_s;
  const double fs_onset = ch.sensor_fault_rad[0].onset_s;
  Probe p;
  double sum_e2 = 0.0, sum_f2 = 0.0;
  long n = 0;
  const long steps = std::lround(t_end_s / dt);
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    sensor.push_truth(t, plant.theta_rad());
    const Vec2 y = sensor.measure(t);
    const Vec2 u = model.potential_force(th0) + Vec2(0.05 * std::sin(3.0 * t), 0.02 * std::cos(2.0 * t));
    if (k == 0) obs.reset(t, y, (Vec4() << th0 + e_theta, e_omega).finished());
    const auto& o = obs.step({t, y, u}, k == 0 ? 0.0 : dt);
    const double e = (o.xi_hat.head<2>() - plant.theta_rad()).norm();
    if (k == 0) p.initial_error = e;
    if (k == std::lround(tp / dt)) p.error_at_tp = e;
    if (fs_onset > 0.0 && t >= fs_onset + tp) {
      const Vec2 fs_true = y - plant.theta_rad();
      sum_e2 += (o.fs_hat - fs_true).squaredNorm();
      sum_f2 += fs_true.squaredNorm();
      ++n;
    }
    actuator.push_command(t, u);
    plant.advance(actuator, t, dt);
  }
  if (n > 0) {
    p.fs_rms_error = std::sqrt(sum_e2 / static_cast<double>(n));
    p.fs_rms = std::sqrt(sum_f2 / static_cast<double>(n));
  }
  return p;
}

}  // namespace

TEST_CASE("observer converges within T_p from initial errors over two orders of magnitude") {
  // Fault-free plant and sensor (no delays), each scenario's own observer gains.
  constexpr double kTolRad = 1e-3;  // absolute: the same bound for every initial error
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> dir(-1.0, 1.0);
  for (const char* name : {"step.yaml", "fault-resilience.yaml"}) {
    sim::Scenario s = scenario(name);
    s.uncertainty = sim::Uncertainty{};
    const channels::ChannelsConfig healthy;  // no faults, delays or disturbance
    for (double magnitude : {0.01, 0.1, 1.0}) {
      for (int trial = 0; trial < 3; ++trial) {
        const Vec2 e = magnitude * Vec2(dir(rng), dir(rng)).normalized();
        const Vec2 eo = 10.0 * magnitude * Vec2(dir(rng), dir(rng));
        const Probe p = run(s, e, eo, s.observer.timebase.tp_s + 0.05, healthy);
        INFO(name << ": |e0| = " << p.initial_error << " rad, error at T_p = " << p.error_at_tp);
        CHECK(p.initial_error == Approx(magnitude).epsilon(1e-9));
        CHECK(p.error_at_tp < kTolRad);
      }
    }
  }
}

TEST_CASE("without the healthy-sensor prior an initial error is mistaken for a sensor fault") {
  // Cross-check of the choice in docs/control-design.md: the same start, but the
  // observer may attribute the initial discrepancy to ξ_fs inside the window.
  sim::Scenario s = scenario("step.yaml");
  s.uncertainty = sim::Uncertainty{};
  s.observer.healthy_sensor_in_window = false;
  const Probe p = run(s, Vec2(1.0, 0.0), Vec2::Zero(), s.observer.timebase.tp_s + 0.05, {});
  CHECK(p.error_at_tp > 0.01);
}

TEST_CASE("observer estimates the sensor fault of eq. (89) after T_p") {
  sim::Scenario s = scenario("step.yaml");
  channels::ChannelsConfig ch = s.channels;
  ch.actuator_fault_nm = {};
  ch.disturbance_nm = {};
  for (auto& f : ch.sensor_fault_rad) f = {3.0, std::numeric_limits<double>::infinity(), 0.0, M_PI / 30, M_PI / 2, 0.0};
  const Probe p = run(s, Vec2::Zero(), Vec2::Zero(), 15.0, ch);
  INFO("RMS of ξ_fs = " << p.fs_rms << " rad, RMS estimation error = " << p.fs_rms_error << " rad");
  REQUIRE(p.fs_rms > 0.05);
  CHECK(p.fs_rms_error < 0.1 * p.fs_rms);
}

TEST_CASE("condition (54) is checked numerically and failing gains are refused") {
  const sim::Scenario s = scenario("step.yaml");
  const observer::LyapunovCheck ok = observer::PtObserver::check_gains(s.observer);
  REQUIRE(ok.ok);
  CHECK(ok.min_eig_p > 0.0);
  const Mat6 al = observer::PtObserver::a_l(s.observer);
  CHECK((al.transpose() * ok.p + ok.p * al + Mat6::Identity()).norm() < 1e-8);

  // Per joint Ā_L has characteristic polynomial s³ + ((l_fs+1)/Y)s² + (l_θ/Y)s + l_ω/Y:
  // Hurwitz iff (l_fs + 1)·l_θ > l_ω·Y. Cross the boundary on l_omega.
  observer::ObserverConfig bad = s.observer;
  bad.l_omega = 1.05 * (bad.l_fs + 1.0) * bad.l_theta / bad.y_gain;
  CHECK_FALSE(observer::PtObserver::check_gains(bad).ok);
  observer::ObserverConfig good = s.observer;
  good.l_omega = 0.95 * (good.l_fs + 1.0) * good.l_theta / good.y_gain;
  CHECK(observer::PtObserver::check_gains(good).ok);
  try {
    observer::PtObserver o(bad, s.robot);
    FAIL("gains failing (54) were accepted");
  } catch (const ConfigError& e) {
    CHECK(e.key() == "observer.l_theta");
    CHECK(std::string(e.what()).find("(54)") != std::string::npos);
  }
}

namespace {

struct Window {
  double theta_err = 0.0;      ///< ‖θ̂ − θ‖ at t0 + T_p
  double theta_dot_err = 0.0;  ///< ‖θ̂̇ − θ̇‖ at t0 + T_p
  double fs_err = 0.0;         ///< ‖ξ̂_fs − ξ_fs‖ at t0 + T_p
  double enter_s = 0.0;        ///< from the last time any of the three was outside its bound
};

constexpr double kThetaBound = 0.02, kThetaDotBound = 0.2, kFsBound = 0.02;

// The observer alone on the nominal plant (healthy sensor, the scenario's delays off), started
// with ξ̂(0) = [θ(0) + e_θ; e_ω]: the true errors at t0 + T_p and when they entered the bounds.
Window window(sim::Scenario s, double tp, const Vec2& e_theta, const Vec2& e_omega) {
  s.uncertainty = sim::Uncertainty{};
  s.observer.timebase.tp_s = tp;
  s.observer.initial_estimate.from = observer::InitialEstimateSource::kValues;
  const Vec2 th0(M_PI / 8, M_PI / 8);
  s.observer.initial_estimate.theta_rad = th0 + e_theta;
  s.observer.initial_estimate.theta_dot_rad_s = e_omega;
  const double dt = s.sim.dt_s;
  const model::RobotModel model(s.plant_params());
  sim::Plant plant(s.plant_params(), s.sim.plant_substeps);
  plant.reset(th0, Vec2::Zero());
  const channels::ChannelsConfig ch;  // no faults, delays or disturbance
  channels::ActuatorChannel actuator(ch, dt);
  channels::SensorChannel sensor(ch, dt, th0);
  observer::PtObserver obs(s.observer, s.robot);
  Window w;
  const long k_tp = std::lround(tp / dt);
  for (long k = 0; k <= k_tp; ++k) {
    const double t = static_cast<double>(k) * dt;
    sensor.push_truth(t, plant.theta_rad());
    const Vec2 y = sensor.measure(t);
    const Vec2 u = model.potential_force(th0) + Vec2(0.3 * std::sin(3.0 * t), 0.2 * std::cos(2.0 * t));
    if (k == 0) obs.reset(t, y);
    const auto& o = obs.step({t, y, u}, k == 0 ? 0.0 : dt);
    const double e_th = (o.xi_hat.head<2>() - plant.theta_rad()).norm();
    const double e_om = (o.xi_hat.tail<2>() - plant.theta_dot_rad_s()).norm();
    const double e_fs = (o.fs_hat - (y - plant.theta_rad())).norm();
    if (e_th > kThetaBound || e_om > kThetaDotBound || e_fs > kFsBound) w.enter_s = t + dt;
    if (k == k_tp) w = {e_th, e_om, e_fs, w.enter_s};
    actuator.push_command(t, u);
    plant.advance(actuator, t, dt);
  }
  return w;
}

}  // namespace

TEST_CASE("prescribed time: the true estimation error is within its bound at t0 + T_p for every T_p") {
  // T_p over the range a user may set, initial errors up to 0.5 rad and 5 rad/s in every
  // sign combination; the time-scaled law of the shipped model-error scenario.
  const sim::Scenario s = scenario("model-error.yaml");
  REQUIRE(s.observer.pt_form == timebase::PtForm::kTimeScaled);
  const std::vector<double> tps{0.1, 0.2, 0.5, 1.0, 2.0};
  std::vector<double> worst_enter;
  for (double tp : tps) {
    double worst = 0.0;
    for (double a : {-0.5, 0.5})
      for (double b : {-5.0, 5.0})
        for (const Vec2& dir : {Vec2(1.0, 1.0), Vec2(1.0, -1.0)}) {
          const Window w = window(s, tp, a * dir, b * Vec2(dir(1), dir(0)));
          INFO("T_p = " << tp << " e_theta = " << a << " e_omega = " << b << ": errors at T_p "
                        << w.theta_err << " rad, " << w.theta_dot_err << " rad/s, fs " << w.fs_err
                        << "; entered at " << w.enter_s << " s");
          CHECK(w.theta_err < kThetaBound);
          CHECK(w.theta_dot_err < kThetaDotBound);
          CHECK(w.fs_err < kFsBound);
          CHECK(w.enter_s < tp);
          worst = std::max(worst, w.enter_s);
        }
    worst_enter.push_back(worst);
  }
  // Shrinking T_p shrinks the convergence time: the worst entry time grows with T_p, and
  // stays a sizeable fraction of it (the convergence is set by T_p, not by fixed poles).
  for (std::size_t i = 0; i < tps.size(); ++i) {
    INFO("T_p = " << tps[i] << ": worst entry " << worst_enter[i] << " s");
    CHECK(worst_enter[i] > 0.3 * tps[i]);
    if (i > 0) CHECK(worst_enter[i] > worst_enter[i - 1]);
  }
}

TEST_CASE("prescribed time ablation: with the printed linear form the convergence ignores T_p") {
  // pt_form linear with Table 2's Pi and k_o: the fixed gains alone act in the window, so the
  // entry time is the same whatever T_p, and a window shorter than it is missed.
  sim::Scenario s = scenario("model-error.yaml");
  s.observer.pt_form = timebase::PtForm::kLinear;
  s.observer.pi_theta = s.observer.pi_omega = 1e-3;
  s.observer.timebase.k_rho = 1e-10;
  const Vec2 e_th(0.5, 0.5), e_om(5.0, -5.0);
  const Window lin_05 = window(s, 0.5, e_th, e_om), lin_2 = window(s, 2.0, e_th, e_om);
  const Window lin_short = window(s, 0.05, e_th, e_om);
  INFO("linear: entry " << lin_05.enter_s << " s (T_p 0.5), " << lin_2.enter_s << " s (T_p 2), "
                        << lin_short.enter_s << " s (T_p 0.05)");
  CHECK(std::abs(lin_2.enter_s - lin_05.enter_s) < 0.05 * lin_2.enter_s);
  CHECK(lin_short.enter_s >= 0.05);  // missed
  // The time-scaled law on the same starts: the entry time follows T_p.
  const sim::Scenario pt = scenario("model-error.yaml");
  const Window pt_05 = window(pt, 0.5, e_th, e_om), pt_2 = window(pt, 2.0, e_th, e_om);
  INFO("time_scaled: entry " << pt_05.enter_s << " s (T_p 0.5), " << pt_2.enter_s << " s (T_p 2)");
  CHECK(pt_2.enter_s > 3.0 * pt_05.enter_s);
}
TEST_CASE("a gap of missed measurements is stepped period by period, not jumped over") {
  // A realtime estimator that missed n − 1 measurements steps the observer once
  // over the gap. The plant rested at θ0 under its static load, the observer has
  // converged; during the gap the robot moved by 0.01 rad (the next measurement).
  // Stepped period by period (y and u held) the estimate moves toward the new
  // measurement without overshoot; one RK4 step of n·dt excites the stiff mode and
  // throws the estimate beyond it (the jump of issue 10's realtime runs).
  sim::Scenario s = scenario("step.yaml");
  s.uncertainty = sim::Uncertainty{};
  const double dt = s.sim.dt_s;
  const model::RobotModel model(s.plant_params());
  const Vec2 th0(M_PI / 8, M_PI / 8);
  const Vec2 u = model.potential_force(th0);
  observer::PtObserver a(s.observer, s.robot);
  a.reset(0.0, th0, (Vec4() << th0, Vec2::Zero()).finished());
  const long settle = std::lround((s.observer.timebase.tp_s + 0.5) / dt);
  for (long k = 1; k <= settle; ++k) a.step({static_cast<double>(k) * dt, th0, u}, dt);
  REQUIRE((a.output().xi_hat.head<2>() - th0).norm() < 1e-6);
  const Vec2 moved = th0 + Vec2(0.01, -0.01);
  for (const std::uint64_t n : {50u, 100u}) {
    const double t = static_cast<double>(settle) * dt + static_cast<double>(n) * dt;
    observer::PtObserver gap = a, one = a, each = a;
    const Vec2 th_gap = gap.step_over_gap({t, moved, u}, dt, n).xi_hat.head<2>();
    const Vec2 th_one = one.step({t, moved, u}, static_cast<double>(n) * dt).xi_hat.head<2>();
    // every period stepped with the same held input, at its own time
    for (std::uint64_t i = n; i >= 1; --i) each.step({t - static_cast<double>(i - 1) * dt, moved, u}, dt);
    const double d0 = (moved - th0).norm();
    INFO("gap of " << n << " periods: |θ̂ − y| " << (th_gap - moved).norm() << " rad stepped, "
                   << (th_one - moved).norm() << " rad in one step (the robot moved " << d0 << " rad)");
    CHECK((th_gap - each.output().xi_hat.head<2>()).norm() < 1e-12);
    CHECK((th_gap - moved).norm() < d0);      // toward the measurement, no overshoot
    CHECK((th_one - moved).norm() > 2 * d0);  // one step over the gap overshoots
  }
}
