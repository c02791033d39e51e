// The plant never applies a non-finite, out-of-range or malformed command: it
// drops the sample with a counter and a log line, and the run goes on. A bad
// sample from another writer does not disturb the step at all (the controller's
// valid command is applied); a bad command from the controller itself makes the
// plant hold its last valid command for that step and flag it. A SafetyCommand
// HOLD puts it on its hold law (core/safety/hold_law.hpp) from the next step, until
// a RESUME. A FaultCommand changes a channel profile at run time.
//
// The real ptsurg-plant runs as a process; this test plays the controller (and a
// second, faulty writer, and the supervisor) over DDS on its own domain.

#include "config/scenario_loader.hpp"
#include "core/model/robot_model.hpp"
#include "services/common/dds_participant.hpp"
#include "services/common/service.hpp"
#include "services/common/step_mailbox.hpp"
#include "services/common/topic_listener.hpp"
#include "services/launcher/child_process.hpp"
#include "services/launcher/shm_cleanup.hpp"

#include <catch2/catch.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

using namespace ptsurg::services;
namespace fs = std::filesystem;
namespace idl = ptsurg::idl;

namespace {

const std::string kSource = PTSURG_SOURCE_DIR;
constexpr int kDomain = 47;
constexpr std::uint64_t kSteps = 50;
constexpr double kDt = 1e-3;

/// u_k = [0.01 k, -0.01 k]: distinct per step, inside the saturation level.
idl::ActuatorCommand command(std::uint64_t k) {
  idl::ActuatorCommand c;
  c.stamp().k(k);
  c.stamp().t_s(static_cast<double>(k) * kDt);
  c.controller("test");
  const double u = 0.01 * static_cast<double>(k);
  c.u_nm({u, -u});
  c.u_s_nm({u, -u});
  return c;
}

struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "ptsurg-plant-test-XXXXXX").string();
    REQUIRE(::mkdtemp(tmpl.data()) != nullptr);
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

/// ptsurg-plant on `domain` with no delays, faults or disturbance (the applied force
/// of step k is then sat(u_k)), waiting only for the test's "controller".
std::vector<std::string> plant_argv(int domain, const std::string& qos_file) {
  std::vector<std::string> argv{std::string(PTSURG_TEST_SERVICE_DIR) + "/ptsurg-plant",
                                "--config", kSource + "/deploy/scenarios/step.yaml",
                                "--set", "sim.duration_s=0.05",
                                "--domain", std::to_string(domain),
                                "--profile", "ptsurg_test",
                                "--qos-file", qos_file,
                                "--require", "controller",
                                "--startup-timeout-s", "20",
                                "--step-timeout-s", "10"};
  for (const char* key : {"input_delay_s", "output_delay_s", "disturbance_nm", "actuator_fault_nm", "sensor_fault_rad"})
    for (int j = 0; j < 2; ++j)
      for (const char* field : {"offset", "amplitude"}) {
        argv.push_back("--set");
        argv.push_back(fmt::format("channels.{}[{}].{}=0", key, j, field));
      }
  return argv;
}

