#pragma once
// The writer's side of a loop tap (idl/tap.idl): the samples a service publishes
// on a loop topic, batched for the monitors (supervisor, recorder), so that the
// loop's own hops carry no monitor traffic (docs/performance.md, "The DDS loop").
//
//   LoopTap<idl::StateEstimate> tap(participant(), "estimator", timing_[1], timing_policy(), log());
//   tap.report(measurement_listener_->topic(), measurement_listener_->counters());
//   ...  publish(estimate_writer_, e, log()); tap.add(e);   // every step
//   ...  tap.finish();                                       // when the run ends
//   ...  tap.flush_if_due(monotonic_ns());                   // every few ms, e.g. from StepDriver::watch
//
// add() writes the batch once it holds `every` samples (one tap period of the
// loop); flush_if_due() writes it once its oldest sample is a tap period old, and
// a batch without samples after two periods without any write, so that the
// readers' health keeps flowing while the writer's input is silent; finish()
// writes the last batch (marked `last`) with the final reader health. Each batch
// carries the health of the readers given to report(): the consumer's view of the
// loop topics it reads. Not thread-safe: one thread at a time (the services call
// it under their StepDriver's mutex); no allocation after the first batch.

#include "services/common/clock.hpp"
#include "services/common/dds_participant.hpp"
#include "services/common/topic_listener.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace ptsurg::services {

/// The tap period: every sample reaches the monitors within it (plus transport).
inline constexpr double kTapPeriod_s = 0.01;

/// Steps per tap batch at control period dt_s: round(kTapPeriod_s / dt_s) in [1, kTapMaxSamples].
inline std::size_t tap_every(double dt_s) {
  const double n = std::round(kTapPeriod_s / dt_s);
  return static_cast<std::size_t>(std::clamp(n, 1.0, static_cast<double>(kTapMaxSamples)));
}

/// Copies a reader's counters into the wire form.
inline idl::ReaderHealth to_health(const std::string& topic, const TopicCounters& c) {
  idl::ReaderHealth h;
  h.topic(topic.substr(0, 40));
  h.samples(c.samples.load());
  h.rejected(c.rejected.load());
  h.stale(c.stale.load());
  h.lost(c.lost.load());
  h.deadline_missed(c.deadline_missed.load());
  h.liveliness_changes(c.liveliness_changes.load());
  return h;
}

template <class T>
class LoopTap {
 public:
  using Batch = typename TapOf<T>::type;

  /// The tap of the loop topic whose timing is `loop` (timing_qos.hpp): a batch every
  /// tap_every(loop.period_s) steps, offering the deadline of tap_timing() under
  /// `policy` (the monitors request it; never a lifespan).
  LoopTap(Participant& p, const std::string& service, const TopicTiming& loop, TimingPolicy policy,
          spdlog::logger& log)
      : every_(tap_every(loop.period_s)),
        timing_(tap_timing(loop, TopicTraits<Batch>::name, every_)),
        writer_(p.writer<Batch>(&timing_, TimingPolicy{policy.deadline, false})),
        log_(log) {
    batch_.service(service.substr(0, 16));
    batch_.samples().reserve(every_);
  }

  /// Reports this reader's counters in every batch (at most kTapMaxReaders).
  void report(const std::string& topic, const TopicCounters& counters) {
    if (readers_.size() < kTapMaxReaders) readers_.emplace_back(topic, &counters);
  }

  void add(const T& sample) {
    if (batch_.samples().empty()) oldest_ns_ = monotonic_ns();
    batch_.samples().push_back(sample);
    if (batch_.samples().size() >= every_) write(false);
  }

  /// Writes the batch if its oldest sample is a tap period old, or a batch without
  /// samples if nothing was written for two periods.
  void flush_if_due(std::int64_t now_ns) {
    if (finished_) return;
    constexpr auto period_ns = static_cast<std::int64_t>(kTapPeriod_s * 1e9);
    if (!batch_.samples().empty() ? now_ns - oldest_ns_ >= period_ns : now_ns - written_ns_ >= 2 * period_ns)
      write(false);
  }

  /// The run's last batch: what is left, and the readers' final health even if no
  /// sample is left (the last full batch may have gone out before the last input).
  void finish() {
    if (finished_) return;
    write(true);
    finished_ = true;
  }

  dds::DataWriter* writer() const { return writer_; }
  std::size_t every() const { return every_; }
  const TopicTiming& timing() const { return timing_; }

 private:
  void write(bool last) {
    batch_.last(last);
    batch_.readers().clear();
    for (const auto& [topic, counters] : readers_) batch_.readers().push_back(to_health(topic, *counters));
    publish(writer_, batch_, log_);
    batch_.batch(batch_.batch() + 1);
    batch_.samples().clear();
    written_ns_ = monotonic_ns();
  }

  std::size_t every_;
  TopicTiming timing_;
  dds::DataWriter* writer_;
  spdlog::logger& log_;
  Batch batch_;
  std::vector<std::pair<std::string, const TopicCounters*>> readers_;
  std::int64_t oldest_ns_ = 0;   ///< when the oldest sample of the batch was added
  std::int64_t written_ns_ = monotonic_ns();
  bool finished_ = false;
};

}  // namespace ptsurg::services
