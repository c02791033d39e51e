// The safety supervisor in the closed loop (core/sim): on fault-resilience.yaml the
// actuator-fault alarm is raised within the observer's T_p of f_a's onset and the
// sensor-fault alarms within T_p of f_s's onset, on the right joints, and the run's
// metrics report those detection latencies against the scenario's true onsets; the
// fault-free step and sinusoid scenarios raise no control alarm; a sensor fault on
// one joint raises that joint's alarm only. Also: the scenario file's `safety:`
// section maps every member of the safety Config structs and is validated by key.

#include "config/scenario_loader.hpp"
#include "config/scenario_schema.hpp"
#include "core/sim/simulator.hpp"

#include "tests/support/schema_coverage.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

using namespace ptsurg::core;

namespace {

const std::string kDir = std::string(PTSURG_SOURCE_DIR) + "/deploy/scenarios/";

sim::Scenario load(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return ptsurg::config::load_scenario(kDir + name, overrides);
}

/// The scenario with its actuator and sensor faults switched off (delays, saturation,
/// disturbance and model mismatch stay: they are the operating conditions, not faults).
sim::Scenario fault_free(sim::Scenario s) {
  for (auto& p : s.channels.actuator_fault_nm) p = channels::Profile{};
  for (auto& p : s.channels.sensor_fault_rad) p = channels::Profile{};
  return s;
}

const sim::AlarmRecord* first(const sim::Metrics& m, const std::string& code, const std::string& channel,
                              double after_s = -1.0) {
  for (const auto& a : m.alarms)
    if (a.code == code && a.channel == channel && a.t_s >= after_s) return &a;
  return nullptr;
}

std::string list(const sim::Metrics& m) {
  std::string s;
  for (const auto& a : m.alarms) s += "\n  " + std::to_string(a.t_s) + " " + a.code + " " + a.channel + ": " + a.message;
  return s.empty() ? " (none)" : s;
}

const sim::FaultRecord& fault(const sim::Metrics& m, const std::string& kind) {
  for (const auto& f : m.faults)
    if (f.kind == kind) return f;
  FAIL("no " << kind << " fault in the metrics");
  throw std::logic_error("unreachable");
}

using ptsurg::testing::check_table_complete;

}  // namespace

TEST_CASE("fault-resilience: actuator and sensor faults are detected within the observer's T_p, on the right joints",
          "[safety][sim]") {
  const sim::Scenario s = load("fault-resilience.yaml");
  const double tp = s.observer.timebase.tp_s;
  REQUIRE(tp == 0.2);
  const double fa_onset = s.channels.actuator_fault_nm[0].onset_s;  // 20 s
  const double fs_onset = s.channels.sensor_fault_rad[0].onset_s;   // 35 s
  const sim::Metrics m = sim::simulate(s).metrics;
  INFO("alarms:" << list(m));

  for (const std::string joint : {"theta_1", "theta_2"}) {
    INFO(joint);
    CHECK(first(m, "actuator_fault", joint) != nullptr);
    const auto* a = first(m, "actuator_fault", joint, fa_onset);
    REQUIRE(a != nullptr);
    CHECK(a->t_s - fa_onset <= tp);
    CHECK(a->priority == "medium");
    CHECK(a->kind == "control");
    CHECK(first(m, "actuator_fault", joint)->t_s >= fa_onset);  // nothing before the fault
    const auto* f = first(m, "sensor_fault", joint);
    REQUIRE(f != nullptr);
    CHECK(f->t_s >= fs_onset);                                  // nothing before the fault
    CHECK(f->t_s - fs_onset <= tp);
    CHECK(f->priority == "high");
    CHECK(f->message.find("Sensor fault on segment " + joint.substr(6) + " bending angle") == 0);
  }
  // The metrics measure the latency against the scenario's true onsets.
  const auto& fa = fault(m, "actuator");
  CHECK(fa.onset_s == fa_onset);
  CHECK(fa.detection_latency_s <= tp);
  CHECK(fa.detection_latency_s ==
        std::max(first(m, "actuator_fault", "theta_1", fa_onset)->t_s, first(m, "actuator_fault", "theta_2", fa_onset)->t_s) -
            fa_onset);
  const auto& fs = fault(m, "sensor");
  CHECK(fs.onset_s == fs_onset);
  CHECK(fs.detection_latency_s <= tp);
  // τ(t) of eq. (88) stays inside the delay model's bound: no delay alarm, latency NaN.
  CHECK(std::isnan(fault(m, "input_delay").detection_latency_s));
}

