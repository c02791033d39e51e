// `ptsurg sim` runs holds: the commands lost by sim.command_loss_s hold the plant
// on the command deadline at once (the step's fallback, then the hold law), the
// lost commands are the ActuatorCommand deadline misses that raise
// delay_bound_repeated, and the supervisor's HOLD (safety interlock) reaches the
// plant at the next step; trace columns plant_mode / command_held and
// Metrics::holds show it. Without a supervisor the deadline hold stays to the end.
// A run without losses never holds. A bad command_loss_s names its key.

#include "config/scenario_loader.hpp"
#include "core/sim/simulator.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

using namespace ptsurg::core;

namespace {

const std::string kStep = std::string(PTSURG_SOURCE_DIR) + "/deploy/scenarios/step.yaml";

sim::SimResult run(std::vector<std::string> overrides) {
  overrides.push_back("sim.duration_s=10.5");
  return sim::simulate(ptsurg::config::load_scenario(kStep, overrides));
}

double at(const sim::Trace& tr, const std::string& col, double t_s) {
  const auto r = static_cast<std::size_t>(std::llround(t_s / 1e-3));
  REQUIRE(std::abs(tr.at(r, tr.column("t_s")) - t_s) < 1e-9);
  return tr.at(r, tr.column(col));
}

}  // namespace

TEST_CASE("sim hold: lost commands hold the plant on the deadline, then the supervisor's HOLD takes over",
          "[loop][sim]") {
  const sim::SimResult r = run({"sim.command_loss_s=[10,10.01]"});
  const sim::Trace& tr = r.trace;
  CHECK(at(tr, "plant_mode", 9.999) == 0.0);
  CHECK(at(tr, "command_held", 9.999) == 0.0);
  CHECK(at(tr, "command_held", 10.0) == 1.0);    // the first lost command: the fallback
  CHECK(at(tr, "plant_mode", 10.001) == 2.0);    // hold_command_deadline, as measured at the next step
  CHECK(at(tr, "plant_mode", 10.4) == 1.0);      // hold_supervisor: only a RESUME lifts it
  CHECK(at(tr, "command_held", 10.4) == 1.0);    // commands arrive again (t >= 10.01) but are ignored

  REQUIRE(r.metrics.holds.size() == 2);
  CHECK(r.metrics.holds[0].mode == "hold_command_deadline");
  CHECK(r.metrics.holds[0].t_s == Approx(10.001));
  CHECK(r.metrics.holds[1].mode == "hold_supervisor");
  CHECK(r.metrics.holds[1].t_s == r.metrics.holds[0].end_s);
  CHECK(std::isnan(r.metrics.holds[1].end_s));  // held to the end

  const sim::AlarmRecord* repeated = nullptr;
  for (const auto& a : r.metrics.alarms)
    if (a.code == "delay_bound_repeated" && a.channel == "ActuatorCommand") repeated = &a;
  REQUIRE(repeated != nullptr);
  CHECK(repeated->t_s >= 10.0);
  CHECK(r.metrics.holds[1].t_s == Approx(repeated->t_s + 1e-3));  // the HOLD at the next step

}

TEST_CASE("sim hold: without a supervisor the deadline hold lasts to the end, and no loss means no hold", "[loop][sim]") {
  const sim::SimResult r = run({"sim.command_loss_s=[10,10.01]", "safety.enabled=false"});
  REQUIRE(r.metrics.holds.size() == 1);
  CHECK(r.metrics.holds[0].mode == "hold_command_deadline");
  CHECK(std::isnan(r.metrics.holds[0].end_s));
  CHECK(at(r.trace, "plant_mode", 10.4) == 2.0);

  const sim::SimResult clean = run({});
  CHECK(clean.metrics.holds.empty());
  for (double t : {0.0, 5.0, 10.4}) {
    CHECK(at(clean.trace, "plant_mode", t) == 0.0);
    CHECK(at(clean.trace, "command_held", t) == 0.0);
  }
}

TEST_CASE("sim hold: a bad sim.command_loss_s names its key", "[loop][sim]") {
  CHECK_THROWS_WITH(run({"sim.command_loss_s=[2,1]"}), Catch::Contains("sim.command_loss_s"));
  CHECK_THROWS_WITH(run({"sim.command_loss_s=[-1,1]"}), Catch::Contains("sim.command_loss_s"));
}