/// The test's side of the bus on its own domain: a "controller" participant whose
/// readers put JointMeasurement and GroundTruth samples into mailboxes by step,
/// with its command and heartbeat writers. Other test participants use `t`.
struct PlantBus {
  PlantBus(int domain, const std::string& name)
      : log(make_logger(name, "warn")),
        meas_listener(topics::kJointMeasurement, log, nullptr,
                      [this](const idl::JointMeasurement& m, const eprosima::fastdds::dds::SampleInfo&) {
                        measurements.put(m.stamp().k(), m);
                      }),
        truth_listener(topics::kGroundTruth, log, nullptr,
                       [this](const idl::GroundTruth& g, const eprosima::fastdds::dds::SampleInfo&) {
                         truths.put(g.stamp().k(), g);
                       }) {
    t.domain_id = domain;
    t.qos_file = kSource + "/deploy/qos/ptsurg_qos.xml";
    t.profile = "ptsurg_test";
    controller = std::make_unique<Participant>("ptsurg_test_controller", t, log);
    cmd_writer = controller->writer<idl::ActuatorCommand>();
    hb_writer = controller->writer<idl::Heartbeat>();
    controller->reader<idl::JointMeasurement>(&meas_listener);
    truth_reader = controller->reader<idl::GroundTruth>(&truth_listener);
  }
  /// The plant starts its loop once "controller" reports READY: after this test's
  /// GroundTruth reader has matched (the plant writes GroundTruth only while read).
  void announce_ready() {
    for (int i = 0; i < 2000 && matched_count(truth_reader) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    REQUIRE(matched_count(truth_reader) > 0);
    idl::Heartbeat hb;
    hb.service("controller");
    hb.state(idl::SERVICE_STATE_READY);
    hb_writer->write(&hb);
  }

  TempDir dir;
  TransportOptions t;
  std::shared_ptr<spdlog::logger> log;
  StepMailbox<idl::JointMeasurement> measurements{128};
  StepMailbox<idl::GroundTruth> truths{128};
  TopicListener<idl::JointMeasurement> meas_listener;
  TopicListener<idl::GroundTruth> truth_listener;
  std::unique_ptr<Participant> controller;  // after the listeners: destroyed before them
  eprosima::fastdds::dds::DataWriter* cmd_writer = nullptr;
  eprosima::fastdds::dds::DataWriter* hb_writer = nullptr;
  eprosima::fastdds::dds::DataReader* truth_reader = nullptr;
};

}  // namespace

