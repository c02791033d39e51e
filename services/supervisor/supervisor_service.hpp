#pragma once
// The supervisor service: the safety supervisor of core/safety, journaled
// (safety_journal/), on the bus. What the surgeon's console shows comes from here.
//
// It reads the loop from the services' loop taps (idl/tap.idl: every loop sample as
// written, in batches of 10 ms), not from the loop topics, so that the loop's own
// hops carry no monitor traffic. Per loop step k it feeds journal::JournaledSupervisor
// the samples of that step, exactly as core/sim/simulator.cpp does in one process:
// StateEstimate k (ξ̂, ξ̂_fs, f̂_a, e_y), ActuatorCommand k (r, u, saturation), the
// delays of GroundTruth k (the samples' age; simulation) and the per-topic
// deadline-miss and invalid-sample counters: a loop topic's deadline misses are
// those its consumers' readers report in their taps (the estimator's for
// JointMeasurement, the controller's for StateEstimate, the plant's for
// ActuatorCommand), its invalid samples those the consumers
// rejected plus those this supervisor's own checks reject. A step is processed
// when its estimate, command and truth are in, or when every one of those topics
// has either delivered it, moved past it or ended (its writer's last batch), or
// 50 ms (wall; 500 ms under lockstep) after its first sample. After the plant's
// FINISHED it goes on until every loop topic has ended (at most 2 s).
// Its time is the loop's, t_k = k·dt, so alarms carry the times `ptsurg sim`
// gives them. Between steps (a stalled lockstep loop, a dead plant) it steps
// every 10 ms at the last t_k with no samples, so that liveness keeps being
// watched: the silence of each service is measured in wall time, from its last
// heartbeat or its last loop sample, whichever is newer (a loaded host can delay a
// heartbeat thread while the loop itself runs on; a dead service sends neither).
// Under lockstep the service-lost timeout is at least 2 s (a paused host must not
// HOLD a deterministic run); under realtime it is the scenario's.
//
// Every alarm transition is journaled, then published on ptsurg/alarm (keyed by id,
// transient-local: a late console sees every alarm's state). On a high-priority
// loss of the controller or the estimator, or on repeated delay-bound violations,
// it journals and sends SafetyCommand HOLD (once per hold; the policy of when to hold
// and when to resume is core::loop::SafetyInterlock's). Operator requests come
// on ptsurg/alarm_ack: ACKNOWLEDGE an alarm, PAUSE_AUDIO, RESUME. RESUME is sent
// to the plant only when every alarm that calls for a hold is acknowledged and its
// condition is gone, the plant is held, and the controller is commanding again;
// otherwise a SafetyCommand NONE says why it was refused. A restarted supervisor
// with a hold-causing alarm still open sends HOLD again.
//
// On start it reloads the journal's open alarms (latched: core/safety/alarm_model.hpp)
// and publishes them again. A journal that cannot be opened or written raises the
// journal-failure alarm; the supervisor runs on in memory.
//
// It also counts, per topic, the samples, rejected samples, DDS-reported lost
// samples, step gaps, deadline misses and liveliness changes (--report FILE: JSON).
// It is READY as soon as its endpoints exist (it serves a console before the loop
// starts). Before the first loop sample its clock stays at t = 0: a service that
// dies then is alarmed, but one that never appears is named by the plant's and
// the launcher's start-up waits, not by a never-appeared alarm.
// Ends when the plant reports FINISHED / STOPPED / FAULT, or on SIGINT/SIGTERM.
//
// Inputs:  the four loop taps (ptsurg/tap/*) and every other ptsurg topic
// Outputs: ptsurg/alarm, ptsurg/safety_command, ptsurg/heartbeat; the journal; the report

#include "core/loop/safety_interlock.hpp"
#include "safety_journal/journaled_supervisor.hpp"
#include "services/common/service.hpp"
#include "services/common/topic_listener.hpp"

#include <array>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <optional>

namespace ptsurg::services {

class SupervisorService : public Service {
 public:
  SupervisorService() : Service("supervisor") {}

 protected:
  void add_options(CLI::App& app) override;
  void configure() override;
  void activate() override;
  std::vector<std::string> unmatched() const override;
  void run() override;
  void deactivate() override;

 private:
  /// Step-index bookkeeping of one loop topic, from its tap (listener thread only).
  struct StepTrack {
    std::int64_t last_k = -1;
    std::atomic<std::uint64_t> gaps{0};        ///< steps skipped (k jumped by more than 1)
    std::atomic<std::uint64_t> out_of_order{0};
    std::atomic<std::uint64_t> samples{0};     ///< loop samples in the batches taken
    std::atomic<std::uint64_t> rejected{0};    ///< of which failed this supervisor's checks
    std::int64_t last_batch = -1;
    std::atomic<std::uint64_t> batches_lost{0};  ///< gaps in the tap's batch numbers
    std::atomic<bool> ended{false};              ///< the writer's last batch has come
  };
  /// What the consumers of a loop topic report about it, summed over them.
  struct ConsumerHealth {
    std::uint64_t rejected = 0, stale = 0, lost = 0, deadline_missed = 0, liveliness_changes = 0;
  };
  struct Watch {
    std::string topic;      ///< the topic watched; for a loop topic, the loop topic
    std::string tap_topic;  ///< a loop topic's tap (the topic actually read)
    std::unique_ptr<eprosima::fastdds::dds::DataReaderListener> listener;
    const TopicCounters* counters = nullptr;  ///< the DDS reader's (the tap's, for a loop topic)
    std::unique_ptr<StepTrack> steps;  ///< loop topics only
    dds::DataReader* reader = nullptr;
    /// Deadline misses when the plant finished: the silence after the last step is not a miss.
    std::atomic<std::int64_t> deadline_at_finish{-1};
  };
  struct ServiceSeen {
    idl::ServiceState state = idl::SERVICE_STATE_CONFIGURED;
    std::int64_t last_beat_ns = 0;
    std::int64_t last_sample_ns = 0;  ///< its last loop sample: as good a sign of life as a heartbeat
    std::int64_t last_alive_ns() const { return std::max(last_beat_ns, last_sample_ns); }
    std::uint64_t last_k = 0;
  };
  /// The samples of one loop step, as they arrive.
  struct StepSamples {
    std::optional<idl::StateEstimate> estimate;
    std::optional<idl::ActuatorCommand> command;
    std::optional<idl::GroundTruth> truth;
    std::int64_t first_ns = 0;
  };

