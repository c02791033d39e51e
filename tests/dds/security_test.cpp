// DDS-Security through real Fast DDS participants (docs/security.md). Run inside
// /work/tools/isolated (private netns and /dev/shm) like every DDS test:
//   - the four services secured by a keystore of `ptsurg security init` still
//     reproduce core::sim::simulate bit for bit, while an unauthenticated
//     participant on the same domain and transport writes a reference, faults,
//     a HOLD and actuator commands for every step and reads the measurement: it
//     matches none of the services, reads nothing, and the trace is the
//     simulator's (its reference would be followed if it were let in: the same
//     reference from the console's identity is);
//   - a participant with the console's valid identity cannot create a writer for
//     ActuatorCommand, SafetyCommand or FaultCommand (the access-control plugin
//     refuses them, and the error names the topic and the identity);
//   - a service given a tampered permissions document, an expired certificate or an
//     identity of another CA exits 2 at start naming the file, and one given no
//     security choice at all exits 2 too.
#include "config/scenario_loader.hpp"
#include "core/sim/simulator.hpp"
#include "security/keystore.hpp"
#include "services/common/service.hpp"
#include "services/launcher/launcher.hpp"
#include "tests/dds/launch_fixture.hpp"

#include <catch2/catch.hpp>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

using namespace ptsurg::services;
using namespace ptsurg::services::launcher;
namespace fs = std::filesystem;
namespace sec = ptsurg::security;
namespace fdds = eprosima::fastdds::dds;
using ptsurg::testing::TempDir;

namespace {

const std::string& kStep = ptsurg::testing::kStepScenario;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Counts the samples a reader receives.
template <class T>
struct Counting : fdds::DataReaderListener {
  std::atomic<int> received{0};
  void on_data_available(fdds::DataReader* r) override {
    T sample;
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) ++received;
  }
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
};

TransportOptions with_identity(TransportOptions t, const fs::path& ks, const std::string& identity) {
  t.security = sec::load_credentials(ks, identity);
  return t;
}

/// The first row from which r_1 is 0.2 (the operator's setpoint), or rows().
std::size_t followed_from(const ptsurg::core::sim::Trace& t) {
  const auto r1 = t.series("r_1");
  std::size_t k = 0;
  while (k < r1.size() && r1[k] != 0.2) ++k;
  return k;
}

void publish_reference(fdds::DataWriter* w) {
  ptsurg::idl::ReferenceCommand ref;
  ref.r_rad({0.2, -0.3});
  ref.event(true);
  REQUIRE(w->write(&ref));
}