TEST_CASE("the plant rejects bad commands without disturbing the run", "[dds][plant]") {
  TempDir dir;
  TransportOptions t;
  t.domain_id = kDomain;
  t.qos_file = kSource + "/deploy/qos/ptsurg_qos.xml";
  t.profile = "ptsurg_test";
  auto log = make_logger("plant_test", "warn");

  const std::vector<std::string> argv = plant_argv(kDomain, t.qos_file);

  StepMailbox<idl::JointMeasurement> measurements(128);
  StepMailbox<idl::GroundTruth> truths(128);
  TopicListener<idl::JointMeasurement> meas_listener(
      topics::kJointMeasurement, log, nullptr,
      [&](const idl::JointMeasurement& m, const eprosima::fastdds::dds::SampleInfo&) { measurements.put(m.stamp().k(), m); });
  TopicListener<idl::GroundTruth> truth_listener(
      topics::kGroundTruth, log, nullptr,
      [&](const idl::GroundTruth& g, const eprosima::fastdds::dds::SampleInfo&) { truths.put(g.stamp().k(), g); });

  auto controller = std::make_unique<Participant>("ptsurg_test_controller", t, log);
  auto intruder = std::make_unique<Participant>("ptsurg_test_intruder", t, log);
  auto* cmd_writer = controller->writer<idl::ActuatorCommand>();
  auto* bad_writer = intruder->writer<idl::ActuatorCommand>();
  auto* hb_writer = controller->writer<idl::Heartbeat>();
  controller->reader<idl::JointMeasurement>(&meas_listener);
  auto* truth_reader = controller->reader<idl::GroundTruth>(&truth_listener);
  // The plant's JointMeasurement tap: every measurement again, in batches, with the
  // health of the plant's ActuatorCommand reader.
  std::mutex tap_mutex;
  std::vector<idl::JointMeasurementTap> taps;
  TopicListener<idl::JointMeasurementTap> tap_listener(
      topics::kJointMeasurementTap, log, nullptr,
      [&](const idl::JointMeasurementTap& b, const eprosima::fastdds::dds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(tap_mutex);
        taps.push_back(b);
      });
  controller->reader<idl::JointMeasurementTap>(&tap_listener);

  launcher::ChildProcess plant("plant", argv, dir.path / "plant.log");

  // Both writers must reach the plant before it starts (it starts on the heartbeat).
  // And GroundTruth is written only while read: its reader must have matched too.
  for (int i = 0; i < 2000 && (matched_count(cmd_writer) == 0 || matched_count(bad_writer) == 0 ||
                               matched_count(truth_reader) == 0);
       ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(matched_count(truth_reader) > 0);
  REQUIRE(matched_count(cmd_writer) > 0);
  REQUIRE(matched_count(bad_writer) > 0);

  idl::Heartbeat hb;
  hb.service("controller");
  hb.state(idl::SERVICE_STATE_READY);
  hb_writer->write(&hb);

  std::atomic<bool> never{false};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> u_s_reported(kSteps);  // JointMeasurement k: u_s[0] the plant took for step k - 1
  for (std::uint64_t k = 0; k < kSteps; ++k) {
    idl::JointMeasurement m;
    INFO("step " << k << "; plant log: " << launcher::tail_of(dir.path / "plant.log", 3));
    REQUIRE(measurements.wait_take(k, m, std::chrono::seconds(20), never));
    u_s_reported[k] = m.u_s_nm()[0];
    if (k == 10) {  // three bad samples for step 10 from another writer, then the good one
      idl::ActuatorCommand c = command(k);
      c.u_nm({nan, 0.0});
      bad_writer->write(&c);
      c = command(k);
      c.stamp().t_s(0.5);  // source time of another step
      bad_writer->write(&c);
      c = command(k);
      c.u_s_nm({13.0, 0.0});  // above u_max = 12 N m: not a saturated command
      bad_writer->write(&c);
      // Reliable: wait until the plant's reader holds all three before the good
      // command can overtake them on a loaded machine (a fixed sleep was flaky).
      REQUIRE(bad_writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)) ==
              eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    idl::ActuatorCommand c = command(k);
    if (k == 20) c.u_nm({nan, nan});        // the controller itself: non-finite
    if (k == 30) c.u_nm({1.0e6, 0.0});      // the controller itself: out of range
    cmd_writer->write(&c);
  }

  std::vector<idl::GroundTruth> g(kSteps);
  for (std::uint64_t k = 0; k < kSteps; ++k) {
    INFO("step " << k);
    REQUIRE(truths.wait_take(k, g[k], std::chrono::seconds(10), never));
  }
  const auto status = plant.wait_for(std::chrono::seconds(10));
  REQUIRE(status);
  CHECK(status->ok());

  for (std::uint64_t k = 0; k < kSteps; ++k) {
    INFO("step " << k);
    const bool held = k == 20 || k == 30;
    CHECK(g[k].command_held() == held);
    const double u_applied = 0.01 * static_cast<double>(held ? k - 1 : k);
    CHECK(g[k].force_nm()[0] == Approx(u_applied).margin(1e-15));
    CHECK(g[k].force_nm()[1] == Approx(-u_applied).margin(1e-15));
    CHECK(std::isfinite(g[k].theta_rad()[0]));
    CHECK(std::isfinite(g[k].theta_rad()[1]));
  }
  CHECK(g[9].commands_rejected() == 0);
  CHECK(g[10].commands_rejected() == 3);
  CHECK(g[19].commands_rejected() == 3);
  CHECK(g[20].commands_rejected() == 4);  // its own step's GroundTruth counts the controller's bad command
  CHECK(g[30].commands_rejected() == 5);
  CHECK(g[kSteps - 1].commands_rejected() == 5);
  const std::string plant_log = launcher::tail_of(dir.path / "plant.log", 200);
  CHECK(plant_log.find("u_nm is not finite") != std::string::npos);
  CHECK(plant_log.find("does not belong to step 10") != std::string::npos);
  CHECK(plant_log.find("exceeds the saturation level") != std::string::npos);
  CHECK(plant_log.find("beyond 1000 x u_max") != std::string::npos);
  CHECK(plant_log.find("2 steps held") != std::string::npos);

  // Each measurement reports the u_s of the command the plant took for the step
  // before (the estimator's input); for a held step, the last valid command's.
  CHECK(u_s_reported[0] == 0.0);
  for (std::uint64_t k = 1; k < kSteps; ++k) {
    INFO("measurement " << k);
    const std::uint64_t taken = (k - 1 == 20 || k - 1 == 30) ? k - 2 : k - 1;
    CHECK(u_s_reported[k] == Approx(0.01 * static_cast<double>(taken)).margin(1e-15));
  }

  // The tap carried every measurement in order, and its last batch the plant's
  // ActuatorCommand reader health: 5 invalid commands, none stale.
  std::lock_guard<std::mutex> lock(tap_mutex);
  std::vector<std::uint64_t> ks;
  for (const auto& b : taps) {
    CHECK(b.service() == "plant");
    for (const auto& m : b.samples()) ks.push_back(m.stamp().k());
  }
  REQUIRE(ks.size() == kSteps);
  for (std::uint64_t k = 0; k < kSteps; ++k) CHECK(ks[k] == k);
  REQUIRE(!taps.empty());
  REQUIRE(taps.back().readers().size() == 1);
  const idl::ReaderHealth& h = taps.back().readers()[0];
  CHECK(h.topic() == topics::kActuatorCommand);
  CHECK(h.rejected() == 5);
  CHECK(h.stale() == 0);
  CHECK(h.samples() == kSteps - 2);  // the two bad ones of the controller are not taken
}

TEST_CASE("a FaultCommand changes a channel profile at run time and a bad one is refused", "[dds][plant]") {
  constexpr int kFaultDomain = 51;
  PlantBus bus(kFaultDomain, "plant_fault_test");
  auto [dir, t, log, measurements, truths] = std::tie(bus.dir, bus.t, bus.log, bus.measurements, bus.truths);
  Participant console("ptsurg_test_drill", t, log);
  auto* fault_writer = console.writer<idl::FaultCommand>();
  auto* cmd_writer = bus.cmd_writer;

  launcher::ChildProcess plant("plant", plant_argv(kFaultDomain, t.qos_file), dir.path / "plant.log");
  for (int i = 0; i < 2000 && (matched_count(cmd_writer) == 0 || matched_count(fault_writer) == 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(matched_count(fault_writer) > 0);
  bus.announce_ready();

  auto fault = [](idl::FaultAction action, unsigned short joint, double offset) {
    idl::FaultCommand f;
    f.channel(idl::FAULT_CHANNEL_ACTUATOR_FAULT);
    f.joint(joint);
    f.action(action);
    f.profile().onset_s(0.0);
    f.profile().until_s(std::numeric_limits<double>::infinity());
    f.profile().offset(offset);
    f.issuer("test");
    return f;
  };
  std::atomic<bool> never{false};
  for (std::uint64_t k = 0; k < kSteps; ++k) {
    idl::JointMeasurement m;
    INFO("step " << k << "; plant log: " << launcher::tail_of(dir.path / "plant.log", 3));
    REQUIRE(measurements.wait_take(k, m, std::chrono::seconds(20), never));
    // Sent while the plant waits for command k: it takes effect at step k + 1.
    if (k == 5) {
      auto f = fault(idl::FAULT_ACTION_START, 0, 0.5);
      fault_writer->write(&f);
      idl::FaultCommand bad;  // a 5 s input delay is beyond what a channel accepts
      bad.channel(idl::FAULT_CHANNEL_INPUT_DELAY);
      bad.joint(1);
      bad.action(idl::FAULT_ACTION_START);
      bad.profile().until_s(std::numeric_limits<double>::infinity());
      bad.profile().offset(5.0);
      fault_writer->write(&bad);
    }
    if (k == 20) {
      auto f = fault(idl::FAULT_ACTION_STOP, 0, 0.0);
      fault_writer->write(&f);
    }
    if (k == 5 || k == 20) std::this_thread::sleep_for(std::chrono::milliseconds(200));
    idl::ActuatorCommand c = command(k);
    cmd_writer->write(&c);
  }
  // The FaultCommand is sent while the plant waits for command k and normally takes
  // effect at step k + 1; on a loaded machine its delivery may lag by a few steps,
  // so the test finds where the fault started and stopped and checks every step.
  std::vector<idl::GroundTruth> g(kSteps);
  for (std::uint64_t k = 0; k < kSteps; ++k) {
    INFO("step " << k);
    REQUIRE(truths.wait_take(k, g[k], std::chrono::seconds(10), never));
  }
  std::uint64_t start = kSteps, stop = kSteps;
  for (std::uint64_t k = 0; k < kSteps; ++k) {
    if (start == kSteps && g[k].f_a_nm()[0] == 0.5) start = k;
    if (start != kSteps && stop == kSteps && k > start && g[k].f_a_nm()[0] == 0.0) stop = k;
  }
  INFO("fault applied on steps [" << start << ", " << stop << ")");
  CHECK(start >= 6);
  CHECK(start <= 10);
  CHECK(stop >= 21);
  CHECK(stop <= 25);
  for (std::uint64_t k = 0; k < kSteps; ++k) {
    INFO("step " << k);
    const double expected = k >= start && k < stop ? 0.5 : 0.0;
    CHECK(g[k].f_a_nm()[0] == expected);
    CHECK(g[k].f_a_nm()[1] == 0.0);
    CHECK(g[k].tau_s()[1] == 0.0);  // the bad delay was not applied
    const double u = 0.01 * static_cast<double>(k);
    CHECK(g[k].force_nm()[0] == Approx(u + expected).margin(1e-15));
  }
  const auto status = plant.wait_for(std::chrono::seconds(10));
  REQUIRE(status);
  CHECK(status->ok());
  const std::string plant_log = launcher::tail_of(dir.path / "plant.log", 200);
  CHECK(plant_log.find("fault commands: 2 applied, 1 refused") != std::string::npos);
}

TEST_CASE("a SafetyCommand HOLD puts the plant on its hold law at the next step, and RESUME gives control back",
          "[dds][plant][hold]") {
  constexpr int kHoldDomain = 52;
  PlantBus bus(kHoldDomain, "plant_hold_test");
  auto [dir, t, log, measurements, truths] = std::tie(bus.dir, bus.t, bus.log, bus.measurements, bus.truths);
  auto supervisor = std::make_unique<Participant>("ptsurg_test_supervisor", t, log);
  auto* cmd_writer = bus.cmd_writer;
  auto* safety_writer = supervisor->writer<idl::SafetyCommand>();

  launcher::ChildProcess plant("plant", plant_argv(kHoldDomain, t.qos_file), dir.path / "plant.log");
  for (int i = 0; i < 2000 && (matched_count(cmd_writer) == 0 || matched_count(safety_writer) == 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(matched_count(safety_writer) > 0);
  bus.announce_ready();

  auto safety = [&](idl::SafetyAction a) {
    idl::SafetyCommand sc;
    sc.action(a);
    sc.alarm_id(0x1234abcd);
    sc.reason("test");
    safety_writer->write(&sc);
    REQUIRE(safety_writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)) ==
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  };
  std::atomic<bool> never{false};
  std::vector<idl::JointMeasurement> m(kSteps);
  for (std::uint64_t k = 0; k < kSteps; ++k) {
    INFO("step " << k << "; plant log: " << launcher::tail_of(dir.path / "plant.log", 3));
    REQUIRE(measurements.wait_take(k, m[k], std::chrono::seconds(20), never));
    if (k == 10) safety(idl::SAFETY_ACTION_HOLD);  // received during step 10
    if (k == 30) safety(idl::SAFETY_ACTION_RESUME);
    idl::ActuatorCommand c = command(k);
    cmd_writer->write(&c);
  }
  std::vector<idl::GroundTruth> g(kSteps);
  for (std::uint64_t k = 0; k < kSteps; ++k) REQUIRE(truths.wait_take(k, g[k], std::chrono::seconds(10), never));
  const auto status = plant.wait_for(std::chrono::seconds(10));
  REQUIRE(status);
  CHECK(status->ok());

  // The hold law: the nominal model's static force at the posture measured at step 11.
  const auto s = ptsurg::config::load_scenario(kSource + "/deploy/scenarios/step.yaml", {});
  const ptsurg::core::Vec2 posture = to_vec(m[11].y_rad());
  const ptsurg::core::Vec2 hold_force =
      ptsurg::core::model::RobotModel(s.robot).potential_force(posture).cwiseMax(-s.channels.u_max_nm).cwiseMin(s.channels.u_max_nm);
  // RESUME arrives while the held plant runs on at real-time pace: it takes effect
  // at the first step that starts after it.
  std::uint64_t resumed = 31;
  while (resumed < kSteps && m[resumed].mode() != idl::PLANT_MODE_RUN) ++resumed;
  REQUIRE(resumed < kSteps);
  for (std::uint64_t k = 0; k < kSteps; ++k) {
    INFO("step " << k);
    const bool held = k >= 11 && k < resumed;
    CHECK(m[k].mode() == (held ? idl::PLANT_MODE_HOLD_SUPERVISOR : idl::PLANT_MODE_RUN));
    CHECK(g[k].command_held() == held);
    if (held) {
      CHECK(g[k].force_nm()[0] == Approx(hold_force(0)).margin(1e-12));
      CHECK(g[k].force_nm()[1] == Approx(hold_force(1)).margin(1e-12));
      // The next measurement tells the estimator the hold command was applied, not
      // the controller's command it ignored.
      if (k + 1 < kSteps) {
        CHECK(m[k + 1].u_s_nm()[0] == Approx(hold_force(0)).margin(1e-12));
        CHECK(m[k + 1].u_s_nm()[1] == Approx(hold_force(1)).margin(1e-12));
      }
    } else {
      CHECK(g[k].force_nm()[0] == Approx(0.01 * static_cast<double>(k)).margin(1e-15));
    }
  }
  const std::string plant_log = launcher::tail_of(dir.path / "plant.log", 200);
  CHECK(plant_log.find("HOLD from supervisor (alarm 1234abcd)") != std::string::npos);
  CHECK(plant_log.find("RESUME by supervisor") != std::string::npos);
}

TEST_CASE("under lockstep, a command that does not come within the step timeout holds the plant, and a late one is "
          "dropped",
          "[dds][plant][hold]") {
  constexpr int kStallDomain = 53;
  PlantBus bus(kStallDomain, "plant_stall_test");
  auto [dir, t, log, measurements, truths] = std::tie(bus.dir, bus.t, bus.log, bus.measurements, bus.truths);
  std::vector<std::string> argv = plant_argv(kStallDomain, t.qos_file);
  const auto timeout = std::find(argv.begin(), argv.end(), "--step-timeout-s");
  REQUIRE(timeout + 1 < argv.end());
  *(timeout + 1) = "0.3";
  launcher::ChildProcess plant("plant", argv, dir.path / "plant.log");
  for (int i = 0; i < 2000 && matched_count(bus.cmd_writer) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(matched_count(bus.cmd_writer) > 0);
  bus.announce_ready();

  // Commands for steps 0..4; none for step 5 until the plant has held by itself,
  // then a late one for step 5; no more after it.
  std::atomic<bool> never{false};
  std::vector<idl::JointMeasurement> m(kSteps);
  for (std::uint64_t k = 0; k < 6; ++k) {
    INFO("step " << k << "; plant log: " << launcher::tail_of(dir.path / "plant.log", 3));
    REQUIRE(measurements.wait_take(k, m[k], std::chrono::seconds(20), never));
    if (k < 5) {
      idl::ActuatorCommand c = command(k);
      bus.cmd_writer->write(&c);
    }
  }
  REQUIRE(measurements.wait_take(6, m[6], std::chrono::seconds(20), never));  // after the 0.3 s timeout
  idl::ActuatorCommand late = command(5);
  bus.cmd_writer->write(&late);
  for (std::uint64_t k = 7; k < kSteps; ++k) {
    INFO("step " << k);
    REQUIRE(measurements.wait_take(k, m[k], std::chrono::seconds(20), never));  // the held plant runs on by itself
  }
  std::vector<idl::GroundTruth> g(kSteps);
  for (std::uint64_t k = 0; k < kSteps; ++k) REQUIRE(truths.wait_take(k, g[k], std::chrono::seconds(10), never));
  const auto status = plant.wait_for(std::chrono::seconds(10));
  REQUIRE(status);
  CHECK(status->ok());

  for (std::uint64_t k = 0; k < kSteps; ++k) {
    INFO("step " << k);
    CHECK(m[k].mode() == (k <= 5 ? idl::PLANT_MODE_RUN : idl::PLANT_MODE_HOLD_COMMAND_DEADLINE));
    CHECK(g[k].command_held() == (k >= 5));
  }
  // Step 5 ran on the hold law (the plant holds from the step whose command is
  // missing), not on the late command of step 5 (0.05 N m).
  CHECK(g[5].force_nm()[0] != Approx(0.05).margin(1e-9));
  CHECK(g[6].force_nm()[0] == Approx(g[5].force_nm()[0]).margin(1e-12));
  const std::string plant_log = launcher::tail_of(dir.path / "plant.log", 200);
  CHECK(plant_log.find("no command for step 5 within 0.3 s") != std::string::npos);
  CHECK(plant_log.find("1 safe holds (ended in HOLD)") != std::string::npos);
}
