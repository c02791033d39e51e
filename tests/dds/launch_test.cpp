// The four services as separate processes over real DDS (services/launcher):
//   - a lockstep run reproduces core::sim::simulate of the same scenario in every
//     trace column (doubles cross the wire unchanged, the loop order is the
//     simulator's), for the observer-based controller with faults and delays
//     acting, and for a baseline;
//   - a service that is not there fails the run within the start-up timeout,
//     naming it;
//   - a controller killed mid-run fails the run naming it, and its shared-memory
//     files do not outlive the run.
// Each case has its own DDS domain; the ptsurg_test profile keeps traffic on
// shared memory and 127.0.0.1.

#include "config/scenario_loader.hpp"
#include "core/sim/simulator.hpp"
#include "services/launcher/child_process.hpp"
#include "services/launcher/launcher.hpp"
#include "tests/dds/launch_fixture.hpp"
#include "services/launcher/shm_cleanup.hpp"

#include <catch2/catch.hpp>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <regex>
#include <thread>

using namespace ptsurg::services;
using namespace ptsurg::services::launcher;
namespace fs = std::filesystem;

namespace {

const std::string& kStep = ptsurg::testing::kStepScenario;
/// Lockstep equality: the issue asks for 1e-9 in every column; it is exact by construction.
constexpr double kTraceTolerance = 1e-9;

using ptsurg::testing::TempDir;

LaunchOptions options(int domain, const std::vector<std::string>& overrides, const fs::path& logs) {
  return ptsurg::testing::launch_options(domain, overrides, logs);
}

void require_equal_traces(const ptsurg::core::sim::Trace& sim, const ptsurg::core::sim::Trace& dds) {
  REQUIRE(sim.columns() == dds.columns());
  REQUIRE(sim.rows() == dds.rows());
  double worst = 0.0;
  std::string worst_col;
  for (std::size_t c = 0; c < sim.cols(); ++c)
    for (std::size_t r = 0; r < sim.rows(); ++r) {
      const double d = std::abs(sim.at(r, c) - dds.at(r, c));
      if (!(d <= worst)) {  // NaN-safe
        worst = d;
        worst_col = sim.columns()[c] + " at row " + std::to_string(r);
      }
    }
  WARN("largest |simulator - lockstep| over " << sim.rows() << " rows x " << sim.cols() << " columns: " << worst
                                              << (worst_col.empty() ? "" : " (" + worst_col + ")"));
  CHECK(worst <= kTraceTolerance);
}

void run_and_compare(int domain, const std::vector<std::string>& overrides) {
  TempDir logs;
  const auto scenario = ptsurg::config::load_scenario(kStep, overrides);
  const auto sim = ptsurg::core::sim::simulate(scenario);
  LaunchResult r;
  try {
    r = launch(scenario, options(domain, overrides, logs.path));
  } catch (const LaunchError& e) {
    FAIL("launch failed (" << e.service() << "): " << e.what());
  }
  require_equal_traces(sim.trace, r.trace);
  CHECK(r.metrics.tracking_rms_rad(0) == sim.metrics.tracking_rms_rad(0));
  CHECK(r.metrics.effort_rms(1) == sim.metrics.effort_rms(1));
  // the same alarms, hence the same detection latencies
  REQUIRE(r.metrics.alarms.size() == sim.metrics.alarms.size());
  for (std::size_t i = 0; i < sim.metrics.alarms.size(); ++i) {
    CHECK(r.metrics.alarms[i].code == sim.metrics.alarms[i].code);
    CHECK(r.metrics.alarms[i].channel == sim.metrics.alarms[i].channel);
    CHECK(r.metrics.alarms[i].t_s == sim.metrics.alarms[i].t_s);
  }
  REQUIRE(r.metrics.faults.size() == sim.metrics.faults.size());
  for (std::size_t i = 0; i < sim.metrics.faults.size(); ++i) {
    const double a = r.metrics.faults[i].detection_latency_s, b = sim.metrics.faults[i].detection_latency_s;
    CHECK(((std::isnan(a) && std::isnan(b)) || a == b));
  }
  CHECK(r.commands_held == 0);
  CHECK(r.commands_rejected == 0);
  REQUIRE(r.services.size() == 4);
  for (const auto& s : r.services) {
    INFO(s.name << ": " << s.exit);
    CHECK(s.ok);
  }
  CHECK(r.supervisor_report.find("\"ptsurg/actuator_command\"") != std::string::npos);
}

}  // namespace

TEST_CASE("lockstep run equals the simulator: step scenario with ptftc", "[dds][launch][lockstep]") {
  run_and_compare(42, {"sim.duration_s=2"});
}

TEST_CASE("lockstep run equals the simulator: faults and delays acting", "[dds][launch][lockstep]") {
  // The step scenario's actuator and sensor faults moved into the first second;
  // τ(t), h(t) and ω(t) of the scenario act throughout.
  run_and_compare(43, {"sim.duration_s=1", "channels.actuator_fault_nm[0].onset_s=0.3",
                       "channels.actuator_fault_nm[1].onset_s=0.3", "channels.sensor_fault_rad[0].onset_s=0.5",
                       "channels.sensor_fault_rad[1].onset_s=0.5", "reference.steps[1].t_s=0.6"});
}