TEST_CASE("fault-resilience: a sensor fault on joint 2 alone is isolated to joint 2, not booked as an actuator fault",
          "[safety][sim]") {
  sim::Scenario s = load("fault-resilience.yaml");
  for (auto& p : s.channels.actuator_fault_nm) p = channels::Profile{};
  s.channels.sensor_fault_rad[0] = channels::Profile{};
  const sim::Metrics m = sim::simulate(s).metrics;
  INFO("alarms:" << list(m));
  const auto* f = first(m, "sensor_fault", "theta_2");
  REQUIRE(f != nullptr);
  CHECK(f->t_s - 35.0 <= s.observer.timebase.tp_s);
  CHECK(first(m, "sensor_fault", "theta_1") == nullptr);
  CHECK(first(m, "actuator_fault", "theta_1") == nullptr);
  CHECK(first(m, "actuator_fault", "theta_2") == nullptr);
}

TEST_CASE("step and sinusoid without faults raise no control alarm", "[safety][sim]") {
  for (const std::string name : {"step.yaml", "sinusoid.yaml"}) {
    INFO(name);
    const sim::Metrics m = sim::simulate(fault_free(load(name))).metrics;
    INFO("alarms:" << list(m));
    std::size_t control = 0;
    for (const auto& a : m.alarms) control += a.kind == "control" ? 1 : 0;
    CHECK(control == 0);
    CHECK(m.faults.empty());
  }
}

TEST_CASE("step with its faults: both are detected and the latencies are in the metrics", "[safety][sim]") {
  // Not a requirement (step.yaml's observer is tuned for the paper's T_p = 1 s and a
  // slow f_a channel): the figures are those of docs/safety.md.
  const sim::Scenario s = load("step.yaml");
  const sim::Metrics m = sim::simulate(s).metrics;
  INFO("alarms:" << list(m));
  const auto& fa = fault(m, "actuator");
  const auto& fs = fault(m, "sensor");
  CHECK(fa.detection_latency_s < s.observer.timebase.tp_s);
  CHECK(fs.detection_latency_s < s.observer.timebase.tp_s);
}

TEST_CASE("safety.enabled = false runs no supervisor, baselines have none", "[safety][sim]") {
  const sim::Metrics off = sim::simulate(load("fault-resilience.yaml", {"safety.enabled=false"})).metrics;
  CHECK(off.alarms.empty());
  CHECK(std::isnan(fault(off, "actuator").detection_latency_s));
  sim::Scenario smc = load("step.yaml", {"sim.duration_s=2"});
  smc.controller = controller::ControllerKind::kSmc;
  CHECK(sim::simulate(smc).metrics.alarms.empty());
}

TEST_CASE("the safety: section maps every member and is validated by key", "[safety][config]") {
  using namespace ptsurg::core::safety;
  check_table_complete<SafetyConfig>("SafetyConfig");
  check_table_complete<AlarmModelConfig>("AlarmModelConfig");
  check_table_complete<SensorFaultConfig>("SensorFaultConfig");
  check_table_complete<ActuatorFaultConfig>("ActuatorFaultConfig");
  check_table_complete<PtDeadlineConfig>("PtDeadlineConfig");
  check_table_complete<DelayBoundConfig>("DelayBoundConfig");
  check_table_complete<ServiceConfig>("ServiceConfig");
  check_table_complete<SaturationConfig>("SaturationConfig");
  check_table_complete<InvalidDataConfig>("InvalidDataConfig");

  CHECK(load("step.yaml", {"safety.sensor_fault.threshold_rad=0.05"}).safety.sensor_fault.threshold_rad == 0.05);
  try {
    load("step.yaml", {"safety.sensor_fault.clear_rad=0.2"});
    FAIL("accepted clear_rad above threshold_rad");
  } catch (const ptsurg::config::ScenarioError& e) {
    CHECK(e.key() == "safety.sensor_fault.clear_rad");
    CHECK(std::string(e.what()).find("--set safety.sensor_fault.clear_rad=0.2") != std::string::npos);
  }
  try {
    load("step.yaml", {"safety.delay.repeat_count=0"});
    FAIL("accepted repeat_count = 0");
  } catch (const ptsurg::config::ScenarioError& e) {
    CHECK(e.key() == "safety.delay.repeat_count");
  }
}
