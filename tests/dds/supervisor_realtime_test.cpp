// A killed controller, realtime at 1 kHz over real DDS: a high-priority "controller
// lost" alarm and the plant in HOLD within 3 heartbeat periods of the kill; RESUME
// is refused while the controller is still lost, even once the alarm is
// acknowledged; with a new controller and every hold alarm acknowledged, RESUME
// reaches the plant and it runs on the controller again. Measures wall time: runs
// alone (SERIAL).

#include "tests/dds/supervisor_fixture.hpp"

#include <signal.h>

#include <map>
#include <set>

using namespace ptsurg::testing;

TEST_CASE("a killed controller: 'controller lost' at high priority and the plant in HOLD within 3 heartbeat periods",
          "[dds][supervisor][realtime]") {
  TempDir tmp;
  TestConsole console(132, "console_kill");
  Services svc(132, ptsurg::testing::kStepScenario, {"sim.duration_s=20"}, ClockMode::kRealtime, tmp.path);
  svc.start_all();
  // Let the loop run 1 s of its 4, then kill the controller.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (console.last_k() < 1000 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  REQUIRE(console.last_k() >= 1000);
  {
    INFO("held before the kill; plant: " << svc.log_tail("plant") << "\nsupervisor: " << svc.log_tail("supervisor"));
    REQUIRE(console.hold_ns() == 0);
  }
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
  // The supervisor's answer to the operator's n-th request.
  auto answer = [&](std::size_t n) {
    std::optional<idl::SafetyCommand> a;
    for (int i = 0; i < 500 && !a; ++i) {
      std::size_t seen = 0;
      for (const auto& [c, at] : console.commands())
        if (c.operator_id().to_string() == "surgeon-test" && ++seen == n) a = c;
      if (!a) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return a;
  };
  console.request(idl::OPERATOR_REQUEST_RESUME, 0);
  const auto refused = answer(1);
  REQUIRE(refused);
  CHECK(refused->action() == idl::SAFETY_ACTION_NONE);
  CHECK_THAT(refused->reason().to_string(), Catch::Contains("still present"));
  CHECK(console.mode() != idl::PLANT_MODE_RUN);

  // A new controller: the conditions end (the delay violations only once the dead
  // controller's participant lease has expired, 5 s). With every hold alarm
  // acknowledged and cleared, RESUME reaches the plant and it runs on the
  // controller again.
  svc.start("controller");
  auto hold_kind = [](const idl::Alarm& a) {
    return a.code_name().to_string() == "service_lost" || a.code_name().to_string() == "delay_bound_repeated";
  };
  auto latest = [&] {
    std::map<std::uint32_t, idl::Alarm> last;
    for (const auto& s : console.alarms()) last[s.alarm.alarm_id()] = s.alarm;
    return last;
  };
  // Acknowledged as the operator would: each alarm that is not, again 0.5 s after
  // the last request (an alarm raised again after its acknowledgement, e.g. by a
  // short stall while the new controller starts, needs a new one: acknowledging
  // each id only once left it LATCHED for good).
  std::map<std::uint32_t, int> ack_sent_at;
  bool all_clear = false;
  for (int i = 0; i < 300 && !all_clear; ++i) {
    all_clear = true;
    for (const auto& [id, a] : latest()) {
      if (!hold_kind(a) || a.state() == idl::ALARM_STATE_CLEARED) continue;
      all_clear = false;
      if (a.state() == idl::ALARM_STATE_ACKNOWLEDGED) continue;
      if (auto it = ack_sent_at.find(id); it != ack_sent_at.end() && i - it->second < 10) continue;
      ack_sent_at[id] = i;
      console.request(idl::OPERATOR_REQUEST_ACKNOWLEDGE, id);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  INFO("new controller: " << svc.log_tail("controller"));
  if (!all_clear) {
    std::string open;
    for (const auto& [id, a] : latest())
      if (hold_kind(a) && a.state() != idl::ALARM_STATE_CLEARED)
        open += fmt::format("{:08x} {} on {} state {}; ", id, a.code_name().to_string(), a.channel().to_string(),
                            static_cast<int>(a.state()));
    UNSCOPED_INFO("hold alarms not cleared: " << open);
    UNSCOPED_INFO("supervisor now: " << svc.log_tail("supervisor"));
    UNSCOPED_INFO("plant now: " << svc.log_tail("plant"));
  }
  REQUIRE(all_clear);
  console.request(idl::OPERATOR_REQUEST_RESUME, 0);
  const auto resumed = answer(2);
  REQUIRE(resumed);
  INFO("answer: " << resumed->reason().to_string());
  CHECK(resumed->action() == idl::SAFETY_ACTION_RESUME);
  for (int i = 0; i < 200 && console.mode() != idl::PLANT_MODE_RUN; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  CHECK(console.mode() == idl::PLANT_MODE_RUN);
}

