// The composite-DNN controller's construction-time checks (A_m = 𝒜 − ℬK, Hurwitz,
// the Lyapunov P of (79)), its saturation (35) and the baselines' basic behaviour.

#include "config/scenario_loader.hpp"
#include "core/controller/baseline_controllers.hpp"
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
