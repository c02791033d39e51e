// A killed controller, realtime at 1 kHz over real DDS: a high-priority "controller
// lost" alarm and the plant in HOLD within 3 heartbeat periods of the kill; RESUME
// is refused while the controller is still lost, even once the alarm is
// acknowledged. Measures wall time: runs alone (SERIAL).

#include "tests/dds/supervisor_fixture.hpp"

#include <signal.h>

using namespace ptsurg::testing;

TEST_CASE("a killed controller: 'controller lost' at high priority and the plant in HOLD within 3 heartbeat periods",
          "[dds][supervisor][realtime]") {
  TempDir tmp;
  TestConsole console(132, "console_kill");
  Services svc(132, ptsurg::testing::kStepScenario, {"sim.duration_s=4"}, ClockMode::kRealtime, tmp.path);
  svc.start_all();
  // Let the loop run 1 s of its 4, then kill the controller.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (console.last_k() < 1000 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  REQUIRE(console.last_k() >= 1000);
  REQUIRE(console.hold_ns() == 0);
  const std::int64_t kill_ns = monotonic_ns();
  REQUIRE(::kill(svc["controller"].pid(), SIGKILL) == 0);

  const auto lost = console.wait_alarm(
      [](const idl::Alarm& a) { return is(a, "service_lost", "controller") && a.state() == idl::ALARM_STATE_ACTIVE; },
      5.0);
  INFO("supervisor: " << svc.log_tail("supervisor"));
  INFO("plant: " << svc.log_tail("plant"));
  REQUIRE(lost);
  CHECK(lost->alarm.priority() == idl::ALARM_PRIORITY_HIGH);
  CHECK_THAT(lost->alarm.message().to_string(), Catch::Contains("Controller lost"));
  const double alarm_after_s = static_cast<double>(lost->at_ns - kill_ns) * 1e-9;
  REQUIRE(console.hold_ns() != 0);
  const double hold_after_s = static_cast<double>(console.hold_ns() - kill_ns) * 1e-9;
  WARN("controller killed: alarm after " << alarm_after_s * 1e3 << " ms, plant in HOLD after " << hold_after_s * 1e3
                                         << " ms");
  CHECK(alarm_after_s <= 3 * kHeartbeatPeriod_s);
  CHECK(hold_after_s <= 3 * kHeartbeatPeriod_s);

  // The supervisor commanded HOLD (for this alarm, or for the deadline misses the
  // silent controller caused first, a few steps earlier).
  bool hold_sent = false;
  for (const auto& [c, at] : console.commands()) hold_sent = hold_sent || (c.action() == idl::SAFETY_ACTION_HOLD && at >= kill_ns);
  CHECK(hold_sent);

  // Acknowledged, but the controller is still lost: RESUME is refused.
  console.request(idl::OPERATOR_REQUEST_ACKNOWLEDGE, lost->alarm.alarm_id());
  const auto acked = console.wait_alarm(
      [&](const idl::Alarm& a) {
        return a.alarm_id() == lost->alarm.alarm_id() && a.state() == idl::ALARM_STATE_ACKNOWLEDGED;
      },
      5.0);
  CHECK(acked);
  console.request(idl::OPERATOR_REQUEST_RESUME, 0);
  std::optional<idl::SafetyCommand> answer;
  for (int i = 0; i < 500 && !answer; ++i) {
    for (const auto& [c, at] : console.commands())
      if (c.operator_id().to_string() == "surgeon-test") answer = c;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE(answer);
  CHECK(answer->action() == idl::SAFETY_ACTION_NONE);
  CHECK_THAT(answer->reason().to_string(), Catch::Contains("still present"));
}

