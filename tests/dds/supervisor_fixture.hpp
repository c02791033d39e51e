#pragma once
// Shared by the supervisor's DDS tests: a console the test plays (its own
// participant: every Alarm and SafetyCommand sample with its arrival time, the
// plant's mode; operator requests), and the four services as processes without
// the launcher, so that one can be killed and restarted.

#include "config/scenario_loader.hpp"
#include "services/common/clock.hpp"
#include "services/common/dds_participant.hpp"
#include "services/common/service.hpp"
#include "services/common/topic_listener.hpp"
#include "services/launcher/child_process.hpp"
#include "services/launcher/shm_cleanup.hpp"
#include "tests/dds/launch_fixture.hpp"

#include <catch2/catch.hpp>
#include <signal.h>

#include <fstream>
#include <mutex>
#include <thread>


namespace ptsurg::testing {

using namespace ptsurg::services;
namespace idl = ptsurg::idl;
namespace fs = std::filesystem;


inline const std::string kQosFile = kSourceDir + "/deploy/qos/ptsurg_qos.xml";
inline const std::string kFaultScenario = kSourceDir + "/deploy/scenarios/fault-resilience.yaml";
inline constexpr double kHeartbeatPeriod_s = 0.1;  // services/common/service.hpp

struct SeenAlarm {
  idl::Alarm alarm;
  std::int64_t at_ns = 0;
};

/// The test's console: every Alarm and SafetyCommand sample with its arrival time,
/// the plant's mode from JointMeasurement; sends operator requests.
class TestConsole {
 public:
  TestConsole(int domain, const std::string& name) : log_(make_logger(name, "warn")) {
    TransportOptions t;
    t.domain_id = domain;
    t.qos_file = kQosFile;
    t.profile = "ptsurg_test";
    participant_ = std::make_unique<Participant>(name, t, log_);
    alarms_l_ = std::make_unique<TopicListener<idl::Alarm>>(
        topics::kAlarm, log_, nullptr, [this](const idl::Alarm& a, const ptsurg::services::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex_);
          alarms_.push_back({a, monotonic_ns()});
        });
    alarm_reader_ = participant_->reader<idl::Alarm>(alarms_l_.get());
    safety_l_ = std::make_unique<TopicListener<idl::SafetyCommand>>(
        topics::kSafetyCommand, log_, nullptr, [this](const idl::SafetyCommand& c, const ptsurg::services::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex_);
          commands_.push_back({c, monotonic_ns()});
        });
    participant_->reader<idl::SafetyCommand>(safety_l_.get());
    meas_l_ = std::make_unique<TopicListener<idl::JointMeasurement>>(
        topics::kJointMeasurement, log_, nullptr, [this](const idl::JointMeasurement& m, const ptsurg::services::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex_);
          last_k_ = m.stamp().k();
          mode_ = m.mode();
          if (m.mode() != idl::PLANT_MODE_RUN && hold_ns_ == 0) {
            hold_ns_ = monotonic_ns();
            hold_mode_ = m.mode();
          }
        });
    participant_->reader<idl::JointMeasurement>(meas_l_.get());
    request_writer_ = participant_->writer<idl::AlarmAck>();
  }

  std::vector<SeenAlarm> alarms() {
    std::lock_guard<std::mutex> lock(mutex_);
    return alarms_;
  }
  std::vector<std::pair<idl::SafetyCommand, std::int64_t>> commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  std::uint64_t last_k() {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_k_;
  }
  idl::PlantMode mode() {
    std::lock_guard<std::mutex> lock(mutex_);
    return mode_;
  }
  std::int64_t hold_ns() {
    std::lock_guard<std::mutex> lock(mutex_);
    return hold_ns_;
  }
  /// The first sample satisfying `pred`, waiting up to `timeout_s`.
  template <class Pred>
  std::optional<SeenAlarm> wait_alarm(Pred pred, double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      for (const auto& a : alarms())
        if (pred(a.alarm)) return a;
      if (std::chrono::steady_clock::now() >= until) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  void request(idl::OperatorRequest r, std::uint32_t id) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (matched_count(request_writer_) == 0 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    idl::AlarmAck a;
    a.alarm_id(id);
    a.request(r);
    a.operator_id("surgeon-test");
    REQUIRE(publish(request_writer_, a, *log_));
  }
  ptsurg::services::dds::DataReader* alarm_reader() const { return alarm_reader_; }

 private:
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<TopicListener<idl::Alarm>> alarms_l_;
  std::unique_ptr<TopicListener<idl::SafetyCommand>> safety_l_;
  std::unique_ptr<TopicListener<idl::JointMeasurement>> meas_l_;
  std::unique_ptr<Participant> participant_;  // destroyed first: its readers call the listeners above
  ptsurg::services::dds::DataReader* alarm_reader_ = nullptr;
  ptsurg::services::dds::DataWriter* request_writer_ = nullptr;
  std::mutex mutex_;
  std::vector<SeenAlarm> alarms_;
  std::vector<std::pair<idl::SafetyCommand, std::int64_t>> commands_;
  std::uint64_t last_k_ = 0;
  std::int64_t hold_ns_ = 0;
  idl::PlantMode hold_mode_ = idl::PLANT_MODE_RUN;
  idl::PlantMode mode_ = idl::PLANT_MODE_RUN;
};