/// Runs a service executable; returns its exit code, its stderr in `err`.
int run_service(const std::string& name, const std::vector<std::string>& args, std::string& err, const fs::path& tmp) {
  std::string cmd = std::string(PTSURG_TEST_SERVICE_DIR) + "/ptsurg-" + name + " --config " + kStep +
                    " --profile ptsurg_test --domain 154 --startup-timeout-s 0.5";
  for (const auto& a : args) cmd += " '" + a + "'";
  const fs::path errf = tmp / (name + ".err");
  cmd += " 2> '" + errf.string() + "' < /dev/null > /dev/null";
  const int st = std::system(cmd.c_str());
  err = slurp(errf);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

TEST_CASE("secured lockstep equals the simulator and an unauthenticated participant reaches nothing",
          "[dds][security][lockstep]") {
  TempDir tmp;
  const fs::path ks = tmp.path / "keystore";
  sec::init_keystore(ks);
  fs::create_directory(tmp.path / "logs");
  const std::vector<std::string> overrides{"sim.duration_s=2"};
  auto o = ptsurg::testing::launch_options(151, overrides, tmp.path / "logs");
  o.security = ks.string();

  // The intruder: same domain, same transports, no credentials. Everything it writes
  // is transient-local or written all through the run.
  Participant intruder("ptsurg_intruder", o.transport, make_logger("intruder", "warn"));
  auto* reference = intruder.writer<ptsurg::idl::ReferenceCommand>();
  auto* fault = intruder.writer<ptsurg::idl::FaultCommand>();
  auto* safety = intruder.writer<ptsurg::idl::SafetyCommand>();
  auto* actuator = intruder.writer<ptsurg::idl::ActuatorCommand>();
  Counting<ptsurg::idl::JointMeasurement> measurements;
  auto* measurement_reader = intruder.reader<ptsurg::idl::JointMeasurement>(&measurements);
  Counting<ptsurg::idl::Heartbeat> heartbeats;
  auto* heartbeat_reader = intruder.reader<ptsurg::idl::Heartbeat>(&heartbeats);
  publish_reference(reference);
  ptsurg::idl::FaultCommand f;
  f.channel(ptsurg::idl::FAULT_CHANNEL_ACTUATOR_FAULT);
  f.action(ptsurg::idl::FAULT_ACTION_START);
  f.profile().offset(3.0);
  f.profile().until_s(100.0);
  f.issuer("intruder");
  REQUIRE(fault->write(&f));
  ptsurg::idl::SafetyCommand hold;
  hold.action(ptsurg::idl::SAFETY_ACTION_HOLD);
  hold.reason("intruder");
  REQUIRE(safety->write(&hold));

  std::atomic<bool> done{false};
  std::atomic<int> most_matched{0};  // over the run: the services are gone when it ends
  std::thread flood([&] {
    ptsurg::idl::ActuatorCommand u;
    u.controller("controller");
    u.u_nm({5.0, -5.0});
    std::uint64_t k = 0;
    while (!done.load()) {
      u.stamp().k(k % 2000);
      actuator->write(&u);
      ++k;
      if (k % 64 == 0)
        most_matched = std::max({most_matched.load(), matched_count(actuator), matched_count(reference),
                                 matched_count(safety), matched_count(fault), matched_count(measurement_reader),
                                 matched_count(heartbeat_reader)});
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });

  const auto scenario = ptsurg::config::load_scenario(kStep, overrides);
  const auto sim = ptsurg::core::sim::simulate(scenario);
  LaunchResult r;
  try {
    r = launch(scenario, o);
  } catch (const LaunchError& e) {
    done = true;
    flood.join();
    FAIL("launch failed (" << e.service() << "): " << e.what());
  }
  done = true;
  flood.join();

  CHECK(r.secured);
  // Nothing of the intruder matched at any time of the run, nothing reached it.
  CHECK(most_matched == 0);
  CHECK(measurements.received == 0);
  CHECK(heartbeats.received == 0);
  // The run is the simulator's, step for step: no foreign reference, fault, hold or command.
  REQUIRE(sim.trace.columns() == r.trace.columns());
  REQUIRE(sim.trace.rows() == r.trace.rows());
  std::size_t differing = 0;
  for (std::size_t c = 0; c < sim.trace.cols(); ++c)
    for (std::size_t k = 0; k < sim.trace.rows(); ++k)
      if (!(sim.trace.at(k, c) == r.trace.at(k, c))) ++differing;
  CHECK(differing == 0);
  CHECK(followed_from(r.trace) == r.trace.rows());
  CHECK(r.commands_held == 0);
  CHECK(r.commands_rejected == 0);
  for (const auto& s : r.services) {
    INFO(s.name << ": " << s.exit);
    CHECK(s.ok);
  }
  // Each service said it was secured as its own identity.
  for (const char* s : {"plant", "estimator", "controller", "supervisor"})
    CHECK(slurp(tmp.path / "logs" / (std::string(s) + ".log")).find(std::string("secured as identity '") + s + "'") !=
          std::string::npos);
}

TEST_CASE("the console identity is let in and its reference followed in a secured run", "[dds][security]") {
  // The positive control of the intruder test: the same setpoint, from an identity of the keystore.
  TempDir tmp;
  const fs::path ks = tmp.path / "keystore";
  sec::init_keystore(ks);
  fs::create_directory(tmp.path / "logs");
  const std::vector<std::string> overrides{"sim.duration_s=3"};
  auto o = ptsurg::testing::launch_options(152, overrides, tmp.path / "logs");
  o.security = ks.string();
  Participant console("ptsurg_test_console", with_identity(o.transport, ks, "console"), make_logger("console", "warn"));
  publish_reference(console.writer<ptsurg::idl::ReferenceCommand>());
  const auto scenario = ptsurg::config::load_scenario(kStep, overrides);
  LaunchResult r;
  try {
    r = launch(scenario, o);
  } catch (const LaunchError& e) {
    const std::string est = slurp(tmp.path / "logs" / "estimator.log");
    FAIL("launch failed (" << e.service() << "): " << e.what() << "; estimator.log: "
                           << est.substr(est.size() > 4000 ? est.size() - 4000 : 0));
  }
  const std::size_t first = followed_from(r.trace);
  WARN("the console's reference followed from row " << first);
  CHECK(first < 2000);
}

TEST_CASE("a valid identity cannot write a topic its permissions do not grant", "[dds][security]") {
  TempDir tmp;
  const fs::path ks = tmp.path / "keystore";
  sec::init_keystore(ks);
  auto t = ptsurg::testing::launch_options(153, {}, tmp.path).transport;
  Participant console("ptsurg_console", with_identity(t, ks, "console"), make_logger("console", "off"));
  CHECK(console.identity() == "console");
  auto refused = [](auto&& make, const std::string& topic) {
    try {
      make();
    } catch (const DdsError& e) {
      const std::string m = e.what();
      CHECK(m.find(topic) != std::string::npos);
      CHECK(m.find("identity 'console'") != std::string::npos);
      return true;
    }
    return false;
  };
  CHECK(refused([&] { console.writer<ptsurg::idl::ActuatorCommand>(); }, "ptsurg/actuator_command"));
  CHECK(refused([&] { console.writer<ptsurg::idl::SafetyCommand>(); }, "ptsurg/safety_command"));
  CHECK(refused([&] { console.writer<ptsurg::idl::FaultCommand>(); }, "ptsurg/fault_command"));
  CHECK(refused([&] { console.writer<ptsurg::idl::Alarm>(); }, "ptsurg/alarm"));
  // Nor read the loop.
  Counting<ptsurg::idl::JointMeasurement> l;
  CHECK(refused([&] { console.reader<ptsurg::idl::JointMeasurement>(&l); }, "ptsurg/joint_measurement"));
  // What it is granted, it gets.
  CHECK(console.writer<ptsurg::idl::AlarmAck>() != nullptr);
  Counting<ptsurg::idl::Alarm> alarms;
  CHECK(console.reader<ptsurg::idl::Alarm>(&alarms) != nullptr);
  // The controller's identity may write ActuatorCommand.
  Participant controller("ptsurg_controller", with_identity(t, ks, "controller"), make_logger("controller", "off"));
  CHECK(controller.writer<ptsurg::idl::ActuatorCommand>() != nullptr);
}

TEST_CASE("a service refuses a bad keystore at start with exit 2 naming the file", "[dds][security]") {
  TempDir tmp;
  const fs::path ks = tmp.path / "keystore";
  sec::init_keystore(ks);
  std::string err;

  SECTION("a tampered permissions document") {
    const fs::path p = ks / "enclaves" / "plant" / "permissions.p7s";
    std::string doc = slurp(p);
    const auto at = doc.find("<topic>ptsurg/heartbeat</topic>");
    REQUIRE(at != std::string::npos);
    doc.insert(at, "<topic>ptsurg/actuator_command</topic>");
    std::ofstream(p, std::ios::trunc) << doc;
    CHECK(run_service("plant", {"--security", ks.string()}, err, tmp.path) == 2);
    INFO(err);
    CHECK(err.find(p.string()) != std::string::npos);
    CHECK(err.find("signature does not verify") != std::string::npos);
  }
  SECTION("an expired certificate") {
    sec::reissue_certificate(ks, "controller", -std::chrono::hours(48), -std::chrono::hours(1));
    CHECK(run_service("controller", {"--security", ks.string()}, err, tmp.path) == 2);
    INFO(err);
    CHECK(err.find((ks / "enclaves" / "controller" / "cert.pem").string()) != std::string::npos);
    CHECK(err.find("expired") != std::string::npos);
  }
  SECTION("an identity of another CA, through the environment") {
    sec::init_keystore(tmp.path / "other");
    fs::copy_file(tmp.path / "other" / "enclaves" / "supervisor" / "cert.pem", ks / "enclaves" / "supervisor" / "cert.pem",
                  fs::copy_options::overwrite_existing);
    fs::copy_file(tmp.path / "other" / "enclaves" / "supervisor" / "key.pem", ks / "enclaves" / "supervisor" / "key.pem",
                  fs::copy_options::overwrite_existing);
    ::setenv("PTSURG_SECURITY", ks.c_str(), 1);
    const int code = run_service("supervisor", {}, err, tmp.path);
    ::setenv("PTSURG_SECURITY", "off", 1);
    CHECK(code == 2);
    INFO(err);
    CHECK(err.find((ks / "enclaves" / "supervisor" / "cert.pem").string()) != std::string::npos);
  }
  SECTION("no choice at all") {
    ::unsetenv("PTSURG_SECURITY");
    const int code = run_service("estimator", {}, err, tmp.path);
    ::setenv("PTSURG_SECURITY", "off", 1);
    CHECK(code == 2);
    CHECK(err.find("--security") != std::string::npos);
  }
}
