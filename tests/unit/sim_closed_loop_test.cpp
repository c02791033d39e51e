// Closed loop on the scenario files: the proposed controller against the SMC and PID
// baselines on identical conditions (faults, delays, saturation, disturbance acting).

#include "config/scenario_loader.hpp"
#include "core/sim/simulator.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <map>

using namespace ptsurg::core;

namespace {

sim::Scenario load(const std::string& name, controller::ControllerKind kind) {
  sim::Scenario s =
      ptsurg::config::load_scenario(std::string(PTSURG_SOURCE_DIR) + "/deploy/scenarios/" + name, {});
  s.controller = kind;
  return s;
}

// Runs are deterministic; share them between test cases.
const sim::SimResult& run(const std::string& name, controller::ControllerKind kind) {
  static std::map<std::pair<std::string, int>, sim::SimResult> cache;
  const auto key = std::make_pair(name, static_cast<int>(kind));
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, sim::simulate(load(name, kind))).first;
  return it->second;
}

const sim::EventSettling& event_at(const sim::Metrics& m, double t_s) {
  for (const auto& e : m.settling_per_event)
    if (std::abs(e.t_s - t_s) < 1e-9) return e;
  FAIL("no reference step at t = " << t_s);
  throw std::logic_error("unreachable");
}

}  // namespace

TEST_CASE("step: the proposed controller settles within 0.5 s of the steps at 10 s and 20 s") {
  const sim::Metrics& m = run("step.yaml", controller::ControllerKind::kPtftc).metrics;
  for (double t : {10.0, 20.0}) {
    const auto& e = event_at(m, t);
    INFO("step at " << t << " s settles in " << e.settling_time_s << " s");
    CHECK(e.settled);
    CHECK(e.settling_time_s < 0.5);
  }
}

TEST_CASE("step: fault-free, every controller settles after both steps within 1 s") {
  // Issue 9, finding 3: the settling ratio under faults comes from the sensor fault the
  // observer-less baselines are fed, not from the control law; without the faults all
  // three settle (docs/control-design.md §6 has the figures).
  for (auto kind : {controller::ControllerKind::kPtftc, controller::ControllerKind::kSmc,
                    controller::ControllerKind::kPid}) {
    const sim::SimResult r = sim::simulate(sim::fault_free_variant(load("step.yaml", kind)));
    INFO(r.metrics.controller);
    CHECK_FALSE(r.metrics.diverged);
    for (double t : {10.0, 20.0}) {
      const auto& e = event_at(r.metrics, t);
      INFO("step at " << t << " s settles in " << e.settling_time_s << " s");
      CHECK(e.settled);
      CHECK(e.settling_time_s < 1.0);
    }
  }
}

// (A test that the measurement-fed baselines never settle under step.yaml's sensor fault
// asserted an artefact of untuned gains: tuned for the scenario they settle after the
// 10 s step in < 1 s with the fault on; docs/control-design.md §6.)

TEST_CASE("fault-resilience: the closed loop recovers from the actuator fault at 20 s within 0.3 s") {
  const sim::SimResult& r = run("fault-resilience.yaml", controller::ControllerKind::kPtftc);
  const auto t = r.trace.series("t_s");
  const auto e1 = r.trace.series("e_1"), e2 = r.trace.series("e_2");
  const auto fa = r.trace.series("f_a_1"), fa_hat = r.trace.series("fa_hat_1");
  double max_err = 0.0, sum_fa = 0.0, sum_dfa = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= 20.3 && t[i] < 35.0) {
      max_err = std::max({max_err, std::abs(e1[i]), std::abs(e2[i])});
      sum_fa += fa[i] * fa[i];
      sum_dfa += (fa_hat[i] - fa[i]) * (fa_hat[i] - fa[i]);
    }
  }
  INFO("max |θ − r| on [20.3, 35) s = " << max_err << " rad; f̂_a RMS error / f_a RMS = "
                                         << std::sqrt(sum_dfa / sum_fa));
  // The uncompensated fault would bend each joint by up to f_a/k = 0.314/5.56 = 0.056 rad;
  // its 3 rad/s part alone, cancelled without prediction through τ = 0.35 s, by
  // 2 sin(3·0.35/2)·(π/30)/5.56 = 0.019 rad. Issue 2: back inside the recovery band
  // (0.02 rad) within 0.3 s of the onset, and inside it for good until the next event.
  const double band = load("fault-resilience.yaml", controller::ControllerKind::kPtftc).metrics.recovery_band_rad;
  REQUIRE(band == 0.02);
  const sim::FaultRecord* fa_rec = nullptr;
  for (const auto& f : r.metrics.faults)
    if (f.kind == "actuator") fa_rec = &f;
  REQUIRE(fa_rec != nullptr);
  REQUIRE(fa_rec->onset_s == 20.0);
  INFO("recovery_time_s = " << fa_rec->recovery_time_s);
  CHECK(fa_rec->recovery_time_s <= 0.3);  // NaN (never recovered) fails too
  CHECK(max_err < band);
  // The linearised observer gives f̂_a/f_a = 1.00 ∠ −0.14 rad at 3 rad/s (docs/control-design.md
  // §1.2): an error of 0.14 × the 3 rad/s part (RMS 0.074 of f_a's 0.22 N·m), 4.7 % RMS; 2× margin.
  CHECK(std::sqrt(sum_dfa / sum_fa) < 0.10);
}

