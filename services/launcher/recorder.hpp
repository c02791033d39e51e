#pragma once
// The launcher's own participant: it records every loop topic by step index (from
// the services' loop taps, idl/tap.idl: every sample as written, in batches),
// follows the services' heartbeats, and announces itself (service "launcher")
// so that the plant starts only once the recorder is listening.
//
// Inputs:  ptsurg/tap/joint_measurement, ptsurg/tap/state_estimate,
//          ptsurg/tap/actuator_command, ptsurg/tap/ground_truth, ptsurg/heartbeat
// Outputs: ptsurg/heartbeat (service "launcher")

#include "services/common/dds_participant.hpp"
#include "services/common/topic_listener.hpp"

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace ptsurg::services::launcher {

/// Samples of one topic by step index; a slot is filled at most once.
template <class T>
struct StepRecord {
  explicit StepRecord(std::size_t steps) : samples(steps), present(steps, 0) {}
  std::vector<T> samples;
  std::vector<char> present;
  std::size_t count = 0;
  std::size_t duplicates = 0;
  std::size_t out_of_range = 0;
};

struct ServiceSeen {
  idl::ServiceState state = idl::SERVICE_STATE_CONFIGURED;
  std::string detail;
  std::uint32_t pid = 0;
  std::uint64_t last_k = 0;
};

struct RecordProgress {
  std::size_t measurements = 0, estimates = 0, commands = 0, truths = 0;
  bool last_estimate = false, last_command = false;  ///< the run's final step has arrived
  std::size_t min() const;
};

class Recorder {
 public:
  Recorder(const TransportOptions& transport, std::size_t steps, std::shared_ptr<spdlog::logger> log);
  ~Recorder();

  /// Loop topics this recorder has no writer for yet.
  std::vector<std::string> unmatched() const;
  std::map<std::string, ServiceSeen> services() const;
  void announce(idl::ServiceState state, const std::string& detail = "");
  /// Repeats the last announcement if 100 ms have passed (the launcher's heartbeat).
  void tick();
  RecordProgress progress() const;

  // Valid once the run is over (no more samples arrive after stop()).
  void stop();
  const StepRecord<idl::JointMeasurement>& measurements() const { return *meas_; }
  const StepRecord<idl::StateEstimate>& estimates() const { return *est_; }
  const StepRecord<idl::ActuatorCommand>& commands() const { return *cmd_; }
  const StepRecord<idl::GroundTruth>& truths() const { return *truth_; }

 private:
  template <class T>
  void record(StepRecord<T>& rec, const std::vector<T>& batch);
  /// A reader of T's tap that records its batches into `rec`.
  template <class T>
  void record_tap(StepRecord<T>& rec);

  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<Participant> participant_;
  mutable std::mutex mutex_;
  std::unique_ptr<StepRecord<idl::JointMeasurement>> meas_;
  std::unique_ptr<StepRecord<idl::StateEstimate>> est_;
  std::unique_ptr<StepRecord<idl::ActuatorCommand>> cmd_;
  std::unique_ptr<StepRecord<idl::GroundTruth>> truth_;
  std::map<std::string, ServiceSeen> services_;

  std::vector<std::unique_ptr<dds::DataReaderListener>> tap_listeners_;
  std::unique_ptr<TopicListener<idl::Heartbeat>> heartbeat_listener_;
  std::vector<dds::DataReader*> loop_readers_;
  dds::DataWriter* heartbeat_writer_ = nullptr;
  std::uint64_t beat_ = 0;
  idl::ServiceState state_ = idl::SERVICE_STATE_CONFIGURED;
  std::string detail_;
  std::int64_t last_beat_ns_ = 0;
};

}  // namespace ptsurg::services::launcher