inline bool is(const idl::Alarm& a, const std::string& code, const std::string& channel) {
  return a.code_name().to_string() == code && a.channel().to_string() == channel;
}

/// The four services as processes, without the launcher (so that one can be killed
/// and restarted); stopped, and their shared memory removed, at scope exit.
class Services {
 public:
  Services(int domain, std::string scenario, std::vector<std::string> overrides, ClockMode clock, fs::path dir)
      : domain_(domain), scenario_(std::move(scenario)), overrides_(std::move(overrides)), clock_(clock),
        dir_(std::move(dir)) {}
  ~Services() {
    for (auto& [name, c] : children_) c->stop(std::chrono::milliseconds(3000));
    launcher::clean_zombie_shm("/dev/shm", std::chrono::seconds(0));
  }
  void start(const std::string& name, std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{std::string(PTSURG_TEST_SERVICE_DIR) + "/ptsurg-" + name, "--config", scenario_};
    for (const auto& s : overrides_) {
      argv.push_back("--set");
      argv.push_back(s);
    }
    for (const auto& a : std::vector<std::string>{"--domain", std::to_string(domain_), "--clock",
                                                  to_string(clock_), "--qos-file", kQosFile, "--profile",
                                                  "ptsurg_test", "--startup-timeout-s", "30", "--step-timeout-s",
                                                  "10", "--log-level", "info"})
      argv.push_back(a);
    if (name == "plant") {
      argv.push_back("--require");
      argv.push_back("estimator,controller,supervisor");
    }
    if (name == "supervisor") {
      argv.push_back("--journal");
      argv.push_back((dir_ / "alarms.sqlite").string());
    }
    argv.insert(argv.end(), extra.begin(), extra.end());
    const std::string log = name + "-" + std::to_string(++started_[name]) + ".log";
    children_[name] = std::make_unique<launcher::ChildProcess>(name, argv, dir_ / log);
  }
  void start_all() {
    for (const char* n : {"supervisor", "estimator", "controller", "plant"}) start(n);
  }
  launcher::ChildProcess& operator[](const std::string& name) { return *children_.at(name); }
  std::string log_tail(const std::string& name) {
    return launcher::tail_of(dir_ / (name + "-" + std::to_string(started_[name]) + ".log"), 8);
  }

 private:
  int domain_;
  std::string scenario_;
  std::vector<std::string> overrides_;
  ClockMode clock_;
  fs::path dir_;
  std::map<std::string, std::unique_ptr<launcher::ChildProcess>> children_;
  std::map<std::string, int> started_;
};

inline std::vector<std::string> fault_free_overrides() {
  std::vector<std::string> o;
  for (const char* key : {"actuator_fault_nm", "sensor_fault_rad"})
    for (int j = 0; j < 2; ++j)
      for (const char* field : {"offset", "amplitude"}) o.push_back(fmt::format("channels.{}[{}].{}=0", key, j, field));
  return o;
}

}  // namespace ptsurg::testing