  template <class T>
  const TopicCounters* watch(const TopicTiming* timing, std::function<std::string(const T&)> check,
                             std::function<void(const T&)> handle = nullptr);
  /// Watches loop topic T through its tap: each sample of a batch is checked and
  /// handled as it was written; the batch's reader reports are kept. Returns the
  /// watch's step track.
  template <class T>
  const StepTrack* watch_loop(const TopicTiming& timing, const char* service,
                              std::function<std::string(const T&)> check, std::function<void(const T&)> handle);
  /// The sum of the consumers' reports on a loop topic.
  ConsumerHealth consumer_health(const std::string& topic) const;
  std::string report_json() const;
  static std::uint64_t deadline_missed(const Watch& w);
  void snapshot_at_finish();

  // ---- the safety supervisor (run thread) ----
  void process_ready_steps(std::int64_t now_ns);
  void process_step(std::uint64_t k, const StepSamples& s, std::int64_t now_ns);
  void tick(std::int64_t now_ns);
  /// Completes `in` with the topic health and heartbeats, steps at t_s_, publishes.
  void step_supervisor(core::safety::SupervisorInput& in, const idl::GroundTruth* truth, std::int64_t now_ns);
  void handle_request(const idl::AlarmAck& request);
  void publish(std::span<const core::safety::AlarmTransition> transitions);
  void command_plant(idl::SafetyAction action, core::safety::AlarmId cause, const std::string& reason,
                     const std::string& operator_id);
  std::vector<double> heartbeat_times(double t_s, std::int64_t now_ns);
  /// A loop sample from `service` arrived (listener threads).
  void alive(const char* service);
  /// ActuatorCommand samples arrived within the service timeout.
  bool controller_commanding(std::int64_t now_ns) const;

  std::string report_file_;
  std::string journal_file_ = "ptsurg-alarms.sqlite";
  std::vector<TopicTiming> timing_;
  std::vector<std::unique_ptr<Watch>> watches_;
  mutable std::mutex seen_mutex_;
  std::map<std::string, ServiceSeen> seen_;
  std::atomic<bool> plant_done_{false};
  std::uint64_t heartbeat_timeouts_ = 0;  ///< service_lost alarms raised
  double heartbeat_timeout_s_ = 0.3;

  std::unique_ptr<journal::JournaledSupervisor> safety_;
  std::vector<std::string> monitored_;  ///< services watched by heartbeat (SupervisorSetup::services)
  dds::DataWriter* alarm_writer_ = nullptr;
  dds::DataWriter* safety_writer_ = nullptr;
  const StepTrack* measurement_track_ = nullptr;
  const StepTrack* estimate_track_ = nullptr;
  const StepTrack* command_track_ = nullptr;
  const StepTrack* truth_track_ = nullptr;
  mutable std::mutex health_mutex_;
  /// loop topic -> reporting writer (its service's tap writer; a restarted service
  /// is a new one) -> its reader's counters, from the last tap received. The sum
  /// over writers never decreases: a dead incarnation's counts stay in it.
  using WriterKey = std::array<std::uint8_t, 16>;  ///< a tap writer's instance handle
  std::map<std::string, std::map<WriterKey, idl::ReaderHealth>> consumer_reports_;

  std::mutex inbox_mutex_;
  std::condition_variable inbox_cv_;
  std::map<std::uint64_t, StepSamples> pending_;  ///< by k, not yet processed
  /// Newest step delivered per topic (estimate, command, truth): a step older than
  /// all three is complete or never will be.
  std::optional<std::uint64_t> newest_estimate_, newest_command_, newest_truth_;
  std::deque<idl::AlarmAck> requests_;
  std::atomic<int> plant_mode_{idl::PLANT_MODE_RUN};

  std::optional<std::uint64_t> last_k_;  ///< last step processed (under inbox_mutex_)
  // run thread only
  double t_s_ = 0.0;
  std::int64_t last_step_ns_ = 0;
  std::vector<double> events_;  ///< the scenario's reference events
  std::size_t next_event_ = 0;
  std::optional<core::Vec2> last_r_;
  core::loop::SafetyInterlock interlock_;  ///< when to HOLD, when a RESUME may be granted
  std::vector<std::string> raised_json_;  ///< the report's "alarms": every raise, in order
  std::uint64_t current_k_ = 0;  ///< step of the samples being processed
  std::atomic<std::uint64_t> steps_late_{0};  ///< listener threads
  std::uint64_t steps_processed_ = 0, alarms_published_ = 0;
  std::uint64_t holds_sent_ = 0, resumes_sent_ = 0, requests_refused_ = 0;
};

}  // namespace ptsurg::services
