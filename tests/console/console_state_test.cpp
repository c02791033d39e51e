// ConsoleState: what `ptsurg console` shows, from samples built here (no DDS).
#include "services/console/console_state.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using ptsurg::services::console::ConsoleLimits;
using ptsurg::services::console::ConsoleState;
namespace idl = ptsurg::idl;

namespace {

idl::Alarm alarm(std::uint32_t id, idl::AlarmPriority p, idl::AlarmState s, double raised_s, const char* code,
                 const char* transition = "raised") {
  idl::Alarm a;
  a.alarm_id(id);
  a.priority(p);
  a.base_priority(p);
  a.state(s);
  a.raised_s(raised_s);
  a.code_name(code);
  a.channel("theta_1");
  a.transition(transition);
  a.message(std::string(code) + " message");
  a.stamp().t_s(raised_s);
  return a;
}

idl::ActuatorCommandTap commands(std::uint64_t k0, std::uint64_t n, double dt, double rho_start, double rho_slope) {
  idl::ActuatorCommandTap tap;
  tap.service("controller");
  for (std::uint64_t k = k0; k < k0 + n; ++k) {
    idl::ActuatorCommand c;
    c.stamp().k(k);
    c.stamp().t_s(static_cast<double>(k) * dt);
    c.r_rad({0.5, 0.25});
    c.u_nm({1.0 * static_cast<double>(k), 2.0});
    c.u_s_nm({0.5, 1.5});
    c.theta_hat_rad({0.5, 0.20});
    c.rho(rho_start + rho_slope * static_cast<double>(k - k0));
    tap.samples().push_back(c);
  }
  return tap;
}

idl::StateEstimateTap estimates(std::uint64_t k0, std::uint64_t n, double dt) {
  idl::StateEstimateTap tap;
  tap.service("estimator");
  for (std::uint64_t k = k0; k < k0 + n; ++k) {
    idl::StateEstimate e;
    e.stamp().k(k);
    e.stamp().t_s(static_cast<double>(k) * dt);
    e.observer_active(true);
    e.xi_hat({0.1, 0.2, 0.0, 0.0});
    e.y_rad({0.11, 0.21});
    e.fa_hat_nm({0.003, -0.004});
    e.fs_hat_rad({0.01, 0.02});
    e.rho_o(1.0);
    tap.samples().push_back(e);
  }
  return tap;
}

idl::GroundTruthTap truths(std::uint64_t k0, std::uint64_t n, double dt) {
  idl::GroundTruthTap tap;
  tap.service("plant");
  for (std::uint64_t k = k0; k < k0 + n; ++k) {
    idl::GroundTruth g;
    g.stamp().k(k);
    g.stamp().t_s(static_cast<double>(k) * dt);
    g.theta_rad({0.3, 0.4});
    g.release_jitter_ns(static_cast<long long>(k));
    g.loop_latency_ns(100);
    g.period_missed(k == k0);
    tap.samples().push_back(g);
  }
  return tap;
}

}  // namespace

