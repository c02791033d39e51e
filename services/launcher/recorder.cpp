#include "services/launcher/recorder.hpp"

#include "services/common/clock.hpp"

#include <unistd.h>

#include <algorithm>

namespace ptsurg::services::launcher {

std::size_t RecordProgress::min() const { return std::min({measurements, estimates, commands, truths}); }

template <class T>
void Recorder::record(StepRecord<T>& rec, const std::vector<T>& batch) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const T& sample : batch) {
    const auto k = sample.stamp().k();
    if (k >= rec.samples.size()) {
      ++rec.out_of_range;
      continue;
    }
    if (rec.present[k]) {
      ++rec.duplicates;
      continue;
    }
    rec.samples[k] = sample;
    rec.present[k] = 1;
    ++rec.count;
  }
}

template <class T>
void Recorder::record_tap(StepRecord<T>& rec) {
  // The loop's samples come in the services' taps (idl/tap.idl), not from the loop
  // topics themselves: the loop's hops carry no monitor traffic.
  using Tap = typename TapOf<T>::type;
  auto listener = std::make_unique<TopicListener<Tap>>(
      TopicTraits<Tap>::name, log_, nullptr,
      [this, &rec](const Tap& b, const dds::SampleInfo&) { record(rec, b.samples()); });
  loop_readers_.push_back(participant_->reader<Tap>(listener.get()));
  tap_listeners_.push_back(std::move(listener));
}

Recorder::Recorder(const TransportOptions& transport, std::size_t steps, std::shared_ptr<spdlog::logger> log)
    : log_(std::move(log)),
      meas_(std::make_unique<StepRecord<idl::JointMeasurement>>(steps)),
      est_(std::make_unique<StepRecord<idl::StateEstimate>>(steps)),
      cmd_(std::make_unique<StepRecord<idl::ActuatorCommand>>(steps)),
      truth_(std::make_unique<StepRecord<idl::GroundTruth>>(steps)) {
  participant_ = std::make_unique<Participant>("ptsurg_launcher", transport, log_);
  // The loop's samples come in the services' taps (idl/tap.idl), not from the loop
  // topics themselves: the loop's hops carry no monitor traffic.
  heartbeat_listener_ = std::make_unique<TopicListener<idl::Heartbeat>>(
      topics::kHeartbeat, log_, nullptr, [this](const idl::Heartbeat& hb, const dds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(mutex_);
        ServiceSeen& s = services_[hb.service().to_string()];
        s.state = hb.state();
        s.detail = hb.detail().to_string();
        s.pid = hb.pid();
        s.last_k = hb.stamp().k();
      });
  record_tap(*meas_);
  record_tap(*est_);
  record_tap(*cmd_);
  record_tap(*truth_);
  participant_->reader<idl::Heartbeat>(heartbeat_listener_.get());
  heartbeat_writer_ = participant_->writer<idl::Heartbeat>();
  announce(idl::SERVICE_STATE_ACTIVE);
}

Recorder::~Recorder() { stop(); }

void Recorder::stop() {
  if (!participant_) return;
  announce(idl::SERVICE_STATE_STOPPED);
  participant_.reset();  // deletes every entity: no callback runs after this
}

std::vector<std::string> Recorder::unmatched() const {
  std::vector<std::string> missing;
  for (auto* r : loop_readers_)
    if (matched_count(r) == 0) missing.push_back(r->get_topicdescription()->get_name());
  return missing;
}

std::map<std::string, ServiceSeen> Recorder::services() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return services_;
}

void Recorder::tick() {
  if (monotonic_ns() - last_beat_ns_ >= 100'000'000) announce(state_, detail_);
}

void Recorder::announce(idl::ServiceState state, const std::string& detail) {
  if (!participant_ || heartbeat_writer_ == nullptr) return;
  state_ = state;
  detail_ = detail;
  last_beat_ns_ = monotonic_ns();
  idl::Heartbeat hb;
  hb.service("launcher");
  hb.state(state);
  hb.detail(detail.substr(0, 255));
  hb.beat(++beat_);
  hb.pid(static_cast<std::uint32_t>(getpid()));
  hb.stamp().wall_ns(monotonic_ns());
  heartbeat_writer_->write(&hb);
}

RecordProgress Recorder::progress() const {
  std::lock_guard<std::mutex> lock(mutex_);
  RecordProgress p{meas_->count, est_->count, cmd_->count, truth_->count};
  p.last_estimate = !est_->present.empty() && est_->present.back();
  p.last_command = !cmd_->present.empty() && cmd_->present.back();
  return p;
}

}  // namespace ptsurg::services::launcher
