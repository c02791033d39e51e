#pragma once
// The supervisor service (this part): it subscribes to every topic and
// counts, per topic, the samples, the samples its checks reject, DDS-reported
// lost samples, gaps in the step index k, requested-deadline misses (deadlines
// from the delay model, applied under the realtime clock) and liveliness
// changes. It also keeps its own heartbeat timeouts, since DDS deadline and
// liveliness do not see a writer that never published. Alarms (Alarm,
// SafetyCommand) come with the supervisor issue.
//
// Ends when the plant reports FINISHED / STOPPED / FAULT, or on SIGINT/SIGTERM.
// --report FILE writes the counters as JSON.
//
// Inputs:  every ptsurg topic
// Outputs: ptsurg/heartbeat; the report file

#include "services/common/service.hpp"
#include "services/common/topic_listener.hpp"

#include <map>
#include <memory>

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
  /// Step-index bookkeeping of one loop topic (listener thread only).
  struct StepTrack {
    std::int64_t last_k = -1;
    std::atomic<std::uint64_t> gaps{0};        ///< steps skipped (k jumped by more than 1)
    std::atomic<std::uint64_t> out_of_order{0};
  };
  struct Watch {
    std::string topic;
    std::unique_ptr<eprosima::fastdds::dds::DataReaderListener> listener;
    const TopicCounters* counters = nullptr;
    std::unique_ptr<StepTrack> steps;  ///< loop topics only
    dds::DataReader* reader = nullptr;
    /// Deadline misses when the plant finished: the silence after the last step is not a miss.
    std::atomic<std::int64_t> deadline_at_finish{-1};
  };
  struct ServiceSeen {
    idl::ServiceState state = idl::SERVICE_STATE_CONFIGURED;
    std::int64_t last_beat_ns = 0;
    std::uint64_t last_k = 0;
    bool stale_reported = false;
  };

  template <class T>
  void watch(const TopicTiming* timing, std::function<std::string(const T&)> check);
  std::string report_json() const;
  static std::uint64_t deadline_missed(const Watch& w);
  void snapshot_at_finish();
  void check_heartbeats(std::int64_t now_ns);

  std::string report_file_;
  double heartbeat_timeout_s_ = 1.0;
  std::vector<TopicTiming> timing_;
  std::vector<std::unique_ptr<Watch>> watches_;
  mutable std::mutex seen_mutex_;
  std::map<std::string, ServiceSeen> seen_;
  std::atomic<bool> plant_done_{false};
  std::uint64_t heartbeat_timeouts_ = 0;
};

}  // namespace ptsurg::services