TEST_CASE("every scenario: the baselines tuned for it stay in the physical range, faults on and off") {
  // Issue 9, finding 4: gains reused from another scenario went unstable under
  // fault-resilience's delay; each file now carries gains `ptsurg tune` found for it.
  for (const char* name : {"step.yaml", "sinusoid.yaml", "fault-resilience.yaml", "realistic.yaml"})
    for (auto kind : {controller::ControllerKind::kSmc, controller::ControllerKind::kPid}) {
      const sim::Scenario s = load(name, kind);
      for (const sim::Scenario& v : {s, sim::fault_free_variant(s)}) {
        INFO(name << " / " << controller::to_string(kind));
        const sim::Metrics m = sim::simulate(v).metrics;
        INFO(m.diverged_reason);
        CHECK_FALSE(m.diverged);
        CHECK(m.tracking_rms_rad.maxCoeff() < 0.1);
      }
    }
}

TEST_CASE("no value in any trace is non-finite, for every scenario and controller") {
  for (const char* name : {"step.yaml", "sinusoid.yaml", "fault-resilience.yaml"}) {
    for (auto kind : {controller::ControllerKind::kPtftc, controller::ControllerKind::kSmc,
                      controller::ControllerKind::kPid}) {
      const sim::SimResult& r = run(name, kind);
      INFO(name << " / " << controller::to_string(kind));
      REQUIRE(r.trace.rows() == static_cast<std::size_t>(std::lround(r.metrics.duration_s / r.metrics.dt_s)));
      bool finite = true;
      for (std::size_t i = 0; i < r.trace.rows() && finite; ++i)
        for (std::size_t j = 0; j < r.trace.cols(); ++j) finite = finite && std::isfinite(r.trace.at(i, j));
      CHECK(finite);
    }
  }
}

TEST_CASE("sinusoid: the observer estimates the sensor fault within 20 % of its amplitude") {
  // (The proposed controller no longer tracks better than the SMC baseline once the SMC
  // is tuned for this scenario: worst error after the transient 0.029 vs 0.023 rad,
  // docs/control-design.md §6. That claim is not reproduced and is not asserted.)
  const sim::Metrics& p = run("sinusoid.yaml", controller::ControllerKind::kPtftc).metrics;
  CHECK(p.sensor_fault_rms_error.maxCoeff() < 0.2 * M_PI / 30);
}

TEST_CASE("a numerical blow-up stops the run with a diagnostic") {
  // A Y that puts the ξ_fs leak rate (l_fs + 1)/Y at 3.5/dt, beyond RK4's real-axis
  // stability limit of 2.785/dt, makes the observer's step diverge.
  sim::Scenario s = load("fault-resilience.yaml", controller::ControllerKind::kPtftc);
  s.observer.y_gain = (s.observer.l_fs + 1.0) * s.sim.dt_s / 3.5;
  try {
    sim::simulate(s);
    FAIL("an unstable loop ran to the end");
  } catch (const sim::SimulationDiverged& e) {
    CHECK(std::string(e.what()).find("at step") != std::string::npos);
  }
}
