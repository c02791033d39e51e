// The realtime clock over real DDS (services/launcher): the plant at 1 kHz on
// absolute deadlines tracks like the simulator, reports its timing figures, and
// every service applies the deadline and lifespan computed from the delay model,
// which follow a changed delay model. Run serially: they measure time.
// Each case has its own DDS domain; the ptsurg_test profile keeps traffic on
// shared memory and 127.0.0.1.

#include "config/scenario_loader.hpp"
#include "core/sim/simulator.hpp"
#include "services/launcher/child_process.hpp"
#include "services/common/loop_tap.hpp"
#include "services/launcher/launcher.hpp"
#include "tests/dds/launch_fixture.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <iterator>
#include <regex>
#include <string>
#include <vector>

using namespace ptsurg::services;
using namespace ptsurg::services::launcher;
namespace fs = std::filesystem;

namespace {

const std::string& kStep = ptsurg::testing::kStepScenario;

using ptsurg::testing::TempDir;

LaunchOptions options(int domain, const std::vector<std::string>& overrides, const fs::path& logs) {
  return ptsurg::testing::launch_options(domain, overrides, logs);
}

/// Every service that writes or reads a loop topic logs the timing it applied to
/// it (loop_timing order: measurement, estimate, command, truth); the supervisor,
/// which reads the topics' taps, logs the tap deadline it requested.
void check_applied_timing(const fs::path& logs, const std::vector<TopicTiming>& timing) {
  const std::vector<std::pair<const char*, std::vector<std::size_t>>> users{
      {"plant", {0, 1, 2, 3}}, {"estimator", {0, 1}}, {"controller", {1, 2}}};
  for (const auto& [service, topics] : users) {
    const std::string log = tail_of(logs / (std::string(service) + ".log"), 10000);
    for (const std::size_t i : topics) {
      INFO(service << " log lacks: " << describe(timing[i]) << " (applied)");
      CHECK(log.find(describe(timing[i]) + " (applied)") != std::string::npos);
    }
  }
  const std::string log = tail_of(logs / "supervisor.log", 10000);
  const char* taps[] = {topics::kJointMeasurementTap, topics::kStateEstimateTap, topics::kActuatorCommandTap,
                        topics::kGroundTruthTap};
  for (std::size_t i = 0; i < 4; ++i) {
    const TopicTiming tap = tap_timing(timing[i], taps[i], tap_every(timing[i].period_s));
    CHECK(tap.deadline_s == Approx(timing[i].deadline_s + 9 * timing[i].period_s));  // 10 steps per batch at 1 kHz
    INFO("supervisor log lacks: " << describe(tap) << " (deadline applied)");
    CHECK(log.find(describe(tap) + " (deadline applied)") != std::string::npos);
  }
}

}  // namespace

