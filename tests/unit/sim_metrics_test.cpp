// Metrics of the output contract against traces whose answer is known in closed form.

#include "core/sim/metrics.hpp"
#include "core/sim/simulator.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace ptsurg::core;

namespace {

// A trace with the simulator's columns where θ − r = Δ·e^{−(t − t_e)/T} after each
// step event t_e, everything else zero except r and u_s.
sim::Trace synthetic(const sim::Scenario& s, double tau_s, double u_s) {
  sim::Trace tr(sim::trace_columns());
  const long n = std::lround(s.sim.duration_s / s.sim.dt_s);
  std::vector<double> row(tr.cols(), 0.0);
  const auto c = [&](const char* name) { return tr.column(name); };
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * s.sim.dt_s;
    std::fill(row.begin(), row.end(), 0.0);
    const Vec2 r = s.reference.value(t);
    double e = 0.0;
    for (double te : s.reference.event_times())
      if (t >= te) {
        const double jump = s.reference.value(te)(0) - s.reference.value(te - 1e-9)(0);
        e = -jump * std::exp(-(t - te) / tau_s);
      }
    row[c("t_s")] = t;
    for (int j = 0; j < 2; ++j) {
      const std::string sfx = "_" + std::to_string(j + 1);
      row[c(("r" + sfx).c_str())] = r(j);
      row[c(("theta" + sfx).c_str())] = r(j) + e;
      row[c(("theta_hat" + sfx).c_str())] = r(j) + e;
      row[c(("e" + sfx).c_str())] = e;
      row[c(("u_s" + sfx).c_str())] = u_s;
    }
    tr.append(row.begin(), row.end());
  }
  return tr;
}

}  // namespace

TEST_CASE("settling time of an exponential error equals T ln(|Δ| / band)") {
  sim::Scenario s;
  s.sim.duration_s = 12.0;
  s.reference.steps = {{0.0, Vec2(0.1, 0.1)}, {4.0, Vec2(1.1, 1.1)}, {8.0, Vec2(0.6, 0.6)}};
  s.channels = {};
  const double tau = 0.1;
  const sim::Metrics m = sim::compute_metrics(s, synthetic(s, tau, 2.0));
  REQUIRE(m.settling_per_event.size() == 2);
  const double jumps[2] = {1.0, 0.5};
  for (int i = 0; i < 2; ++i) {
    const double band = std::max(s.metrics.settling_fraction * jumps[i], s.metrics.settling_floor_rad);
    const double expected = tau * std::log(jumps[i] / band);
    CHECK(m.settling_per_event[static_cast<std::size_t>(i)].settled);
    CHECK(m.settling_per_event[static_cast<std::size_t>(i)].overshoot_rad == 0.0);  // monotone approach
    CHECK(m.settling_per_event[static_cast<std::size_t>(i)].settling_time_s ==
          Approx(expected).margin(2.0 * s.sim.dt_s));
  }
  CHECK(m.settling_max_s == Approx(std::max(m.settling_per_event[0].settling_time_s,
                                            m.settling_per_event[1].settling_time_s)));
  // ∫u_s² dt over two joints at constant u_s = 2.
  CHECK(m.integral_u2 == Approx(2.0 * 4.0 * s.sim.duration_s).epsilon(1e-9));
  CHECK(m.effort_rms(0) == Approx(2.0));
}

TEST_CASE("an error that never enters the band is reported as not settled") {
  sim::Scenario s;
  s.sim.duration_s = 6.0;
  s.reference.steps = {{0.0, Vec2(0.0, 0.0)}, {2.0, Vec2(1.0, 1.0)}};
  s.channels = {};
  const sim::Metrics m = sim::compute_metrics(s, synthetic(s, 1e6, 0.0));  // no decay
  REQUIRE(m.settling_per_event.size() == 1);
  CHECK_FALSE(m.settling_per_event[0].settled);
  CHECK(m.settling_per_event[0].settling_time_s == Approx(4.0));
}
