#include "services/supervisor/supervisor_service.hpp"

#include "services/common/clock.hpp"
#include "services/common/sample_checks.hpp"

#include <fmt/format.h>

#include <fstream>

namespace ptsurg::services {

void SupervisorService::add_options(CLI::App& app) {
  app.add_option("--report", report_file_, "Write the per-topic counters as JSON to FILE at the end")
      ->type_name("FILE");
  app.add_option("--heartbeat-timeout-s", heartbeat_timeout_s_,
                 "A service whose heartbeat is older than this is reported lost")
      ->check(CLI::Range(0.05, 3600.0));
}

void SupervisorService::configure() { timing_ = loop_timing(scenario(), options().qos_margin_s); }

template <class T>
void SupervisorService::watch(const TopicTiming* timing, std::function<std::string(const T&)> check) {
  auto w = std::make_unique<Watch>();
  w->topic = TopicTraits<T>::name;
  const bool stepped = TopicTraits<T>::kind == EndpointKind::kLoop;
  if (stepped) w->steps = std::make_unique<StepTrack>();
  StepTrack* track = w->steps.get();
  auto listener = std::make_unique<TopicListener<T>>(
      w->topic, logger(),
      [check, track](const T& sample, const dds::SampleInfo&) {
        std::string r = check ? check(sample) : std::string();
        if constexpr (TopicTraits<T>::kind == EndpointKind::kLoop) {
          if (r.empty() && track != nullptr) {
            const auto k = static_cast<std::int64_t>(sample.stamp().k());
            if (k <= track->last_k) {
              ++track->out_of_order;
            } else {
              if (k > track->last_k + 1) track->gaps += static_cast<std::uint64_t>(k - track->last_k - 1);
              track->last_k = k;
            }
          }
        }
        return r;
      },
      nullptr);
  w->counters = &listener->counters();
  w->reader = participant().reader<T>(listener.get(), timing, timing_policy());
  w->listener = std::move(listener);
  watches_.push_back(std::move(w));
}

void SupervisorService::activate() {
  const auto& s = scenario();
  const double dt = s.sim.dt_s;
  const core::Vec2 u_max = s.channels.u_max_nm;
  for (const auto& t : timing_)
    log().info("QoS {} ({})", describe(t), timing_policy().deadline ? "applied" : "lockstep: logged, not applied");
  watch<idl::JointMeasurement>(&timing_[0], [dt](const idl::JointMeasurement& m) { return check_measurement(m, dt); });
  watch<idl::StateEstimate>(&timing_[1], [dt](const idl::StateEstimate& e) { return check_estimate(e, dt); });
  watch<idl::ActuatorCommand>(&timing_[2],
                              [dt, u_max](const idl::ActuatorCommand& c) { return check_command(c, dt, u_max); });
  watch<idl::GroundTruth>(&timing_[3], [dt](const idl::GroundTruth& g) { return check_stamp(g.stamp(), dt); });
  watch<idl::ReferenceCommand>(nullptr, [dt](const idl::ReferenceCommand& r) { return check_reference(r, dt); });
  watch<idl::FaultCommand>(nullptr, nullptr);
  watch<idl::Alarm>(nullptr, nullptr);
  watch<idl::AlarmAck>(nullptr, nullptr);
  watch<idl::SafetyCommand>(nullptr, nullptr);
  watch<idl::Heartbeat>(nullptr, [this](const idl::Heartbeat& hb) {
    std::lock_guard<std::mutex> lock(seen_mutex_);
    ServiceSeen& seen = seen_[hb.service().to_string()];
    if (seen.state != hb.state() || seen.last_beat_ns == 0)
      log().info("{}: {}{}", hb.service().to_string(), to_string(hb.state()),
                 hb.detail().size() > 0 ? " (" + hb.detail().to_string() + ")" : "");
    if (seen.stale_reported) log().info("{}: heartbeat back", hb.service().to_string());
    seen.state = hb.state();
    seen.last_beat_ns = monotonic_ns();
    seen.last_k = hb.stamp().k();
    seen.stale_reported = false;
    if (hb.service().to_string() == "plant" &&
        (hb.state() == idl::SERVICE_STATE_FINISHED || hb.state() == idl::SERVICE_STATE_STOPPED ||
         hb.state() == idl::SERVICE_STATE_FAULT) &&
        !plant_done_.exchange(true))
      snapshot_at_finish();
    return std::string();
  });
}

std::vector<std::string> SupervisorService::unmatched() const {
  std::vector<std::string> missing;
  for (const auto& w : watches_)
    if (w->steps && matched_count(w->reader) == 0) missing.push_back(w->topic);
  return missing;
}

void SupervisorService::check_heartbeats(std::int64_t now_ns) {
  std::lock_guard<std::mutex> lock(seen_mutex_);
  for (auto& [name, s] : seen_) {
    const bool done = s.state == idl::SERVICE_STATE_FINISHED || s.state == idl::SERVICE_STATE_STOPPED;
    if (done || s.stale_reported) continue;
    if (static_cast<double>(now_ns - s.last_beat_ns) * 1e-9 > heartbeat_timeout_s_) {
      s.stale_reported = true;
      ++heartbeat_timeouts_;
      log().error("{}: no heartbeat for {:g} s (last state {}, step {})", name, heartbeat_timeout_s_,
                  to_string(s.state), s.last_k);
    }
  }
}

void SupervisorService::run() {
  set_state(idl::SERVICE_STATE_RUNNING);
  while (!stop_requested() && !plant_done_.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    check_heartbeats(monotonic_ns());
  }
  // Let the last samples of the other topics arrive.
  for (int i = 0; i < 10 && !stop_requested(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

void SupervisorService::snapshot_at_finish() {
  for (auto& w : watches_) w->deadline_at_finish = static_cast<std::int64_t>(w->counters->deadline_missed.load());
}

std::uint64_t SupervisorService::deadline_missed(const Watch& w) {
  const std::int64_t at_finish = w.deadline_at_finish.load();
  return at_finish >= 0 ? static_cast<std::uint64_t>(at_finish) : w.counters->deadline_missed.load();
}

std::string SupervisorService::report_json() const {
  std::string out = "{\n  \"topics\": {";
  bool first = true;
  for (const auto& wp : watches_) {
    const Watch& w = *wp;
    const TopicCounters& c = *w.counters;
    out += fmt::format(
        "{}\n    \"{}\": {{\"samples\": {}, \"rejected\": {}, \"lost\": {}, \"step_gaps\": {}, "
        "\"out_of_order\": {}, \"deadline_missed\": {}, \"liveliness_changes\": {}, \"incompatible_qos\": {}}}",
        first ? "" : ",", w.topic, c.samples.load(), c.rejected.load(), c.lost.load(),
        w.steps ? w.steps->gaps.load() : 0, w.steps ? w.steps->out_of_order.load() : 0, deadline_missed(w),
        c.liveliness_changes.load(), c.incompatible_qos.load());
    first = false;
  }
  out += "\n  },\n  \"services\": {";
  first = true;
  {
    std::lock_guard<std::mutex> lock(seen_mutex_);
    for (const auto& [name, s] : seen_) {
      out += fmt::format("{}\n    \"{}\": {{\"last_state\": \"{}\", \"last_step\": {}}}", first ? "" : ",", name,
                         to_string(s.state), s.last_k);
      first = false;
    }
  }
  out += fmt::format("\n  }},\n  \"heartbeat_timeouts\": {},\n  \"timing_qos_applied\": {}\n}}\n",
                     heartbeat_timeouts_, timing_policy().deadline ? "true" : "false");
  return out;
}

void SupervisorService::deactivate() {
  for (const auto& wp : watches_) {
    const Watch& w = *wp;
    const TopicCounters& c = *w.counters;
    if (c.samples.load() == 0 && c.rejected.load() == 0) continue;
    log().info("{}: {} samples, {} rejected, {} lost, {} step gaps, {} deadline misses, {} liveliness changes",
               w.topic, c.samples.load(), c.rejected.load(), c.lost.load(), w.steps ? w.steps->gaps.load() : 0,
               deadline_missed(w), c.liveliness_changes.load());
  }
  if (report_file_.empty()) return;
  std::ofstream f(report_file_);
  f << report_json();
  if (!f) log().error("could not write the report {}", report_file_);
}

int supervisor_main(int argc, char** argv) {
  SupervisorService service;
  return service.main(argc, argv);
}

}  // namespace ptsurg::services
