// The composite DNN does measurable work (issue 9): on the model-error scenario (mass ×1.3,
// stiffness ×0.8, repeated steps between two postures) online learning of the posture map
// against the same controller with learning off (Γ = 0), and the same loop over the corners
// of the parametric-uncertainty box. See docs/control-design.md §2.5.

#include "config/scenario_loader.hpp"
#include "core/sim/simulator.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace ptsurg::core;

namespace {

sim::Scenario scenario(const std::string& name) {
  return ptsurg::config::load_scenario(std::string(PTSURG_SOURCE_DIR) + "/deploy/scenarios/" + name, {});
}

struct StepStats {
  double settle_s = 0.0;   ///< last time max_j |θ_j − r_j| left the band, from the step
  double ise = 0.0;        ///< ∫‖θ − r‖² over the step's interval (true error)
  double after_transient = 0.0;  ///< max_j |θ_j − r_j| from t_step + transient_s to the next step
};

std::vector<StepStats> per_step(const sim::Scenario& s, const sim::Trace& tr) {
  const std::size_t ct = tr.column("t_s"), cr = tr.column("r_1"), c1 = tr.column("e_1"), c2 = tr.column("e_2");
  const double dt = s.sim.dt_s, band = s.metrics.recovery_band_rad;
  (void)cr;
  std::vector<std::size_t> starts{0};  // the reference events (a shaped move starts there)
  for (double te : s.reference.event_times()) {
    const auto row = static_cast<std::size_t>(std::lround(te / dt));
    if (row < tr.rows()) starts.push_back(row);  // events after the run's end are not in the trace
  }
  starts.push_back(tr.rows());
  std::vector<StepStats> out;
  for (std::size_t i = 0; i + 1 < starts.size(); ++i) {
    StepStats st;
    const std::size_t a = starts[i], b = starts[i + 1];
    for (std::size_t r = a; r < b; ++r) {
      const double e1 = tr.at(r, c1), e2 = tr.at(r, c2);
      const double e = std::max(std::abs(e1), std::abs(e2));
      if (e > band) st.settle_s = tr.at(r, ct) - tr.at(a, ct) + dt;
      st.ise += (e1 * e1 + e2 * e2) * dt;
      if (tr.at(r, ct) >= tr.at(a, ct) + s.metrics.transient_s) st.after_transient = std::max(st.after_transient, e);
    }
    out.push_back(st);
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Summary {
  double settle = 0.0, ise = 0.0, worst_after = 0.0, out_norm_end = 0.0, weight_norm_end = 0.0;
};

// Over the steps from `from` on (after the first steps, where the map is being learnt).
Summary summarise(const sim::Scenario& s, const sim::Trace& tr, std::size_t from) {
  const auto steps = per_step(s, tr);
  REQUIRE(steps.size() > from + 2);
  std::vector<double> settle, ise;
  Summary sm;
  for (std::size_t i = from; i < steps.size(); ++i) {
    settle.push_back(steps[i].settle_s);
    ise.push_back(steps[i].ise);
    sm.worst_after = std::max(sm.worst_after, steps[i].after_transient);
  }
  sm.settle = median(settle);
  sm.ise = median(ise);
  sm.out_norm_end = tr.at(tr.rows() - 1, tr.column("dnn_out_norm"));
  sm.weight_norm_end = tr.at(tr.rows() - 1, tr.column("dnn_weight_norm"));
  return sm;
}

}  // namespace

TEST_CASE("model-error: online learning beats the same controller with learning off") {
  sim::Scenario on = scenario("model-error.yaml");
  REQUIRE(on.uncertainty.mass_scale == 1.3);
  REQUIRE(on.uncertainty.stiffness_scale == 0.8);
  REQUIRE(on.ptftc.dnn.gamma > 0.0);
  sim::Scenario off = on;
  off.ptftc.dnn.gamma = 0.0;  // the ablation: the network stays at its initial φ̂ ≡ 0
  const auto r_on = sim::simulate(on), r_off = sim::simulate(off);
  const Summary a = summarise(on, r_on.trace, 20), b = summarise(off, r_off.trace, 20);
  INFO("learning on: median settling " << a.settle << " s, median ISE/step " << a.ise
                                       << ", |phi| at the end " << a.out_norm_end << " N m");
  INFO("learning off: median settling " << b.settle << " s, median ISE/step " << b.ise);
  // The margin stated in docs/control-design.md §2.5: at least 2x on both.
  CHECK(a.settle < 0.5 * b.settle);
  CHECK(a.ise < 0.5 * b.ise);
  // The weights converge to a non-zero map (the output layer started at zero) and the
  // network's output carries a force of the size of the model error.
  CHECK(a.out_norm_end > 0.5);
  CHECK(b.out_norm_end == 0.0);
  const auto& tr = r_on.trace;
  const std::size_t cw = tr.column("dnn_weight_norm");
  const double w_end = tr.at(tr.rows() - 1, cw), w_mid = tr.at(tr.rows() / 2, cw);
  CHECK(std::abs(w_end - w_mid) < 0.1 * w_end);  // settled, not drifting
}

TEST_CASE("feasibility: a T_p shorter than the delay bound or the actuator's reach is named at load") {
  // fault-resilience's input delay reaches 0.35 s: a controller T_p of 0.2 s cannot be met.
  sim::Scenario fr = scenario("fault-resilience.yaml");
  fr.ptftc.timebase.tp_s = 0.2;
  const auto w = fr.feasibility_warnings();
  REQUIRE(!w.empty());
  CHECK(w.front().find("controller.ptftc.timebase.tp_s") != std::string::npos);
  CHECK(w.front().find("delay bound") != std::string::npos);
  // A step the 12 N m limit cannot make in 10 ms.
  sim::Scenario st = scenario("step.yaml");
  st.ptftc.timebase.tp_s = 0.01;
  bool reach = false;
  for (const auto& m : st.feasibility_warnings()) reach |= m.find("actuator limit") != std::string::npos;
  CHECK(reach);
  // The shipped scenarios are feasible as written.
  for (const char* name : {"step.yaml", "sinusoid.yaml", "fault-resilience.yaml", "model-error.yaml"}) {
    INFO(name);
    CHECK(scenario(name).feasibility_warnings().empty());
  }
}

TEST_CASE("an estimate that agrees with the reference while the robot is elsewhere raises an alarm") {
  // A sensor bias present from t = 0: the observer's healthy-sensor prior is false, so θ̂
  // follows y and the loop drives y, not θ, onto r. The estimate cannot see the bias, but the
  // force the robot needs there is not the one the model predicts for θ̂: the observer books
  // the difference in f̂_a, and the supervisor raises actuator_fault ("actuator fault or
  // model mismatch", docs/safety.md). Without the bias the same run raises none.
  sim::Scenario s = scenario("model-error.yaml");
  s.uncertainty.mass_scale = s.uncertainty.stiffness_scale = 1.0;
  s.ptftc.dnn.gamma = 0.0;
  s.sim.duration_s = 10.0;
  sim::Scenario biased = s;
  biased.channels.sensor_fault_rad[0] = {0.0, std::numeric_limits<double>::infinity(), 0.05, 0.0, 0.0, 0.0};
  const auto clean = sim::simulate(s), bad = sim::simulate(biased);
  const auto& tr = bad.trace;
  const std::size_t last = tr.rows() - 1;
  const double est_err = std::abs(tr.at(last, tr.column("theta_hat_1")) - tr.at(last, tr.column("r_1")));
  const double true_err = std::abs(tr.at(last, tr.column("e_1")));
  INFO("|theta_hat - r| = " << est_err << " rad, |theta - r| = " << true_err << " rad");
  REQUIRE(est_err < 0.01);   // the estimate agrees with the reference ...
  REQUIRE(true_err > 0.04);  // ... the robot is 0.05 rad elsewhere
  auto raised_on = [](const sim::SimResult& r, const std::string& channel) {
    for (const auto& a : r.metrics.alarms)
      if (a.code == "actuator_fault" && a.channel == channel) return a.t_s;
    return -1.0;
  };
  const double t_alarm = raised_on(bad, "theta_1");
  CHECK(t_alarm >= 0.0);
  CHECK(t_alarm < 1.0);
  CHECK(raised_on(clean, "theta_1") < 0.0);
  CHECK(raised_on(clean, "theta_2") < 0.0);
}

TEST_CASE("the uncertainty box: every corner settles into the recovery band within 1.3 s of each move") {
  // mass ×[0.7, 1.3], stiffness ×[0.8, 1.2], damping ×[0.5, 2]: the eight corners, on the
  // model-error scenario's loop with the moves a master console sends (min-jerk, 1.5 rad/s,
  // 10 rad/s²) instead of unshaped steps, 20 s (ten moves) each.
  sim::Scenario base = scenario("model-error.yaml");
  base.sim.duration_s = 20.0;
  base.reference.shaping = sim::ReferenceConfig::Shaping::kMinJerk;
  base.reference.max_speed_rad_s = 1.5;
  base.reference.max_accel_rad_s2 = 10.0;
  base.safety.enabled = false;
  // The first moves of a corner are the learning phase (the posture map of another robot):
  // judged from the fifth move on.
  constexpr std::size_t kLearnt = 5;
  for (double m : {0.7, 1.3})
    for (double k : {0.8, 1.2})
      for (double d : {0.5, 2.0}) {
        sim::Scenario s = base;
        s.uncertainty.mass_scale = m;
        s.uncertainty.stiffness_scale = k;
        s.uncertainty.damping_scale = d;
        const auto r = sim::simulate(s);
        const auto steps = per_step(s, r.trace);
        double worst_settle = 0.0, worst_after = 0.0;
        for (std::size_t i = kLearnt; i < steps.size(); ++i) {
          worst_settle = std::max(worst_settle, steps[i].settle_s);
          worst_after = std::max(worst_after, steps[i].after_transient);
        }
        INFO("mass x" << m << ", stiffness x" << k << ", damping x" << d << ": worst settling " << worst_settle
                      << " s, worst |theta - r| after 1 s " << worst_after << " rad");
        // Settled = inside the recovery band from then until the next move (the true error): the
        // moves last 0.98 s; measured 0.59–0.64 s for the soft corners, 1.22–1.24 s for the stiff
        // ones (stiffness x1.2, docs/control-design.md §7).
        CHECK(worst_settle < 1.3);
      }
}
