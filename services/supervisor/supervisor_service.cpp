#include "services/supervisor/supervisor_service.hpp"

#include "services/common/authenticated_publisher.hpp"
#include "services/common/clock.hpp"
#include "services/common/loop_tap.hpp"
#include "services/common/sample_checks.hpp"
#include "core/sim/simulator.hpp"
#include "services/supervisor/alarm_sample.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include <fstream>
#include <limits>

namespace ptsurg::services {

namespace cs = core::safety;

namespace {

journal::SafetyAction to_journal(idl::SafetyAction a) {
  switch (a) {
    case idl::SAFETY_ACTION_RESUME: return journal::SafetyAction::kResume;
    case idl::SAFETY_ACTION_STOP: return journal::SafetyAction::kStop;
    default: return journal::SafetyAction::kHold;
  }
}

constexpr std::int64_t kStepWaitNs = 50'000'000;  ///< longest wait for the rest of a step's samples
constexpr std::int64_t kLockstepStepWaitNs = 500'000'000;  ///< the same under lockstep (determinism first)
constexpr std::int64_t kTickNs = 10'000'000;      ///< liveness check period without samples
constexpr std::size_t kMaxPending = 20'000;       ///< steps buffered (20 s at 1 kHz)
constexpr double kLockstepServiceTimeout_s = 2.0; ///< shortest service-lost timeout under lockstep
constexpr std::size_t kMaxReportedAlarms = 10'000; ///< raises listed in the report (the journal has all)

}  // namespace

void SupervisorService::add_options(CLI::App& app) {
  app.add_option("--report", report_file_, "Write the per-topic counters as JSON to FILE at the end")
      ->type_name("FILE");
  app.add_option("--journal", journal_file_,
                 "The alarm journal (SQLite, WAL); reloaded on start (default: ptsurg-alarms.sqlite)")
      ->type_name("FILE");
}

void SupervisorService::configure() {
  const auto& s = scenario();
  timing_ = loop_timing(s, options().qos_margin_s);
  cs::SupervisorSetup setup = core::sim::supervisor_setup(s);
  monitored_ = {"plant", "estimator", "controller"};
  setup.services = monitored_;
  cs::SafetyConfig safety = s.safety;
  if (options().clock == ClockMode::kLockstep && safety.services.heartbeat_timeout_s < kLockstepServiceTimeout_s) {
    // Lockstep runs as fast as the host allows: a loaded host can pause the whole
    // loop for a fraction of a second, and a false "service lost" would HOLD the
    // plant and break the run's equality with `ptsurg sim`.
    log().info("lockstep: a service is lost after {:g} s of silence (scenario: {:g} s, for realtime)",
               kLockstepServiceTimeout_s, safety.services.heartbeat_timeout_s);
    safety.services.heartbeat_timeout_s = kLockstepServiceTimeout_s;
  }
  heartbeat_timeout_s_ = safety.services.heartbeat_timeout_s;
  safety_ = std::make_unique<journal::JournaledSupervisor>(safety, setup, journal_file_, 0.0);
  if (safety_->journal_ok())
    log().info("alarm journal {}: {} alarm(s) reloaded", journal_file_, safety_->restored().size());
  else
    log().error("alarm journal {}: {}; alarms are kept in memory only", journal_file_, safety_->journal_error());
  events_ = s.reference.event_times();
}

template <class T>
const TopicCounters* SupervisorService::watch(const TopicTiming* timing, std::function<std::string(const T&)> check,
                                              std::function<void(const T&)> handle) {
  static_assert(TopicTraits<T>::kind != EndpointKind::kLoop, "loop topics are watched through their taps");
  auto w = std::make_unique<Watch>();
  w->topic = TopicTraits<T>::name;
  auto listener = std::make_unique<TopicListener<T>>(
      w->topic, logger(), [check](const T& sample, const dds::SampleInfo&) { return check ? check(sample) : std::string(); },
      [handle](const T& sample, const dds::SampleInfo&) {
        if (handle) handle(sample);
      });
  w->counters = &listener->counters();
  w->reader = participant().reader<T>(listener.get(), timing, timing_policy());
  w->listener = std::move(listener);
  watches_.push_back(std::move(w));
  return watches_.back()->counters;
}

template <class T>
const SupervisorService::StepTrack* SupervisorService::watch_loop(const TopicTiming& timing, const char* service,
                                                                  std::function<std::string(const T&)> check,
                                                                  std::function<void(const T&)> handle) {
  using Tap = typename TapOf<T>::type;
  auto w = std::make_unique<Watch>();
  w->topic = TopicTraits<T>::name;
  w->tap_topic = TopicTraits<Tap>::name;
  w->steps = std::make_unique<StepTrack>();
  StepTrack* track = w->steps.get();
  const std::string topic = w->topic;
  auto listener = std::make_unique<TopicListener<Tap>>(
      w->tap_topic, logger(),
      [service](const Tap& b, const dds::SampleInfo&) -> std::string {
        if (b.service().to_string() != service)
          return fmt::format("a tap from '{}', not from the {}", b.service().to_string(), service);
        return {};
      },
      [this, track, topic, check, handle](const Tap& b, const dds::SampleInfo& info) {
        const auto batch = static_cast<std::int64_t>(b.batch());
        if (batch > track->last_batch + 1) track->batches_lost += static_cast<std::uint64_t>(batch - track->last_batch - 1);
        track->last_batch = std::max(track->last_batch, batch);
        for (const T& sample : b.samples()) {
          // Each loop sample is checked as a loop reader checks it; a bad one is
          // dropped (and counted as an invalid sample of the loop topic).
          std::string r;
          try {
            r = check ? check(sample) : std::string();
          } catch (const std::exception& e) {
            r = std::string("checking it failed: ") + e.what();
          }
          if (!r.empty()) {
            const auto n = ++track->rejected;
            if (n <= 20 || n % 1000 == 0)
              log().warn("{}: dropped a sample of the tap ({}); {} dropped so far", topic, r, n);
            continue;
          }
          ++track->samples;
          const auto k = static_cast<std::int64_t>(sample.stamp().k());
          if (k <= track->last_k) {
            ++track->out_of_order;
          } else {
            if (k > track->last_k + 1) track->gaps += static_cast<std::uint64_t>(k - track->last_k - 1);
            track->last_k = k;
          }
          handle(sample);
        }
        {
          // Keyed by the tap's writer: a restarted consumer counts from 0 again, and
          // its predecessor's counts must not hide its first misses.
          WriterKey writer;
          const eprosima::fastrtps::rtps::octet* raw = info.publication_handle.value;
          std::copy(raw, raw + writer.size(), writer.begin());
          std::lock_guard<std::mutex> lock(health_mutex_);
          for (const idl::ReaderHealth& h : b.readers()) consumer_reports_[h.topic().to_string()][writer] = h;
        }
        if (b.last()) track->ended = true;
      });
  w->counters = &listener->counters();
  const TopicTiming tap = tap_timing(timing, w->tap_topic, tap_every(timing.period_s));
  TimingPolicy policy = timing_policy();
  policy.lifespan = false;  // a lifespan would discard batches not yet read
  log().info("QoS {} ({})", describe(tap), policy.deadline ? "deadline applied" : "lockstep: logged, not applied");
  w->reader = participant().reader<Tap>(listener.get(), &tap, policy);
  w->listener = std::move(listener);
  watches_.push_back(std::move(w));
  return watches_.back()->steps.get();
}

SupervisorService::ConsumerHealth SupervisorService::consumer_health(const std::string& topic) const {
  ConsumerHealth sum;
  std::lock_guard<std::mutex> lock(health_mutex_);
  const auto it = consumer_reports_.find(topic);
  if (it == consumer_reports_.end()) return sum;
  for (const auto& [service, h] : it->second) {
    sum.rejected += h.rejected();
    sum.stale += h.stale();
    sum.lost += h.lost();
    sum.deadline_missed += h.deadline_missed();
    sum.liveliness_changes += h.liveliness_changes();
  }
  return sum;
}

void SupervisorService::activate() {
  const auto& s = scenario();
  const double dt = s.sim.dt_s;
  const core::Vec2 u_max = s.channels.u_max_nm;
  for (const auto& t : timing_)
    log().info("QoS {} (the loop's; this supervisor reads the taps)", describe(t));
  alarm_writer_ = participant().writer<idl::Alarm>();
  safety_writer_ = participant().writer<idl::SafetyCommand>();

  auto into_step = [this](std::uint64_t k, auto&& store) {
    {
      std::lock_guard<std::mutex> lock(inbox_mutex_);
      if (last_k_ && k <= *last_k_) {
        ++steps_late_;
        return;
      }
      StepSamples& step = pending_[k];
      if (step.first_ns == 0) step.first_ns = monotonic_ns();
      store(step);
      auto newer = [k](std::optional<std::uint64_t>& newest) {
        if (!newest || k > *newest) newest = k;
      };
      if (step.estimate) newer(newest_estimate_);
      if (step.command) newer(newest_command_);
      if (step.truth) newer(newest_truth_);
      while (pending_.size() > kMaxPending) pending_.erase(pending_.begin());
    }
    inbox_cv_.notify_one();
  };
  const std::uint64_t steps = this->steps();
  auto in_run = [steps](std::uint64_t k, std::string reason) {
    if (reason.empty() && k >= steps) reason = fmt::format("step {} is beyond the run's {} steps", k, steps);
    return reason;
  };
  watches_.reserve(16);  // a listener may look at watches_ while the next reader is created
  measurement_track_ = watch_loop<idl::JointMeasurement>(
      timing_[0], "plant",
      [dt, in_run](const idl::JointMeasurement& m) { return in_run(m.stamp().k(), check_measurement(m, dt)); },
      [this](const idl::JointMeasurement& m) {
        plant_mode_ = static_cast<int>(m.mode());
        alive("plant");
      });
  estimate_track_ = watch_loop<idl::StateEstimate>(
      timing_[1], "estimator",
      [dt, in_run](const idl::StateEstimate& e) { return in_run(e.stamp().k(), check_estimate(e, dt)); },
      [this, into_step](const idl::StateEstimate& e) {
        alive("estimator");
        into_step(e.stamp().k(), [&e](StepSamples& st) { st.estimate = e; });
      });
  command_track_ = watch_loop<idl::ActuatorCommand>(
      timing_[2], "controller",
      [dt, u_max, in_run](const idl::ActuatorCommand& c) { return in_run(c.stamp().k(), check_command(c, dt, u_max)); },
      [this, into_step](const idl::ActuatorCommand& c) {
        alive("controller");
        into_step(c.stamp().k(), [&c](StepSamples& st) { st.command = c; });
      });
  truth_track_ = watch_loop<idl::GroundTruth>(
      timing_[3], "plant",
      [dt, in_run](const idl::GroundTruth& g) { return in_run(g.stamp().k(), check_stamp(g.stamp(), dt)); },
      [into_step](const idl::GroundTruth& g) { into_step(g.stamp().k(), [&g](StepSamples& st) { st.truth = g; }); });
  watch<idl::ReferenceCommand>(nullptr, [dt](const idl::ReferenceCommand& r) { return check_reference(r, dt); });
  watch<idl::FaultCommand>(nullptr, nullptr);
  watch<idl::AlarmAck>(nullptr, [](const idl::AlarmAck& r) { return check_request(r); },
                       [this](const idl::AlarmAck& r) {
                         {
                           std::lock_guard<std::mutex> lock(inbox_mutex_);
                           requests_.push_back(r);
                         }
                         inbox_cv_.notify_one();
                       });
  watch<idl::SafetyCommand>(nullptr, nullptr);
  watch<idl::Heartbeat>(nullptr, [this](const idl::Heartbeat& hb) {
    std::lock_guard<std::mutex> lock(seen_mutex_);
    ServiceSeen& seen = seen_[hb.service().to_string()];
    if (seen.state != hb.state() || seen.last_beat_ns == 0)
      log().info("{}: {}{}", hb.service().to_string(), to_string(hb.state()),
                 hb.detail().size() > 0 ? " (" + hb.detail().to_string() + ")" : "");
    seen.state = hb.state();
    seen.last_beat_ns = monotonic_ns();
    seen.last_k = hb.stamp().k();
    if (hb.service().to_string() == "plant" &&
        (hb.state() == idl::SERVICE_STATE_FINISHED || hb.state() == idl::SERVICE_STATE_STOPPED ||
         hb.state() == idl::SERVICE_STATE_FAULT) &&
        !plant_done_.exchange(true))
      snapshot_at_finish();
    return std::string();
  });

  // Alarms that were open when the last supervisor stopped: published again.
  publish(safety_->restored());
  // A hold-causing alarm still open from before the restart: the HOLD may never
  // have gone out. Holding again is the safe side (the plant ignores a second one).
  if (const auto hold = interlock_.on_restore(safety_->supervisor().model().alarms()))
    command_plant(idl::SAFETY_ACTION_HOLD, hold->cause, hold->reason, "");
}

std::vector<std::string> SupervisorService::unmatched() const {
  // Ready as soon as its endpoints exist: the supervisor must serve the console
  // (alarms, acknowledgements) whether or not the loop's services are up; a
  // missing one is what its alarms are for. Late-matched loop readers still get
  // the samples (transient-local, 1 s of history).
  return {};
}

std::vector<double> SupervisorService::heartbeat_times(double t_s, std::int64_t now_ns) {
  // The supervisor's clock is the loop's (t_k); a silence is wall time. A heartbeat
  // `silence` seconds ago is at t_s − silence in the supervisor's frame.
  std::vector<double> times(monitored_.size(), std::numeric_limits<double>::quiet_NaN());
  std::lock_guard<std::mutex> lock(seen_mutex_);
  for (std::size_t i = 0; i < monitored_.size(); ++i) {
    const auto it = seen_.find(monitored_[i]);
    if (it == seen_.end()) continue;
    const ServiceSeen& seen = it->second;
    const bool done = seen.state == idl::SERVICE_STATE_FINISHED || seen.state == idl::SERVICE_STATE_STOPPED;
    if (seen.last_alive_ns() == 0) continue;  // never heard of
    times[i] = done ? t_s : t_s - static_cast<double>(now_ns - seen.last_alive_ns()) * 1e-9;
  }
  return times;
}

bool SupervisorService::controller_commanding(std::int64_t now_ns) const {
  std::lock_guard<std::mutex> lock(seen_mutex_);
  const auto it = seen_.find("controller");
  return it != seen_.end() && it->second.last_sample_ns != 0 &&
         static_cast<double>(now_ns - it->second.last_sample_ns) * 1e-9 <= heartbeat_timeout_s_;
}

void SupervisorService::alive(const char* service) {
  const std::int64_t now = monotonic_ns();
  std::lock_guard<std::mutex> lock(seen_mutex_);
  seen_[service].last_sample_ns = now;
}

void SupervisorService::process_ready_steps(std::int64_t now_ns) {
  std::vector<std::pair<std::uint64_t, StepSamples>> ready;
  {
    std::lock_guard<std::mutex> lock(inbox_mutex_);
    const bool truth_published = watches_.size() > 3 && watches_[3]->counters->matched.load() > 0;
    const std::int64_t wait_ns = options().clock == ClockMode::kLockstep ? kLockstepStepWaitNs : kStepWaitNs;
    // A topic has moved past step k, or ended (its writer's last batch came):
    // nothing more of step k will come on it.
    auto past = [](const std::optional<std::uint64_t>& newest, std::uint64_t k, const StepTrack* track) {
      return (newest && *newest > k) || track->ended.load();
    };
    while (!pending_.empty()) {
      auto it = pending_.begin();
      const std::uint64_t k = it->first;
      const StepSamples& st = it->second;
      const bool complete = st.estimate && st.command && (st.truth || !truth_published);
      // Every topic has delivered step k or moved past it: nothing more will come.
      const bool settled = (st.estimate || past(newest_estimate_, k, estimate_track_)) &&
                           (st.command || past(newest_command_, k, command_track_)) &&
                           (st.truth || !truth_published || past(newest_truth_, k, truth_track_));
      if (!complete && !settled && now_ns - st.first_ns < wait_ns) break;
      last_k_ = it->first;
      ready.emplace_back(it->first, std::move(it->second));
      pending_.erase(it);
    }
  }
  for (const auto& [k, st] : ready) process_step(k, st, now_ns);
}

void SupervisorService::process_step(std::uint64_t k, const StepSamples& st, std::int64_t now_ns) {
  const double dt = scenario().sim.dt_s;
  const double t = static_cast<double>(k) * dt;
  cs::SupervisorInput in;
  if (st.estimate) {
    const idl::StateEstimate& e = *st.estimate;
    in.has_estimate = true;
    in.xi_hat = to_vec(e.xi_hat());
    in.fs_hat = to_vec(e.fs_hat_rad());
    in.fa_hat = to_vec(e.fa_hat_nm());
    in.e_y = to_vec(e.e_y_rad());
  }
  bool operator_step = false;
  if (st.command) {
    const idl::ActuatorCommand& c = *st.command;
    in.has_reference = true;
    in.r_rad = to_vec(c.r_rad());
    in.has_command = true;
    in.u_nm = to_vec(c.u_nm());
    in.saturated = c.saturated();
    // A setpoint changed by an operator (ReferenceCommand) is a step too; a smooth
    // reference moves far less than 1 mrad per period.
    operator_step = last_r_ && (in.r_rad - *last_r_).cwiseAbs().maxCoeff() > 1e-3;
    last_r_ = in.r_rad;
  }
  while (next_event_ < events_.size() && events_[next_event_] <= t + 0.5 * dt) {
    ++next_event_;
    in.reference_step = true;
  }
  in.reference_step = in.reference_step || operator_step;
  in.timebase_restart = k == 0;
  t_s_ = std::max(t_s_, t);
  current_k_ = k;
  step_supervisor(in, st.truth ? &*st.truth : nullptr, now_ns);
  ++steps_processed_;
  last_step_ns_ = now_ns;
}

void SupervisorService::tick(std::int64_t now_ns) {
  if (now_ns - last_step_ns_ < kTickNs) return;
  last_step_ns_ = now_ns;
  cs::SupervisorInput in;
  step_supervisor(in, nullptr, now_ns);
}

void SupervisorService::step_supervisor(cs::SupervisorInput& in, const idl::GroundTruth* truth, std::int64_t now_ns) {
  // Topic health in SupervisorSetup::topics order (core::sim::supervisor_setup): the
  // sample age is the simulated delay of this step, if GroundTruth says it.
  // Deadline misses and rejected samples as the consumers see them, plus the
  // samples of the taps that fail this supervisor's own checks.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ConsumerHealth meas = consumer_health(topics::kJointMeasurement);
  const ConsumerHealth cmd = consumer_health(topics::kActuatorCommand);
  const ConsumerHealth est = consumer_health(topics::kStateEstimate);
  const cs::TopicHealth health[] = {
      {truth ? to_vec(truth->h_s()).maxCoeff() : nan, meas.deadline_missed,
       meas.rejected + measurement_track_->rejected.load()},
      {truth ? to_vec(truth->tau_s()).maxCoeff() : nan, cmd.deadline_missed,
       cmd.rejected + command_track_->rejected.load()},
      {nan, est.deadline_missed, est.rejected + estimate_track_->rejected.load()}};
  in.topics = health;
  // The plant's newest reported mode (its measurement tap; at most one tap batch
  // behind the step processed): while held, the hold's consequences raise nothing.
  in.plant_held = plant_mode_.load() != idl::PLANT_MODE_RUN;
  const std::vector<double> beats = heartbeat_times(t_s_, now_ns);
  in.heartbeat_s = beats;
  publish(safety_->step(in, t_s_));
}

void SupervisorService::publish(std::span<const cs::AlarmTransition> transitions) {
  // A copy: a HOLD below journals a command, which reuses the supervisor's
  // transition buffer that `transitions` may point into.
  const std::vector<cs::AlarmTransition> batch(transitions.begin(), transitions.end());
  for (const cs::AlarmTransition& tr : batch) {
    const cs::Alarm& a = tr.alarm;
    idl::Alarm sample = to_sample(tr, current_k_);
    services::publish(alarm_writer_, sample, log());
    ++alarms_published_;
    if (tr.what == cs::TransitionKind::kRaised && a.code == cs::ConditionCode::kServiceLost) ++heartbeat_timeouts_;
    const bool loud = a.priority == cs::Priority::kHigh && tr.what == cs::TransitionKind::kRaised;
    log().log(loud ? spdlog::level::err : spdlog::level::info, "alarm {:08x} {} {} [{} priority, {}]: {}", a.id,
              cs::to_string(tr.what), cs::to_string(a.code), cs::to_string(a.priority), cs::to_string(a.state),
              a.message.view());
    if ((tr.what == cs::TransitionKind::kRaised || tr.what == cs::TransitionKind::kRestored) &&
        raised_json_.size() < kMaxReportedAlarms)
      raised_json_.push_back(fmt::format(
          "{{\"t_s\": {}, \"event\": \"{}\", \"id\": \"{:08x}\", \"code\": \"{}\", \"channel\": \"{}\", "
          "\"priority\": \"{}\", \"onset_s\": {}}}",
          tr.t_s, cs::to_string(tr.what), a.id, cs::to_string(a.code), a.channel.view(), cs::to_string(a.priority),
          std::isfinite(a.onset_s) ? fmt::format("{}", a.onset_s) : "null"));
    if (const auto hold = interlock_.on_transitions(std::span(&tr, 1)))
      command_plant(idl::SAFETY_ACTION_HOLD, hold->cause, hold->reason, "");
  }
}

void SupervisorService::command_plant(idl::SafetyAction action, cs::AlarmId cause, const std::string& reason,
                                      const std::string& operator_id) {
  std::span<const cs::AlarmTransition> journal_failure;
  if (action != idl::SAFETY_ACTION_NONE)
    journal_failure = safety_->command(to_journal(action), cause, t_s_, reason, operator_id);
  idl::SafetyCommand sc;
  sc.stamp().k(current_k_);
  sc.stamp().t_s(t_s_);
  sc.stamp().wall_ns(monotonic_ns());
  sc.action(action);
  sc.alarm_id(cause);
  sc.operator_id(operator_id.substr(0, 64));
  sc.reason(reason.substr(0, 256));
  const bool sent = services::publish(safety_writer_, sc, log());
  if (action == idl::SAFETY_ACTION_HOLD && !sent) interlock_.hold_not_sent();  // retried on the next hold alarm raise
  if (action == idl::SAFETY_ACTION_HOLD) ++holds_sent_;
  if (action == idl::SAFETY_ACTION_RESUME) ++resumes_sent_;
  log().warn("safety command {} (alarm {:08x}{}): {}",
             action == idl::SAFETY_ACTION_HOLD     ? "HOLD"
             : action == idl::SAFETY_ACTION_RESUME ? "RESUME"
             : action == idl::SAFETY_ACTION_STOP   ? "STOP"
                                                   : "NONE",
             cause, operator_id.empty() ? "" : ", by " + operator_id, reason);
  publish(journal_failure);
}

void SupervisorService::handle_request(const idl::AlarmAck& r) {
  // The operator's free text, then (secured) the authenticated identity behind the request,
  // which is what the journal records: only the console identity may publish AlarmAck.
  const std::string who = r.operator_id().to_string() + authenticated_publisher(participant(), topics::kAlarmAck);
  switch (r.request()) {
    case idl::OPERATOR_REQUEST_ACKNOWLEDGE: {
      const auto tr = safety_->acknowledge(r.alarm_id(), t_s_, who);
      if (tr.empty()) log().warn("{}: acknowledge {:08x}: no open alarm with this id", who, r.alarm_id());
      publish(tr);
      break;
    }
    case idl::OPERATOR_REQUEST_PAUSE_AUDIO: {
      const auto tr = safety_->pause_audio(t_s_, who);
      publish(tr);
      break;
    }
    case idl::OPERATOR_REQUEST_RESUME: {
      // The rule is core::loop::SafetyInterlock's; the plant may have held itself on
      // a missed command deadline before any alarm (hence its reported mode).
      const core::loop::ResumeDecision d =
          interlock_.resume(safety_->supervisor().model().alarms(), plant_mode_.load() != idl::PLANT_MODE_RUN,
                            controller_commanding(monotonic_ns()), heartbeat_timeout_s_);
      if (!d.granted) {
        ++requests_refused_;
        command_plant(idl::SAFETY_ACTION_NONE, 0, d.refusal, who);
      } else {
        command_plant(idl::SAFETY_ACTION_RESUME, 0, "resumed by the operator", who);
      }
      break;
    }
  }
}

void SupervisorService::run() {
  set_state(idl::SERVICE_STATE_RUNNING);
  last_step_ns_ = monotonic_ns();
  auto drain_requests = [this] {
    std::deque<idl::AlarmAck> requests;
    {
      std::lock_guard<std::mutex> lock(inbox_mutex_);
      requests.swap(requests_);
    }
    for (const auto& r : requests) handle_request(r);
  };
  while (!stop_requested() && !plant_done_.load()) {
    {
      std::unique_lock<std::mutex> lock(inbox_mutex_);
      inbox_cv_.wait_for(lock, std::chrono::milliseconds(5));
    }
    const std::int64_t now = monotonic_ns();
    process_ready_steps(now);
    drain_requests();
    tick(now);
  }
  // The plant has finished: the estimator's and the controller's last batches may
  // still be on their way (they come from other writers). Process until every
  // loop topic has ended and no step is pending, or for at most 2 s.
  const std::int64_t until = monotonic_ns() + 2'000'000'000;
  for (;;) {
    process_ready_steps(monotonic_ns());
    drain_requests();
    bool pending = false;
    {
      std::lock_guard<std::mutex> lock(inbox_mutex_);
      pending = !pending_.empty();
    }
    const bool ended = estimate_track_->ended && command_track_->ended && truth_track_->ended;
    if ((ended && !pending) || stop_requested() || monotonic_ns() >= until) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  process_ready_steps(std::numeric_limits<std::int64_t>::max());  // whatever is left, as it is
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
    if (w.steps) {
      // A loop topic: its samples from the tap; rejected (invalid), stale and lost
      // samples, deadline misses and liveliness changes as its consumers' readers
      // report them; the tap's samples that failed this supervisor's own checks
      // (rejected_in_tap: a bad sample is usually in both); and the tap's own health.
      const StepTrack& st = *w.steps;
      const ConsumerHealth h = consumer_health(w.topic);
      out += fmt::format(
          "{}\n    \"{}\": {{\"samples\": {}, \"rejected\": {}, \"rejected_in_tap\": {}, \"stale\": {}, \"lost\": {}, \"step_gaps\": {}, "
          "\"out_of_order\": {}, \"deadline_missed\": {}, \"liveliness_changes\": {}, "
          "\"tap\": {{\"topic\": \"{}\", \"batches\": {}, \"batches_lost\": {}, \"rejected\": {}, \"lost\": {}, "
          "\"deadline_missed\": {}, \"incompatible_qos\": {}}}}}",
          first ? "" : ",", w.topic, st.samples.load(), h.rejected, st.rejected.load(), h.stale, h.lost, st.gaps.load(),
          st.out_of_order.load(), h.deadline_missed, h.liveliness_changes, w.tap_topic, c.samples.load(),
          st.batches_lost.load(), c.rejected.load(), c.lost.load(), deadline_missed(w), c.incompatible_qos.load());
    } else {
      out += fmt::format(
          "{}\n    \"{}\": {{\"samples\": {}, \"rejected\": {}, \"lost\": {}, \"deadline_missed\": {}, "
          "\"liveliness_changes\": {}, \"incompatible_qos\": {}}}",
          first ? "" : ",", w.topic, c.samples.load(), c.rejected.load(), c.lost.load(), deadline_missed(w),
          c.liveliness_changes.load(), c.incompatible_qos.load());
    }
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
  out += fmt::format(
      "\n  }},\n  \"heartbeat_timeouts\": {},\n  \"timing_qos_applied\": {},\n"
      "  \"safety\": {{\"steps_processed\": {}, \"steps_late\": {}, \"alarm_samples\": {}, \"holds_sent\": {}, "
      "\"resumes_sent\": {}, \"requests_refused\": {}, \"journal\": \"{}\", \"journal_ok\": {}}},\n"
      "  \"alarms\": [{}]\n}}\n",
      heartbeat_timeouts_, timing_policy().deadline ? "true" : "false", steps_processed_, steps_late_.load(),
      alarms_published_, holds_sent_, resumes_sent_, requests_refused_, journal_file_,
      safety_->journal_ok() ? "true" : "false", fmt::join(raised_json_, ",\n    "));
  return out;
}

void SupervisorService::deactivate() {
  for (const auto& wp : watches_) {
    const Watch& w = *wp;
    const TopicCounters& c = *w.counters;
    if (c.samples.load() == 0 && c.rejected.load() == 0) continue;
    if (w.steps) {
      const ConsumerHealth h = consumer_health(w.topic);
      log().info("{} (from {}: {} batches, {} lost): {} samples, {} rejected here, {} step gaps; its consumers "
                 "report {} rejected, {} stale, {} lost, {} deadline misses, {} liveliness changes",
                 w.topic, w.tap_topic, c.samples.load(), w.steps->batches_lost.load(), w.steps->samples.load(),
                 w.steps->rejected.load(), w.steps->gaps.load(), h.rejected, h.stale, h.lost, h.deadline_missed,
                 h.liveliness_changes);
    } else {
      log().info("{}: {} samples, {} rejected, {} lost, {} deadline misses, {} liveliness changes", w.topic,
                 c.samples.load(), c.rejected.load(), c.lost.load(), deadline_missed(w), c.liveliness_changes.load());
    }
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