TEST_CASE("console state lists open alarms highest priority first, then oldest, without cleared ones") {
  ConsoleState s(ConsoleLimits{});
  s.on_alarm(alarm(1, idl::ALARM_PRIORITY_LOW, idl::ALARM_STATE_ACTIVE, 1.0, "saturation"));
  s.on_alarm(alarm(2, idl::ALARM_PRIORITY_HIGH, idl::ALARM_STATE_ACTIVE, 3.0, "sensor_fault"));
  s.on_alarm(alarm(3, idl::ALARM_PRIORITY_HIGH, idl::ALARM_STATE_LATCHED, 2.0, "actuator_fault"));
  s.on_alarm(alarm(4, idl::ALARM_PRIORITY_MEDIUM, idl::ALARM_STATE_ACKNOWLEDGED, 0.5, "delay_bound"));
  s.on_alarm(alarm(5, idl::ALARM_PRIORITY_HIGH, idl::ALARM_STATE_CLEARED, 0.1, "service_lost"));
  const auto j = s.snapshot(0);
  REQUIRE(j["alarms"].size() == 4);
  CHECK(j["alarms"][0]["id"] == "00000003");
  CHECK(j["alarms"][0]["state"] == "latched");
  CHECK(j["alarms"][1]["id"] == "00000002");
  CHECK(j["alarms"][2]["id"] == "00000004");
  CHECK(j["alarms"][2]["priority"] == "medium");
  CHECK(j["alarms"][3]["id"] == "00000001");
  CHECK(j["alarms"][1]["age_s"].get<double>() == Approx(0.0));  // t now is the newest stamp, 3 s
  CHECK(j["alarms"][3]["age_s"].get<double>() == Approx(2.0));
  // A later sample of the same alarm replaces it: alarm 2 cleared leaves the list.
  s.on_alarm(alarm(2, idl::ALARM_PRIORITY_HIGH, idl::ALARM_STATE_CLEARED, 3.0, "sensor_fault", "cleared"));
  CHECK(s.snapshot(0)["alarms"].size() == 3);
}

TEST_CASE("console state joins the taps by step into decimated plot rows and hands out only new ones") {
  ConsoleState s(ConsoleLimits{}, 10, 100);
  s.on_commands(commands(0, 40, 0.001, 1.0, 0.0));
  s.on_estimates(estimates(0, 40, 0.001));
  std::uint64_t newest = 0;
  CHECK(s.points_since(0, &newest).empty());  // GroundTruth still missing: rows wait for it
  s.on_truths(truths(0, 25, 0.001));
  auto rows = s.points_since(0, &newest);
  REQUIRE(rows.size() == 3);  // k = 0, 10, 20 complete; k = 30 waits for its truth
  CHECK(newest == 3);
  CHECK(rows[1][0].get<double>() == Approx(0.010));
  CHECK(rows[1][1].get<double>() == 0.3);    // θ1 from GroundTruth
  CHECK(rows[1][3].get<double>() == 0.5);    // r1 from the command
  CHECK(rows[1][5].get<double>() == 0.1);    // θ̂1 from the estimate
  CHECK(rows[1][9].get<double>() == 0.003);  // f̂a1
  CHECK(rows[1][13].get<double>() == 10.0);  // u1 of step 10
  CHECK(rows[1][16].get<double>() == 1.5);   // u_s2
  s.on_truths(truths(25, 10, 0.001));
  const auto more = s.points_since(newest, &newest);
  REQUIRE(more.size() == 1);
  CHECK(more[0][13].get<double>() == 30.0);
  CHECK(newest == 4);
  // The run's last truth batch flushes what waits, with null where a tap is missing.
  auto last = truths(40, 1, 0.001);
  last.last(true);
  s.on_truths(last);
  const auto tail = s.points_since(newest, &newest);
  REQUIRE(tail.size() == 1);
  CHECK(tail[0][1].get<double>() == 0.3);
  CHECK(tail[0][3].is_null());
  const auto loop = s.snapshot(0)["loop"];
  CHECK(loop["steps_seen"] == 36);
  CHECK(loop["periods_missed"] == 3);  // the first sample of each truth batch above
}

