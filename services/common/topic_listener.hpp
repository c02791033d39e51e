#pragma once
// A DataReaderListener that takes every sample, validates it and hands the good
// ones on; a bad one is dropped with a counter and a log line (style.md 9). It
// also counts what DDS reports about the topic: matches, requested-deadline
// misses, lost samples and liveliness changes (read by the supervisor).
//
// Validators return an empty string for a good sample, else the reason: a
// std::string (an invalid sample) or Verdict::stale(reason) (a valid sample that
// came too late or out of order: dropped too, but counted apart, since it says
// something about timing, not about the data).

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <spdlog/logger.h>

#include <atomic>
#include <cstdlib>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

namespace ptsurg::services {

/// A validator's answer: accept (empty reason), reject as invalid, or drop as stale.
struct Verdict {
  std::string reason;  ///< empty: the sample is good
  bool is_stale = false;
  Verdict() = default;
  Verdict(std::string r) : reason(std::move(r)) {}  // NOLINT: a reason alone is an invalid sample
  Verdict(const char* r) : reason(r) {}             // NOLINT
  static Verdict stale(std::string r) {
    Verdict v(std::move(r));
    v.is_stale = true;
    return v;
  }
  bool empty() const { return reason.empty(); }
};

/// What a reader has seen of its topic; every member is updated from DDS threads.
struct TopicCounters {
  std::atomic<std::uint64_t> samples{0};            ///< valid samples handed on
  std::atomic<std::uint64_t> rejected{0};           ///< dropped by the validator as invalid
  std::atomic<std::uint64_t> stale{0};              ///< dropped by the validator as late / out of order
  std::atomic<std::uint64_t> lost{0};               ///< SampleLostStatus (DDS)
  std::atomic<std::uint64_t> deadline_missed{0};    ///< RequestedDeadlineMissedStatus
  std::atomic<std::uint64_t> liveliness_changes{0}; ///< alive/not-alive transitions of writers
  std::atomic<std::int32_t> matched{0};             ///< writers matched right now
  std::atomic<std::uint64_t> incompatible_qos{0};
};

template <class T>
class TopicListener : public eprosima::fastdds::dds::DataReaderListener {
 public:
  using Validator = std::function<Verdict(const T&, const eprosima::fastdds::dds::SampleInfo&)>;
  using Handler = std::function<void(const T&, const eprosima::fastdds::dds::SampleInfo&)>;

  TopicListener(std::string topic, std::shared_ptr<spdlog::logger> log, Validator validate, Handler handle)
      : topic_(std::move(topic)), log_(std::move(log)), validate_(std::move(validate)), handle_(std::move(handle)) {}

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    std::lock_guard<std::mutex> lock(mutex_);  // DDS may call from more than one receive thread
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;  // instance state change (disposed / writer gone)
      // Nothing may escape into the middleware's thread (std::terminate): a sample
      // whose check or handling throws is dropped like an invalid one.
      Verdict verdict;
      try {
        if (validate_) verdict = validate_(sample_, info);
        if (verdict.empty()) {
          ++counters_.samples;
          if (handle_) handle_(sample_, info);
          continue;
        }
      } catch (const std::exception& e) {
        verdict = Verdict(std::string("handling it failed: ") + e.what());
      }
      const auto n = verdict.is_stale ? ++counters_.stale : ++counters_.rejected;
      if (n <= 20 || n % 1000 == 0)
        log_->warn("{}: dropped a {} sample ({}); {} dropped so far", topic_, verdict.is_stale ? "stale" : "bad",
                   verdict.reason, n);
    }
  }

  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& st) override {
    counters_.matched = st.current_count;
    log_->debug("{}: {} writer(s) matched", topic_, st.current_count);
  }

  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& st) override {
    counters_.deadline_missed += static_cast<std::uint64_t>(st.total_count_change);
  }

  void on_sample_lost(eprosima::fastdds::dds::DataReader*,
                      const eprosima::fastdds::dds::SampleLostStatus& st) override {
    counters_.lost += static_cast<std::uint64_t>(st.total_count_change);
  }

  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& st) override {
    const int changes = std::abs(st.alive_count_change) + std::abs(st.not_alive_count_change);
    counters_.liveliness_changes += static_cast<std::uint64_t>(changes);
    if (st.not_alive_count_change > 0) log_->warn("{}: a writer lost liveliness", topic_);
  }

  void on_requested_incompatible_qos(eprosima::fastdds::dds::DataReader*,
                                     const eprosima::fastdds::dds::RequestedIncompatibleQosStatus& st) override {
    ++counters_.incompatible_qos;
    log_->error("{}: a writer offers incompatible QoS (policy id {})", topic_, st.last_policy_id);
  }

  const TopicCounters& counters() const { return counters_; }
  const std::string& topic() const { return topic_; }

 private:
  std::string topic_;
  std::shared_ptr<spdlog::logger> log_;
  Validator validate_;
  Handler handle_;
  std::mutex mutex_;
  T sample_{};  // reused: take_next_sample deserialises into it
  TopicCounters counters_;
};

}  // namespace ptsurg::services