TEST_CASE("lockstep run equals the simulator: pid baseline without observer", "[dds][launch][lockstep]") {
  run_and_compare(44, {"sim.duration_s=1", "controller.kind=pid"});
}

TEST_CASE("a missing service fails the launcher within its timeout and is named", "[dds][launch]") {
  TempDir logs;
  const std::vector<std::string> overrides{"sim.duration_s=0.5"};
  auto o = options(45, overrides, logs.path);
  o.services = {"plant", "controller", "supervisor"};  // no estimator
  o.startup_timeout_s = 4.0;
  const auto scenario = ptsurg::config::load_scenario(kStep, overrides);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    launch(scenario, o);
    FAIL("the run succeeded without an estimator");
  } catch (const LaunchError& e) {
    CHECK(e.service() == "estimator");
    CHECK_THAT(e.what(), Catch::Contains("estimator did not appear within 4 s"));
  }
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(waited >= 4.0);
  CHECK(waited < 4.0 + 10.0);  // the timeout, plus stopping the others
}

TEST_CASE("a killed controller fails the run naming it and leaves no shared memory", "[dds][launch]") {
  TempDir logs;
  const std::vector<std::string> overrides{"sim.duration_s=120"};  // far longer than the test
  auto o = options(46, overrides, logs.path);
  std::mutex m;
  int controller_pid = 0;
  std::atomic<bool> ready{false};
  o.on_event = [&](const std::string& line) {
    std::smatch match;
    static const std::regex started("started controller \\(pid ([0-9]+)\\)");
    std::lock_guard<std::mutex> lock(m);
    if (std::regex_search(line, match, started)) controller_pid = std::stoi(match[1]);
    if (line.find("all services ready") != std::string::npos) ready = true;
  };
  std::thread killer([&] {
    for (int i = 0; i < 3000 && !ready; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // mid-run
    std::lock_guard<std::mutex> lock(m);
    if (controller_pid > 0) ::kill(controller_pid, SIGKILL);
  });
  const auto scenario = ptsurg::config::load_scenario(kStep, overrides);
  std::string service, message;
  try {
    launch(scenario, o);
  } catch (const LaunchError& e) {
    service = e.service();
    message = e.what();
  }
  killer.join();
  REQUIRE(ready);
  CHECK(service == "controller");
  CHECK_THAT(message, Catch::Contains("controller crashed (killed by signal 9"));
  // The launcher removed the killed controller's segments and ports, and the
  // ports the others re-created to reach it.
  const ShmCleanup left = clean_zombie_shm("/dev/shm", std::chrono::seconds(0));
  CHECK(left.removed.empty());
  CHECK(clean_orphan_ports(46).empty());
}

TEST_CASE("an operator ReferenceCommand replaces the scenario's reference", "[dds][launch]") {
  TempDir logs;
  // 3 s of loop: under lockstep that is about 0.5 s of wall time, longer than the
  // controller takes to discover the console (the bound below is in steps, and a
  // step now takes about 0.2 ms: 250 steps were too few for discovery).
  const std::vector<std::string> overrides{"sim.duration_s=3"};
  auto o = options(52, overrides, logs.path);
  // The console publishes its setpoint before the run: transient-local, so the
  // controller gets it when it matches and follows it from step 0.
  Participant console("ptsurg_test_console", o.transport, make_logger("console", "warn"));
  auto* writer = console.writer<ptsurg::idl::ReferenceCommand>();
  ptsurg::idl::ReferenceCommand ref;
  ref.r_rad({0.2, -0.3});
  ref.event(true);
  REQUIRE(writer->write(&ref));
  const auto scenario = ptsurg::config::load_scenario(kStep, overrides);
  LaunchResult r;
  try {
    r = launch(scenario, o);
  } catch (const LaunchError& e) {
    FAIL("launch failed (" << e.service() << "): " << e.what() << "; supervisor: "
                            << tail_of(logs.path / "supervisor.log", 8));
  }
  // The setpoint reaches the controller when its reader has matched the console,
  // within the first steps; from then on it is followed.
  const auto r1 = r.trace.series("r_1"), r2 = r.trace.series("r_2");
  REQUIRE(r1.size() == 3000);
  std::size_t first = 0;
  while (first < r1.size() && r1[first] != 0.2) ++first;
  WARN("operator reference followed from row " << first);
  REQUIRE(first < 2000);
  for (std::size_t k = first; k < r1.size(); ++k) {
    INFO("row " << k);
    REQUIRE(r1[k] == 0.2);
    REQUIRE(r2[k] == -0.3);
  }
  // and the robot goes there
  const auto th2 = r.trace.series("theta_2");
  CHECK(std::abs(th2.back() + 0.3) < std::abs(th2[first] + 0.3));
}