TEST_CASE("console state opens a prescribed-time window when the controller's gain restarts") {
  ConsoleLimits limits;
  limits.controller_tp_s = 0.5;
  limits.tracking_bound_rad = 0.02;
  ConsoleState s(limits, 10, 100);
  s.on_commands(commands(0, 100, 0.01, 1.0, 0.1));  // ρ grows: no window
  CHECK(s.snapshot(0)["windows"].empty());
  s.on_commands(commands(100, 20, 0.01, 1.0, 0.1));  // ρ back to 1 at k = 100, t = 1 s
  auto w = s.snapshot(0)["windows"];
  REQUIRE(w.size() == 1);
  CHECK(w[0]["block"] == "controller");
  CHECK(w[0]["t0_s"].get<double>() == Approx(1.0));
  CHECK(w[0]["deadline_s"].get<double>() == Approx(1.5));
  CHECK(w[0]["remaining_s"].get<double>() == Approx(1.5 - 1.19));
  CHECK(w[0]["open"] == true);
  CHECK(w[0]["error_rad"].get<double>() == Approx(0.05));  // ‖θ̂ − r‖ = |0.20 − 0.25|
  CHECK(w[0]["bound_rad"].get<double>() == 0.02);
  s.on_commands(commands(120, 40, 0.01, 3.0, 0.1));
  w = s.snapshot(0)["windows"];
  REQUIRE(w.size() == 1);
  CHECK(w[0]["open"] == false);
  // A gain released after its window drops to k_rho and stays: no new window.
  s.on_commands(commands(160, 40, 0.01, 1.0, 0.0));
  CHECK(s.snapshot(0)["windows"].size() == 1);
}

TEST_CASE("console state shows who held the plant and why, what blocks a RESUME, and the resume answer") {
  ConsoleState s(ConsoleLimits{});
  idl::JointMeasurementTap m;
  idl::JointMeasurement sample;
  sample.mode(idl::PLANT_MODE_HOLD_SUPERVISOR);
  m.samples().push_back(sample);
  s.on_measurements(m);
  idl::SafetyCommand hold;
  hold.action(idl::SAFETY_ACTION_HOLD);
  hold.reason("controller lost");
  s.on_safety_command(hold, 1000);
  s.on_alarm(alarm(7, idl::ALARM_PRIORITY_HIGH, idl::ALARM_STATE_ACTIVE, 1.0, "service_lost"));
  auto p = s.snapshot(0)["plant"];
  CHECK(p["mode"] == "HOLD");
  CHECK(p["by"] == "supervisor");
  CHECK(p["why"] == "controller lost");
  REQUIRE(p["resume_blocked_by"].size() == 1);
  CHECK(p["resume_blocked_by"][0]["why"] == "not acknowledged");

  idl::SafetyCommand refusal;
  refusal.action(idl::SAFETY_ACTION_NONE);
  refusal.operator_id("nurse");
  refusal.reason("RESUME refused: service_lost on controller is not acknowledged");
  s.on_safety_command(refusal, 2000);
  CHECK_FALSE(s.resume_answer("nurse", 2001).has_value());  // written before the request
  CHECK_FALSE(s.resume_answer("surgeon", 0).has_value());   // someone else's
  const auto a = s.resume_answer("nurse", 1500);
  REQUIRE(a.has_value());
  CHECK(a->action() == idl::SAFETY_ACTION_NONE);
  CHECK(s.snapshot(0)["plant"]["last_refusal"]["why"] == refusal.reason().to_string());

  m.samples()[0].mode(idl::PLANT_MODE_RUN);
  s.on_measurements(m);
  p = s.snapshot(0)["plant"];
  CHECK(p["mode"] == "RUN");
  CHECK(p["resume_blocked_by"].empty());
}

TEST_CASE("console state counts down the supervisor's audio pause") {
  ConsoleLimits limits;
  limits.audio_pause_s = 120.0;
  ConsoleState s(limits);
  auto a = alarm(9, idl::ALARM_PRIORITY_HIGH, idl::ALARM_STATE_ACTIVE, 10.0, "sensor_fault", "audio_paused");
  s.on_alarm(a);
  auto audio = s.snapshot(0)["audio"];
  CHECK(audio["paused"] == true);
  CHECK(audio["remaining_s"].get<double>() == Approx(120.0));
  a.stamp().t_s(40.0);
  a.transition("refreshed");
  s.on_alarm(a);
  CHECK(s.snapshot(0)["audio"]["remaining_s"].get<double>() == Approx(90.0));
  a.transition("audio_resumed");
  s.on_alarm(a);
  CHECK(s.snapshot(0)["audio"]["paused"] == false);
}
