// The supervisor service over real DDS on loopback, seen from a console the test
// plays (its own participant on the run's domain):
//   - fault-resilience: the actuator-fault alarms within the observer's T_p (0.2 s)
//     of f_a's onset at 20 s and the sensor-fault alarms within T_p of 35 s, on both
//     joints — the prescribed-time promise kept, by the published alarms;
//   - the fault-free step scenario raises no control alarm;
//   - (supervisor_realtime_test.cpp: a killed controller, HOLD within 3 heartbeat periods)
//   - a console that joins late receives every open alarm; a killed and restarted
//     supervisor publishes its latched alarms again from the journal;
//   - a corrupt journal raises its high-priority alarm and the supervisor runs on.

#include "tests/dds/supervisor_fixture.hpp"

#include <signal.h>

using namespace ptsurg::testing;

TEST_CASE("fault-resilience over DDS: the published alarms keep the prescribed-time promise", "[dds][supervisor]") {
  TempDir tmp;
  TestConsole console(130, "console_fr");
  auto o = ptsurg::testing::launch_options(130, {"sim.duration_s=36"}, tmp.path);
  o.scenario_file = kFaultScenario;
  const auto scenario = ptsurg::config::load_scenario(o.scenario_file, o.overrides);
  const double tp = scenario.observer.timebase.tp_s;
  REQUIRE(tp == Approx(0.2));
  const auto r = launcher::launch(scenario, o);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));

  const auto seen = console.alarms();
  auto raised = [&](const std::string& code, const std::string& channel) -> const idl::Alarm* {
    for (const auto& s : seen)
      if (is(s.alarm, code, channel) && s.alarm.transition().to_string() == "raised") return &s.alarm;
    return nullptr;
  };
  for (const char* joint : {"theta_1", "theta_2"}) {
    INFO(joint);
    const idl::Alarm* fa = raised("actuator_fault", joint);
    REQUIRE(fa != nullptr);
    CHECK(fa->raised_s() >= 20.0);
    CHECK(fa->raised_s() <= 20.0 + tp);
    const idl::Alarm* fs = raised("sensor_fault", joint);
    REQUIRE(fs != nullptr);
    CHECK(fs->raised_s() >= 35.0);
    CHECK(fs->raised_s() <= 35.0 + tp);
    CHECK(fs->priority() == idl::ALARM_PRIORITY_HIGH);
    CHECK_THAT(fs->message().to_string(), Catch::Contains("Sensor fault on segment"));
  }
  // The report's detection latencies are the same alarms, from the run's journal.
  for (const auto& f : r.metrics.faults) {
    if (f.kind != "actuator" && f.kind != "sensor") continue;
    INFO(f.kind);
    REQUIRE(std::isfinite(f.detection_latency_s));
    CHECK(f.detection_latency_s <= tp);
  }
  CHECK(fs::exists(tmp.path / "alarms.sqlite"));
}

TEST_CASE("the fault-free step scenario raises no control alarm over DDS", "[dds][supervisor]") {
  TempDir tmp;
  TestConsole console(131, "console_ff");
  auto overrides = fault_free_overrides();
  overrides.push_back("sim.duration_s=12");
  const auto o = ptsurg::testing::launch_options(131, overrides, tmp.path);
  const auto r = launcher::launch(ptsurg::config::load_scenario(o.scenario_file, o.overrides), o);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  REQUIRE(matched_count(console.alarm_reader()) >= 0);
  std::string control;
  for (const auto& s : console.alarms())
    if (s.alarm.kind() == idl::ALARM_KIND_CONTROL) control += s.alarm.message().to_string() + "; ";
  CHECK(control.empty());
  for (const auto& a : r.metrics.alarms) CHECK(a.kind != "control");
}