TEST_CASE("a realtime run at 1 kHz tracks like the simulator", "[dds][launch][realtime]") {
  TempDir logs;
  const std::vector<std::string> overrides{"sim.duration_s=2"};
  auto o = options(49, overrides, logs.path);
  o.clock = ClockMode::kRealtime;
  o.rt_priority = 10;  // SCHED_FIFO where permitted (a service logs a warning and goes on where not)
  const auto scenario = ptsurg::config::load_scenario(kStep, overrides);
  const auto sim = ptsurg::core::sim::simulate(scenario);
  LaunchResult r;
  try {
    r = launch(scenario, o);
  } catch (const LaunchError& e) {
    FAIL("launch failed (" << e.service() << "): " << e.what());
  }
  const auto& rt = r.realtime;
  WARN("realtime 2 s at 1 kHz: " << rt.periods_missed << " missed periods, " << rt.commands_missed
                                  << " missed commands, jitter mean " << rt.jitter_mean_us << " us max "
                                  << rt.jitter_max_us << " us, loop latency p50 " << rt.latency_p50_us << " us p99 "
                                  << rt.latency_p99_us << " us max " << rt.latency_max_us << " us");
  CHECK(rt.steps == 2000);
  CHECK(rt.latency_p50_us > 0.0);
  CHECK(rt.latency_p50_us < 900.0);  // the loop closes within the period
  // Zero misses needs a quiet machine (or --rt-priority): on a loaded one, warn about
  // them but require that the loop closes within its period most of the time.
  CHECK(rt.commands_missed <= 2000 / 2);
  for (int j = 0; j < 2; ++j) {
    INFO("joint " << j);
    CHECK(r.metrics.tracking_rms_rad(j) == Approx(sim.metrics.tracking_rms_rad(j)).epsilon(0.10));
  }
  CHECK(r.supervisor_report.find("\"timing_qos_applied\": true") != std::string::npos);
  // Each service computed its deadlines from the scenario and applied them.
  check_applied_timing(logs.path, loop_timing(scenario, o.qos_margin_s));
  // The plant's command-deadline watch is announced when it starts, at step 0 (after
  // its participant exists, its endpoints matched and its peers are READY), not
  // before (issue 10: "self-HOLD after 8.0 ms" logged before the participant existed).
  {
    const std::string plant = tail_of(logs.path / "plant.log", 10000);
    const auto configured = plant.find("state configured"), ready = plant.find("state ready"),
               running = plant.find("state running"), watch = plant.find("self-HOLD after");
    INFO("plant log:\n" << plant.substr(0, 3000));
    REQUIRE(watch != std::string::npos);
    REQUIRE(running != std::string::npos);
    CHECK(configured < ready);
    CHECK(ready < running);
    CHECK(running < watch);
  }
  // The supervisor saw every loop sample through the taps, whose writers offer the
  // deadline its readers request (an incompatible offer would leave it blind).
  for (const char* topic : {topics::kJointMeasurement, topics::kStateEstimate, topics::kActuatorCommand,
                            topics::kGroundTruth}) {
    INFO(topic << " in the supervisor's report");
    CHECK(r.supervisor_report.find(fmt::format("\"{}\": {{\"samples\": 2000,", topic)) != std::string::npos);
  }
  // No endpoint of the supervisor met an incompatible offer, and no tap lost a batch.
  const std::regex incompatible("\"incompatible_qos\": [1-9]"), lost("\"batches_lost\": [1-9]"),
      taps("\"batches_lost\": 0");
  CHECK_FALSE(std::regex_search(r.supervisor_report, incompatible));
  CHECK_FALSE(std::regex_search(r.supervisor_report, lost));
  const auto n_taps = std::distance(std::sregex_iterator(r.supervisor_report.begin(), r.supervisor_report.end(), taps),
                                    std::sregex_iterator());
  CHECK(n_taps == 4);
}

TEST_CASE("the services apply QoS that follows a changed delay model", "[dds][launch][qos]") {
  TempDir logs;
  // τ(t) = 20 ms ± 10 ms and h(t) = 7 ms: deadlines and lifespans differ from the step scenario's.
  const std::vector<std::string> overrides{"sim.duration_s=0.3",
                                           "channels.input_delay_s[0].offset=0.02",
                                           "channels.input_delay_s[0].amplitude=0.01",
                                           "channels.input_delay_s[1].offset=0.02",
                                           "channels.input_delay_s[1].amplitude=0.01",
                                           "channels.output_delay_s[0].offset=0.007",
                                           "channels.output_delay_s[1].offset=0.007"};
  auto o = options(50, overrides, logs.path);
  o.clock = ClockMode::kRealtime;
  const auto scenario = ptsurg::config::load_scenario(kStep, overrides);
  const auto timing = loop_timing(scenario, o.qos_margin_s);
  CHECK(timing[2].deadline_s == Approx(1e-3 + 0.02 + 5e-3));  // T_s + (30 − 10) ms + margin
  CHECK(timing[2].lifespan_s == Approx(0.03 + 5e-3));
  CHECK(timing[0].deadline_s == Approx(1e-3 + 5e-3));         // h constant: no spread
  CHECK(timing[0].lifespan_s == Approx(0.007 + 5e-3));
  try {
    launch(scenario, o);
  } catch (const LaunchError& e) {
    FAIL("launch failed (" << e.service() << "): " << e.what());
  }
  check_applied_timing(logs.path, timing);
}
