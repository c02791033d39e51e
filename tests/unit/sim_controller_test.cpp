// The composite-DNN controller's construction-time checks (A_m = 𝒜 − ℬK, Hurwitz,
// the Lyapunov P of (79)), its saturation (35), the baselines' basic behaviour and
// the fault predictor (core/controller/fault_predictor.hpp) against signals whose
// future is known in closed form.

#include "config/scenario_loader.hpp"
#include "core/controller/baseline_controllers.hpp"
#include "core/controller/fault_predictor.hpp"
#include "core/controller/ptftc_controller.hpp"
#include "core/observer/pt_observer.hpp"
#include "tests/support/alloc_counter.hpp"

#include <catch2/catch.hpp>

using namespace ptsurg::core;

namespace {
sim::Scenario step_scenario() {
  return ptsurg::config::load_scenario(std::string(PTSURG_SOURCE_DIR) + "/deploy/scenarios/step.yaml", {});
}
}  // namespace

TEST_CASE("K and K_r are read from A_m and A_r, and P solves the Lyapunov equation of A_m") {
  const sim::Scenario s = step_scenario();
  const controller::PtftcController c(s.ptftc, s.robot, s.channels.u_max_nm);
  // 𝒜 − ℬK reproduces A_m (ℬ = [0; I; 0]).
  Mat6 a = Mat6::Zero();
  a.block<2, 2>(0, 2).setIdentity();
  a.block<2, 2>(4, 0) = s.ptftc.k_i * Mat2::Identity();
  Eigen::Matrix<double, 6, 2> b = Eigen::Matrix<double, 6, 2>::Zero();
  b.block<2, 2>(2, 0).setIdentity();
  CHECK((a - b * c.k() - s.ptftc.a_m).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((a - b * c.k_r() - s.ptftc.a_r).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((s.ptftc.a_m.transpose() * c.p() + c.p() * s.ptftc.a_m + Mat6::Identity()).norm() < 1e-8);
  Eigen::SelfAdjointEigenSolver<Mat6> es(c.p());
  CHECK(es.eigenvalues().minCoeff() > 0.0);
}

TEST_CASE("an A_m that is not of the form 𝒜 − ℬK, or not Hurwitz, is refused") {
  sim::Scenario s = step_scenario();
  SECTION("row 1 altered") {
    s.ptftc.a_m(0, 0) = 1.0;
    CHECK_THROWS_AS(controller::PtftcController(s.ptftc, s.robot, s.channels.u_max_nm), ConfigError);
  }
  SECTION("section 4.5's K_I = 12 with eq. (86): unstable") {
    s.ptftc.k_i = 12.0;
    s.ptftc.a_m(4, 0) = s.ptftc.a_m(5, 1) = 12.0;
    s.ptftc.a_r(4, 0) = s.ptftc.a_r(5, 1) = 12.0;
    try {
      controller::PtftcController c(s.ptftc, s.robot, s.channels.u_max_nm);
      FAIL("non-Hurwitz A_m accepted");
    } catch (const ConfigError& e) {
      CHECK(e.key() == "controller.ptftc.a_m");
    }
  }
}

TEST_CASE("controllers saturate their output per joint (35) and report it") {
  const sim::Scenario s = step_scenario();
  const Vec2 u_max = s.channels.u_max_nm;
  controller::PtftcController ptftc(s.ptftc, s.robot, u_max);
  controller::SmcController smc(s.smc, s.robot, u_max);
  controller::PidController pid(s.pid, s.robot, u_max);
  for (controller::Controller* c : std::initializer_list<controller::Controller*>{&ptftc, &smc, &pid}) {
    c->reset(0.0, Vec2::Zero());
    controller::ControlInput in;
    in.r_rad = Vec2(M_PI, -M_PI);  // a huge error on both joints, opposite signs
    const auto& out = c->step(in, s.sim.dt_s);
    CHECK(out.u_s_nm.cwiseAbs().maxCoeff() <= u_max.maxCoeff());
    for (int i = 0; i < 2; ++i) {
      const bool clipped = std::abs(out.u_nm(i)) > u_max(i);
      CHECK(out.saturated[static_cast<std::size_t>(i)] == clipped);
      if (clipped) CHECK(std::abs(out.u_s_nm(i)) == Approx(u_max(i)));
    }
    CHECK(out.u_s_nm(0) > 0.0);  // pushes toward +π on joint 1
  }
}

TEST_CASE("an observer and a controller step allocate no heap memory") {
  if (!ptsurg::support::alloc_counting_available()) {
    WARN("allocation counting is disabled under AddressSanitizer");
    return;
  }
  const sim::Scenario s = step_scenario();
  observer::PtObserver obs(s.observer, s.robot);
  controller::PtftcController ctrl(s.ptftc, s.robot, s.channels.u_max_nm);
  const double dt = s.sim.dt_s;
  const Vec2 y0(0.4, 0.4);
  obs.reset(0.0, y0, (Vec4() << y0, Vec2::Zero()).finished());
  ctrl.reset(0.0, y0);
  Vec2 u_s = Vec2::Zero();
  auto step = [&](long k) {
    const double t = static_cast<double>(k) * dt;
    const Vec2 y = y0 + 0.01 * Vec2(std::sin(3.0 * t), std::cos(2.0 * t));
    const auto& o = obs.step({t, y, u_s}, dt);
    controller::ControlInput in;
    in.t_s = t;
    in.r_rad = Vec2(0.5, 0.5);
    in.y_rad = y;
    in.xi_hat = o.xi_hat;
    in.fs_hat = o.fs_hat;
    in.fa_hat = o.fa_hat;
    in.e_y = o.e_y;
    u_s = ctrl.step(in, dt).u_s_nm;
  };
  for (long k = 1; k <= 2000; ++k) step(k);  // past the T_p = 1 s windows
  ptsurg::support::AllocScope scope;
  for (long k = 2001; k <= 3000; ++k) step(k);
  CHECK(scope.stop().total() == 0);
  CHECK(u_s.allFinite());
}

namespace {

controller::FaultPredictorConfig predictor_config(double horizon_s) {
  controller::FaultPredictorConfig c;  // the defaults are fault-resilience.yaml's values
  c.enabled = true;
  c.horizon_s = horizon_s;
  return c;
}

// f(t) = 0 before t0, bias + A cos(ω t + φ) from t0 on: a fault onset like eq. (87).
double fault_signal(double t, double t0, double bias, double amp, double w, double phase) {
  return t < t0 ? 0.0 : bias + amp * std::cos(w * t + phase);
}

}  // namespace

TEST_CASE("fault predictor: disabled, it returns f_a_hat unchanged") {
  controller::FaultPredictorConfig c = predictor_config(0.2);
  c.enabled = false;
  controller::FaultPredictor p(c);
  for (int k = 0; k < 100; ++k) {
    const Vec2 x(std::sin(0.1 * k), 0.3);
    CHECK(p.step(x, 1e-3) == x);
  }
}

TEST_CASE("fault predictor: after a bias + sinusoid onset it locks to the frequency and predicts h ahead") {
  // Exact future: f(t + h). From ω = 3 rad/s (eq. 87) up, 10 s after the onset ω̂ is
  // within 1 % and the prediction within 3 % of the oscillating amplitude (the band-
  // limited derivative and Euler integration at dt = 1 ms err by far less). Below, the
  // FLL locks more slowly (docs/parameters.md); the prediction must then still be no
  // worse than none, i.e. than holding f(t) over h.
  const double dt = 1e-3, h = 0.2, t0 = 1.0, bias = M_PI / 15.0, amp = M_PI / 30.0;
  for (const double w : {1.0, 3.0, 6.0, 10.0}) {  // the FLL starts at ω0 = 2 rad/s
    INFO("ω = " << w << " rad/s");
    controller::FaultPredictor p(predictor_config(h));
    double worst_pred = 0.0, worst_hold = 0.0;
    for (long k = 0; k <= 20000; ++k) {
      const double t = static_cast<double>(k) * dt;
      const double x = fault_signal(t, t0, bias, amp, w, 0.3);
      const Vec2 pred = p.step(Vec2(x, -x), dt);
      if (t >= t0 + 10.0) {
        const double future = fault_signal(t + h, t0, bias, amp, w, 0.3);
        worst_pred = std::max(worst_pred, std::abs(pred(0) - future));
        worst_hold = std::max(worst_hold, std::abs(x - future));
        CHECK(pred(1) == Approx(-pred(0)).margin(1e-12));  // joints are independent and identical
      }
    }
    CHECK(worst_pred < worst_hold);
    if (w >= 3.0) {
      CHECK(p.omega_hat_rad_s()(0) == Approx(w).epsilon(0.01));
      CHECK(worst_pred < 0.03 * amp);
    }
  }
}

TEST_CASE("fault predictor: a constant fault passes through and nothing is predicted of a step") {
  const double dt = 1e-3;
  controller::FaultPredictor p(predictor_config(0.35));
  Vec2 pred = Vec2::Zero();
  for (long k = 0; k <= 16000; ++k) pred = p.step(Vec2(k * dt < 1.0 ? 0.0 : 0.2, 0.0), dt);
  // The step's derivative is an impulse; the SOGI rings after it and decays at
  // k·ω̂/2 ≥ 1.4·0.5/2 = 0.35 s⁻¹ (ω̂ ≥ omega_min): 15 s later by e^{−5.25} ≈ 0.5 %,
  // so the prediction is the step's value within 1 %. Joint 2 (zero input) stays zero.
  CHECK(pred(0) == Approx(0.2).margin(2e-3));
  CHECK(pred(1) == 0.0);
}

TEST_CASE("fault predictor: validate names the offending key") {
  controller::FaultPredictorConfig c = predictor_config(0.2);
  c.omega0_rad_s = 50.0;  // above omega_max_rad_s
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("controller.ptftc.fa_predictor.omega0_rad_s"));
  c = predictor_config(-0.1);
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("horizon_s"));
}