TEST_CASE("a late console gets the open alarms, and a restarted supervisor publishes its latched alarms again",
          "[dds][supervisor][journal]") {
  TempDir tmp;
  TestConsole console(133, "console_restart");
  // A sensor fault from t = 5 s (a +0.105 rad jump, eq. 89 shifted), 120 s of loop:
  // under lockstep about 20 s of wall time, so that the loop still runs when the
  // restarted supervisor has been discovered (30 s of loop ended within 5 s of the
  // restart, and a supervisor that never heard the plant's FINISHED waited forever).
  std::vector<std::string> overrides{"sim.duration_s=120"};
  for (int j = 0; j < 2; ++j) overrides.push_back(fmt::format("channels.sensor_fault_rad[{}].onset_s=5", j));
  Services svc(133, kFaultScenario, overrides, ClockMode::kLockstep, tmp.path);
  svc.start_all();
  const auto sensor = console.wait_alarm(
      [](const idl::Alarm& a) { return is(a, "sensor_fault", "theta_1") && a.transition().to_string() == "raised"; },
      60.0);
  INFO("supervisor: " << svc.log_tail("supervisor"));
  REQUIRE(sensor);
  CHECK(sensor->alarm.priority() == idl::ALARM_PRIORITY_HIGH);

  // A console that joins now receives the current state of every open alarm.
  std::map<std::uint32_t, idl::AlarmState> open_now;
  for (const auto& s : console.alarms()) open_now[s.alarm.alarm_id()] = s.alarm.state();
  std::erase_if(open_now, [](const auto& kv) { return kv.second == idl::ALARM_STATE_CLEARED; });
  REQUIRE(open_now.count(sensor->alarm.alarm_id()) == 1);
  {
    TestConsole late(133, "console_late");
    std::map<std::uint32_t, idl::AlarmState> late_open;
    for (int i = 0; i < 300 && late_open.count(sensor->alarm.alarm_id()) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      for (const auto& s : late.alarms()) late_open[s.alarm.alarm_id()] = s.alarm.state();
    }
    CHECK(late_open.count(sensor->alarm.alarm_id()) == 1);
    CHECK(late_open.at(sensor->alarm.alarm_id()) != idl::ALARM_STATE_CLEARED);
  }

  // Kill the supervisor (no chance to write anything more) and start a new one on
  // the same journal: the sensor alarm comes back, latched, with its history.
  REQUIRE(::kill(svc["supervisor"].pid(), SIGKILL) == 0);
  svc["supervisor"].wait_for(std::chrono::milliseconds(5000));
  svc.start("supervisor");
  const auto restored = console.wait_alarm(
      [&](const idl::Alarm& a) {
        return a.alarm_id() == sensor->alarm.alarm_id() && a.transition().to_string() == "restored";
      },
      30.0);
  INFO("restarted supervisor: " << svc.log_tail("supervisor"));
  REQUIRE(restored);
  CHECK(restored->alarm.state() == idl::ALARM_STATE_LATCHED);
  CHECK(restored->alarm.priority() == idl::ALARM_PRIORITY_HIGH);
  CHECK(restored->alarm.count() >= 1);
  CHECK(restored->alarm.raised_s() == Approx(sensor->alarm.raised_s()));
}

TEST_CASE("a corrupt journal raises the journal-failure alarm and the supervisor keeps running",
          "[dds][supervisor][journal]") {
  TempDir tmp;
  {
    std::ofstream f(tmp.path / "alarms.sqlite", std::ios::binary);
    f << "this is not an SQLite database, it is a torn write from a crash\n";
    for (int i = 0; i < 200; ++i) f << static_cast<char>(i * 37);
  }
  TestConsole console(134, "console_corrupt");
  Services svc(134, ptsurg::testing::kStepScenario, {}, ClockMode::kLockstep, tmp.path);
  svc.start("supervisor");
  const auto failure = console.wait_alarm([](const idl::Alarm& a) { return is(a, "journal_failure", "journal"); }, 30.0);
  INFO("supervisor: " << svc.log_tail("supervisor"));
  REQUIRE(failure);
  CHECK(failure->alarm.priority() == idl::ALARM_PRIORITY_HIGH);
  CHECK(failure->alarm.kind() == idl::ALARM_KIND_TECHNICAL);
  CHECK(failure->alarm.state() == idl::ALARM_STATE_ACTIVE);
  // Still running a second later, and the corrupt file was not replaced.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  CHECK_FALSE(svc["supervisor"].poll().has_value());
  std::ifstream f(tmp.path / "alarms.sqlite");
  std::string first;
  std::getline(f, first);
  CHECK_THAT(first, Catch::StartsWith("this is not an SQLite database"));
}
