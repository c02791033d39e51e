#include "core/safety/supervisor.hpp"

#include <algorithm>
#include <cmath>

namespace ptsurg::core::safety {

namespace {

std::vector<std::string> invalid_sources(const std::vector<TimedTopic>& topics) {
  std::vector<std::string> s{"StateEstimate", "ActuatorCommand", "ReferenceCommand"};
  for (const auto& t : topics)
    if (std::find(s.begin(), s.end(), t.name) == s.end()) s.push_back(t.name);
  return s;
}

std::size_t index_of(const std::vector<std::string>& v, const std::string& name) {
  return static_cast<std::size_t>(std::find(v.begin(), v.end(), name) - v.begin());
}

/// "controller" → "Controller" for the start of a message.
void capitalised(ChannelName& out, std::string_view name) {
  out.assign(name);
  if (!out.empty() && out.c_str()[0] >= 'a' && out.c_str()[0] <= 'z') {
    char first[2] = {static_cast<char>(out.c_str()[0] - 'a' + 'A'), '\0'};
    ChannelName tmp;
    tmp.format("%s%s", first, out.c_str() + 1);
    out = tmp;
  }
}

bool all_finite(const SupervisorInput& in) {
  return in.xi_hat.allFinite() && in.fs_hat.allFinite() && in.fa_hat.allFinite() &&
         in.e_y.allFinite();
}

}  // namespace

std::string_view Supervisor::joint_channel(int joint) { return joint == 0 ? "theta_1" : "theta_2"; }

Supervisor::Supervisor(const SafetyConfig& config, const SupervisorSetup& setup)
    : config_((config.validate(), config)),
      setup_(setup),
      model_(config.alarms),
      sensor_(config.sensor_fault, setup.output_delay_nominal_s),
      actuator_(config.actuator_fault),
      deadline_(config.pt_deadline, setup.observer_tp_s, setup.controller_tp_s),
      delay_(config.delay, setup.topics),
      services_(config.services, setup.services),
      saturation_(config.saturation),
      invalid_(config.invalid_data, invalid_sources(setup.topics)) {
  for (int j = 0; j < kJoints; ++j) {
    const auto u = static_cast<std::size_t>(j);
    sensor_slot_[u] = model_.add(ConditionCode::kSensorFault, joint_channel(j));
    actuator_slot_[u] = model_.add(ConditionCode::kActuatorFault, joint_channel(j));
    saturation_slot_[u] = model_.add(ConditionCode::kSaturationPersistent, joint_channel(j));
  }
  deadline_slot_[DeadlineMonitor::kObserver] =
      model_.add(ConditionCode::kPtDeadlineMissed, "observer_residual");
  deadline_slot_[DeadlineMonitor::kTracking] =
      model_.add(ConditionCode::kPtDeadlineMissed, "tracking_error");
  for (const auto& t : setup_.topics) {
    delay_slot_.push_back(model_.add(ConditionCode::kDelayBoundExceeded, t.name));
    repeated_slot_.push_back(model_.add(ConditionCode::kDelayBoundRepeated, t.name));
  }
  for (const auto& s : setup_.services) {
    lost_slot_.push_back(model_.add(ConditionCode::kServiceLost, s));
    never_slot_.push_back(model_.add(ConditionCode::kServiceNeverAppeared, s));
  }
  for (const auto& s : invalid_.sources()) invalid_slot_.push_back(model_.add(ConditionCode::kInvalidData, s));
  journal_slot_ = model_.add(ConditionCode::kJournalFailure, "journal");
  src_estimate_ = index_of(invalid_.sources(), "StateEstimate");
  src_command_ = index_of(invalid_.sources(), "ActuatorCommand");
  src_reference_ = index_of(invalid_.sources(), "ReferenceCommand");
  for (const auto& t : setup_.topics) topic_source_.push_back(index_of(invalid_.sources(), t.name));
  topic_invalid_.assign(setup_.topics.size(), 0);
  topic_invalid_seen_.assign(setup_.topics.size(), false);
}

void Supervisor::fault_edge(std::size_t slot, const Debouncer::Edge& e, double t_s, double value,
                            std::string_view message) {
  if (e.raised) model_.raise(slot, t_s, e.onset_s, value, message);
  if (e.cleared) model_.clear(slot, t_s);
}

std::span<const AlarmTransition> Supervisor::step(const SupervisorInput& in, double t_s) {
  model_.begin_batch();
  if (!(t_s >= last_t_s_)) {  // out of order, or NaN
    ++out_of_order_;
    return model_.transitions();
  }
  last_t_s_ = t_s;

  // ---- validity of the samples given ----
  const bool estimate = in.has_estimate && all_finite(in);
  if (in.has_estimate && !estimate) invalid_.report(src_estimate_, 1);
  const bool reference = in.has_reference && in.r_rad.allFinite();
  if (in.has_reference && !reference) invalid_.report(src_reference_, 1);
  const bool command = in.has_command && in.u_nm.allFinite();
  if (in.has_command && !command) invalid_.report(src_command_, 1);
  for (std::size_t i = 0; i < setup_.topics.size() && i < in.topics.size(); ++i) {
    const std::uint64_t n = in.topics[i].invalid_samples;
    if (topic_invalid_seen_[i] && n > topic_invalid_[i]) invalid_.report(topic_source_[i], n - topic_invalid_[i]);
    topic_invalid_seen_[i] = true;
    topic_invalid_[i] = std::max(topic_invalid_[i], n);
  }

  // ---- events of the prescribed-time design ----
  if (in.timebase_restart) deadline_.on_event(PtEvent::kTimebaseRestart, t_s);
  if (in.reference_step) {
    if (!in.plant_held) deadline_.on_event(PtEvent::kReferenceStep, t_s);
    last_reference_step_s_ = t_s;
  }
  if (in.plant_held) deadline_.drop_pending(DeadlineMonitor::kTracking);

  // ---- sensor and actuator faults (isolated per joint) ----
  if (estimate) {
    const Vec2 theta_dot_hat = in.xi_hat.tail<2>();
    const auto& s = sensor_.step(t_s, in.fs_hat, theta_dot_hat);
    std::array<bool, kJoints> inhibit{};
    bool fault_onset = false;  // one prescribed-time event per step, whatever the joints
    for (int j = 0; j < kJoints; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const auto& r = s[u];
      if (r.edge.raised) {
        msg_.format("Sensor fault on segment %d bending angle \u2014 estimated %.2f rad%s", j + 1,
                    r.estimate_rad, r.by_jump ? " (measurement jump)" : "");
        fault_onset = true;
      }
      fault_edge(sensor_slot_[u], r.edge, t_s, r.estimate_rad, msg_.view());
      if (sensor_.active(j)) model_.refresh(sensor_slot_[u], t_s, r.estimate_rad);
      inhibit[u] = model_.alarm(sensor_slot_[u]).open();
    }
    // A reference step's transient is booked in f̂_a for about the controller's window: an
    // actuator-fault raise is withheld until t_step + T_p,c (and reported then if it persists).
    const bool step_window = t_s - last_reference_step_s_ < setup_.controller_tp_s;
    std::array<bool, kJoints> inhibit_actuator = inhibit;
    for (bool& b : inhibit_actuator) b = b || step_window;
    const auto& a = actuator_.step(t_s, in.fa_hat, inhibit_actuator);
    for (int j = 0; j < kJoints; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const auto& r = a[u];
      if (r.edge.raised) {
        msg_.format("Actuator fault on segment %d \u2014 estimated %.3f N\u00b7m", j + 1, r.estimate_nm);
        fault_onset = true;
      }
      fault_edge(actuator_slot_[u], r.edge, t_s, r.estimate_nm, msg_.view());
      if (actuator_.active(j)) model_.refresh(actuator_slot_[u], t_s, r.estimate_nm);
    }

    // ---- prescribed-time deadlines ----
    if (fault_onset) deadline_.on_event(PtEvent::kFaultOnset, t_s);
    const double e_y = in.e_y.norm();
    // Held: no tracking is attempted, so the tracking error is not judged (NaN
    // neither fails a check nor clears the channel).
    const double z = reference && !in.plant_held ? (in.xi_hat.head<2>() - in.r_rad).norm()
                                                 : std::numeric_limits<double>::quiet_NaN();
    const auto& d = deadline_.step(t_s, e_y, z);
    for (std::size_t ch = 0; ch < DeadlineMonitor::kChannels; ++ch) {
      const auto& r = d[ch];
      if (r.edge.raised) {
        const auto& f = r.failure;
        msg_.format("Prescribed-time deadline missed after %s at %.3f s \u2014 %s %.3f rad > %.3f rad "
                    "at T_p = %.2f s",
                    to_string(f.event).data(), f.t0_s,
                    ch == DeadlineMonitor::kObserver ? "observer residual \u2016e_y\u2016"
                                                     : "tracking error \u2016\u03b8\u0302 \u2212 r\u2016",
                    f.error_rad, f.bound_rad, f.tp_s);
      }
      fault_edge(deadline_slot_[ch], r.edge, t_s, r.edge.raised ? r.failure.error_rad : r.error_rad,
                 msg_.view());
      if (deadline_.active(static_cast<DeadlineMonitor::Channel>(ch)))
        model_.refresh(deadline_slot_[ch], t_s, r.error_rad);
    }
  }

  // ---- persistent saturation ----
  if (command) {
    // Held: the plant applies its hold law, not this command, so the command's
    // saturation is not the actuator's (it reads as not saturated).
    const std::array<bool, kJoints> saturated = in.plant_held ? std::array<bool, kJoints>{} : in.saturated;
    const auto& sat = saturation_.step(t_s, saturated);
    for (int j = 0; j < kJoints; ++j) {
      const auto u = static_cast<std::size_t>(j);
      if (sat[u].raised)
        msg_.format("Actuator saturated on segment %d for %.1f s \u2014 command %.2f N\u00b7m", j + 1,
                    config_.saturation.persistence_s, in.u_nm(j));
      fault_edge(saturation_slot_[u], sat[u], t_s, in.u_nm(j), msg_.view());
      if (saturation_.active(j)) model_.refresh(saturation_slot_[u], t_s, in.u_nm(j));
    }
  }

  // ---- delay bounds ----
  const auto delays = delay_.step(t_s, in.topics);
  for (std::size_t i = 0; i < delays.size(); ++i) {
    const auto& r = delays[i];
    const auto& topic = setup_.topics[i];
    if (r.bound.raised) {
      if (r.new_misses > 0)
        msg_.format("Delay bound exceeded on %s \u2014 %llu deadline miss%s", topic.name.c_str(),
                    static_cast<unsigned long long>(r.new_misses), r.new_misses == 1 ? "" : "es");
      else
        msg_.format("Delay bound exceeded on %s \u2014 sample age %.3f s > d_max %.3f s",
                    topic.name.c_str(), r.age_s, topic.d_max_s);
    }
    fault_edge(delay_slot_[i], r.bound, t_s, r.age_s, msg_.view());
    if (r.violation) model_.refresh(delay_slot_[i], t_s, r.age_s);
    if (r.repeated.raised)
      msg_.format("Repeated delay-bound violations on %s \u2014 %d within %.1f s: stability "
                  "guarantee void",
                  topic.name.c_str(), config_.delay.repeat_count, config_.delay.repeat_window_s);
    fault_edge(repeated_slot_[i], r.repeated, t_s, r.age_s, msg_.view());
    if (r.violation) model_.refresh(repeated_slot_[i], t_s, r.age_s);
  }

  // ---- services ----
  const auto svc = services_.step(t_s, in.heartbeat_s);
  for (std::size_t i = 0; i < svc.size(); ++i) {
    const auto& r = svc[i];
    ChannelName name;
    if (r.lost.raised || r.never_appeared.raised) capitalised(name, setup_.services[i]);
    if (r.lost.raised)
      msg_.format("%s lost \u2014 no heartbeat for %.2f s", name.c_str(), r.silence_s);
    fault_edge(lost_slot_[i], r.lost, t_s, r.silence_s, msg_.view());
    if (r.never_appeared.raised)
      msg_.format("%s never appeared \u2014 no heartbeat within %.1f s of start", name.c_str(),
                  config_.services.startup_timeout_s);
    fault_edge(never_slot_[i], r.never_appeared, t_s, r.silence_s, msg_.view());
    if (model_.alarm(lost_slot_[i]).condition_present) model_.refresh(lost_slot_[i], t_s, r.silence_s);
    if (model_.alarm(never_slot_[i]).condition_present) model_.refresh(never_slot_[i], t_s, r.silence_s);
  }

  // ---- invalid data ----
  const auto inv = invalid_.step(t_s);
  for (std::size_t i = 0; i < inv.size(); ++i) {
    const auto& r = inv[i];
    if (r.edge.raised)
      msg_.format("Invalid data received on %s \u2014 %llu sample%s dropped",
                  invalid_.sources()[i].c_str(), static_cast<unsigned long long>(r.invalid),
                  r.invalid == 1 ? "" : "s");
    fault_edge(invalid_slot_[i], r.edge, t_s, static_cast<double>(r.total), msg_.view());
    if (r.invalid > 0) model_.refresh(invalid_slot_[i], t_s, static_cast<double>(r.total));
  }

  model_.tick(t_s);
  return model_.transitions();
}

std::span<const AlarmTransition> Supervisor::acknowledge(AlarmId id, double t_s) {
  model_.begin_batch();
  model_.acknowledge(id, t_s);
  return model_.transitions();
}

std::span<const AlarmTransition> Supervisor::pause_audio(double t_s) {
  model_.begin_batch();
  model_.pause_audio(t_s);
  return model_.transitions();
}

std::span<const AlarmTransition> Supervisor::restore(std::span<const Alarm> saved, double t_s) {
  model_.begin_batch();
  for (const Alarm& a : saved) model_.restore(a, t_s);
  return model_.transitions();
}

std::span<const AlarmTransition> Supervisor::set_journal_fault(bool failed, double t_s,
                                                               std::string_view reason) {
  const Alarm& a = model_.alarm(journal_slot_);
  if (failed && !a.condition_present) {
    msg_.format("Alarm journal failure \u2014 %.*s; alarms kept in memory only",
                static_cast<int>(std::min<std::size_t>(reason.size(), 120)), reason.data());
    model_.raise(journal_slot_, t_s, t_s, 1.0, msg_.view());
  } else if (!failed && a.condition_present) {
    model_.clear(journal_slot_, t_s);
  }
  return model_.transitions();
}

}  // namespace ptsurg::core::safety
