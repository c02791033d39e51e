#include "services/plant/plant_service.hpp"

#include "services/common/authenticated_publisher.hpp"
#include "services/common/clock.hpp"
#include "services/common/sample_checks.hpp"

#include <fmt/format.h>

#include <algorithm>

#include <cmath>
#include <sstream>

namespace ptsurg::services {

using core::Vec2;
using core::Vec3;

namespace {
static_assert(static_cast<int>(idl::PLANT_MODE_RUN) == static_cast<int>(core::loop::PlantMode::kRun) &&
              static_cast<int>(idl::PLANT_MODE_HOLD_SUPERVISOR) == static_cast<int>(core::loop::PlantMode::kHoldSupervisor) &&
              static_cast<int>(idl::PLANT_MODE_HOLD_COMMAND_DEADLINE) ==
                  static_cast<int>(core::loop::PlantMode::kHoldCommandDeadline),
              "core::loop::PlantMode mirrors idl::PlantMode");
/// The monotonic clock in seconds: the plant guard's clock.
double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
}  // namespace

void PlantService::add_options(CLI::App& app) {
  app.add_option("--require", required_,
                 "Services that must report READY on ptsurg/heartbeat before step 0 "
                 "(default: estimator controller)")
      ->delimiter(',');
}

void PlantService::configure() {
  const auto& s = scenario();
  if (required_.empty()) required_ = {"estimator", "controller"};
  plant_ = std::make_unique<core::sim::Plant>(s.plant_params(), s.sim.plant_substeps);
  plant_->reset(s.initial_theta_rad, s.initial_theta_dot_rad_s);
  channels_ = std::make_unique<ChannelSet>(s.channels, s.sim.dt_s, s.initial_theta_rad);
  timing_ = loop_timing(s, options().qos_margin_s);
  command_deadline_s_ = timing_[2].deadline_s;
  core::loop::PlantGuardConfig guard;
  guard.nominal = s.robot;
  guard.u_max_nm = s.channels.u_max_nm;
  guard.command_deadline_s = command_deadline_s_;
  guard_ = std::make_unique<core::loop::PlantGuard>(guard);
}

Verdict PlantService::check_command_sample(const idl::ActuatorCommand& c, const dds::SampleInfo& info) {
  const auto& s = scenario();
  const std::uint64_t awaited = awaited_k_.load();
  if (std::string reason = check_command(c, s.sim.dt_s, s.channels.u_max_nm); !reason.empty()) {
    // A bad command from the controller for the step the plant waits for: hold the
    // last valid command instead of waiting. From any other writer: just drop it.
    if (controller_writer_ && *controller_writer_ == info.publication_handle && c.stamp().k() == awaited) {
      ++commands_rejected_;  // before the poke: GroundTruth k, written by it, counts this one
      rejected_.put(c.stamp().k(), true);
      if (options().clock == ClockMode::kLockstep) driver_.poke();
      return reason;
    }
    ++commands_rejected_;
    return reason;
  }
  if (c.stamp().k() < awaited) {
    ++commands_late_;
    return Verdict::stale(fmt::format("late: command of step {} while the plant is at step {}", c.stamp().k(), awaited));
  }
  if (c.stamp().k() >= steps()) {
    ++commands_rejected_;
    return fmt::format("step {} is beyond the run's {} steps", c.stamp().k(), steps());
  }
  if (!controller_writer_) controller_writer_ = info.publication_handle;
  return {};
}

void PlantService::activate() {
  const TimingPolicy policy = timing_policy();
  for (const auto& t : timing_)
    log().info("QoS {} ({})", describe(t), policy.deadline ? "applied" : "lockstep: logged, not applied");
  measurement_writer_ = participant().writer<idl::JointMeasurement>(&timing_[0], policy);
  truth_writer_ = participant().writer<idl::GroundTruth>(&timing_[3], policy, &truth_readers_);

  command_listener_ = std::make_unique<TopicListener<idl::ActuatorCommand>>(
      topics::kActuatorCommand, logger(),
      [this](const idl::ActuatorCommand& c, const dds::SampleInfo& info) { return check_command_sample(c, info); },
      [this](const idl::ActuatorCommand& c, const dds::SampleInfo&) {
        commands_.put(c.stamp().k(), ReceivedCommand{c, monotonic_ns()});
        if (options().clock == ClockMode::kLockstep) driver_.poke();
      });
  command_reader_ = participant().reader<idl::ActuatorCommand>(command_listener_.get(), &timing_[2], policy);
  measurement_tap_ = std::make_unique<LoopTap<idl::JointMeasurement>>(participant(), name(), timing_[0], policy, log());
  measurement_tap_->report(topics::kActuatorCommand, command_listener_->counters());
  truth_tap_ = std::make_unique<LoopTap<idl::GroundTruth>>(participant(), name(), timing_[3], policy, log());

  heartbeat_listener_ = std::make_unique<TopicListener<idl::Heartbeat>>(
      topics::kHeartbeat, logger(), nullptr, [this](const idl::Heartbeat& hb, const dds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(heartbeats_mutex_);
        heartbeats_[hb.service().to_string()] = hb.state();
      });
  participant().reader<idl::Heartbeat>(heartbeat_listener_.get());

  // SafetyCommand is transient-local, so that a plant that (re)starts learns of a
  // HOLD in force. A RESUME or STOP written before this plant started is history,
  // not a command to it: ignored (an old HOLD is obeyed: holding is the safe side).
  const std::int64_t started_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                      std::chrono::system_clock::now().time_since_epoch())
                                      .count();
  safety_listener_ = std::make_unique<TopicListener<idl::SafetyCommand>>(
      topics::kSafetyCommand, logger(),
      [started_ns](const idl::SafetyCommand& sc, const dds::SampleInfo& info) -> std::string {
        const bool lifts = sc.action() == idl::SAFETY_ACTION_RESUME || sc.action() == idl::SAFETY_ACTION_STOP;
        if (lifts && info.source_timestamp.to_ns() < started_ns)
          return "a RESUME/STOP written before this plant started (history)";
        return {};
      },
      [this](const idl::SafetyCommand& sc, const dds::SampleInfo&) {
        if (sc.action() == idl::SAFETY_ACTION_STOP) {
          log().warn("safety: STOP ({})", sc.reason().to_string());
          request_stop();
          return;
        }
        if (sc.action() == idl::SAFETY_ACTION_NONE) return;
        std::lock_guard<std::mutex> lock(safety_mutex_);
        pending_safety_.push_back(sc);
        safety_pending_.store(true, std::memory_order_release);
      });
  participant().reader<idl::SafetyCommand>(safety_listener_.get());

  fault_listener_ = std::make_unique<TopicListener<idl::FaultCommand>>(
      topics::kFaultCommand, logger(),
      [this](const idl::FaultCommand& f, const dds::SampleInfo&) { return check_fault_sample(f); },
      [this](const idl::FaultCommand& f, const dds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(faults_mutex_);
        pending_faults_.push_back(f);
      });
  participant().reader<idl::FaultCommand>(fault_listener_.get());
}

namespace {

const char* profile_key(idl::FaultChannel c) {
  switch (c) {
    case idl::FAULT_CHANNEL_ACTUATOR_FAULT: return "actuator_fault_nm";
    case idl::FAULT_CHANNEL_SENSOR_FAULT: return "sensor_fault_rad";
    case idl::FAULT_CHANNEL_INPUT_DELAY: return "input_delay_s";
    case idl::FAULT_CHANNEL_OUTPUT_DELAY: return "output_delay_s";
    case idl::FAULT_CHANNEL_DISTURBANCE: return "disturbance_nm";
  }
  return "?";
}

ChannelProfile to_profile(idl::FaultChannel c) {
  switch (c) {
    case idl::FAULT_CHANNEL_ACTUATOR_FAULT: return ChannelProfile::kActuatorFault;
    case idl::FAULT_CHANNEL_SENSOR_FAULT: return ChannelProfile::kSensorFault;
    case idl::FAULT_CHANNEL_INPUT_DELAY: return ChannelProfile::kInputDelay;
    case idl::FAULT_CHANNEL_OUTPUT_DELAY: return ChannelProfile::kOutputDelay;
    case idl::FAULT_CHANNEL_DISTURBANCE: return ChannelProfile::kDisturbance;
  }
  return ChannelProfile::kActuatorFault;
}

}  // namespace

std::string PlantService::check_fault_sample(const idl::FaultCommand& f) const {
  if (static_cast<unsigned>(f.channel()) > static_cast<unsigned>(idl::FAULT_CHANNEL_DISTURBANCE))
    return fmt::format("unknown channel {}", static_cast<unsigned>(f.channel()));
  if (f.joint() > 1) return fmt::format("joint {} is not 0 or 1", f.joint());
  if (static_cast<unsigned>(f.action()) > static_cast<unsigned>(idl::FAULT_ACTION_CHANGE))
    return fmt::format("unknown action {}", static_cast<unsigned>(f.action()));
  const auto& p = f.profile();
  for (double v : {p.onset_s(), p.offset(), p.amplitude(), p.freq_rad_s(), p.phase_rad()})
    if (!std::isfinite(v)) return "a profile field is not finite";
  if (std::isnan(p.until_s())) return "profile until_s is NaN";
  return {};
}

void PlantService::apply_fault_commands(std::uint64_t k) {
  std::vector<idl::FaultCommand> pending;
  {
    std::lock_guard<std::mutex> lock(faults_mutex_);
    if (pending_faults_.empty()) return;
    pending.swap(pending_faults_);
  }
  for (const auto& f : pending) {
    const auto& q = f.profile();
    core::channels::Profile p;
    p.onset_s = q.onset_s();
    p.until_s = q.until_s();
    p.offset = q.offset();
    p.amplitude = q.amplitude();
    p.freq_rad_s = q.freq_rad_s();
    p.phase_rad = q.phase_rad();
    const bool stop = f.action() == idl::FAULT_ACTION_STOP;
    const std::string what = fmt::format("{} channels.{}[{}]", stop ? "stop" : "set", profile_key(f.channel()), f.joint());
    try {
      core::channels::ChannelsConfig next = channels_->config();
      apply_profile_change(next, to_profile(f.channel()), f.joint(), stop, p);
      channels_->reconfigure(next);
      ++faults_applied_;
      log().warn("fault command from '{}'{} at step {}: {} (offset {}, amplitude {}, onset {} s)",
                 f.issuer().to_string(), authenticated_publisher(participant(), topics::kFaultCommand), k, what,
                 p.offset, p.amplitude, p.onset_s);
    } catch (const core::ConfigError& e) {
      ++faults_refused_;
      log().warn("fault command from '{}'{} refused: {}: {}", f.issuer().to_string(),
                 authenticated_publisher(participant(), topics::kFaultCommand), what, e.what());
    }
  }
}

std::vector<std::string> PlantService::unmatched() const {
  std::vector<std::string> missing;
  if (matched_count(measurement_writer_) == 0) missing.emplace_back(topics::kJointMeasurement);
  if (matched_count(command_reader_) == 0) missing.emplace_back(topics::kActuatorCommand);
  return missing;
}

void PlantService::wait_for_required_services() {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(options().startup_timeout_s);
  for (;;) {
    std::vector<std::string> missing;
    {
      std::lock_guard<std::mutex> lock(heartbeats_mutex_);
      for (const auto& name : required_) {
        auto it = heartbeats_.find(name);
        if (it == heartbeats_.end() ||
            (it->second != idl::SERVICE_STATE_READY && it->second != idl::SERVICE_STATE_RUNNING))
          missing.push_back(name);
      }
    }
    if (missing.empty()) return;
    if (stop_requested()) return;
    if (std::chrono::steady_clock::now() >= until) {
      std::string list;
      for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
      throw RunError(fmt::format("required service(s) not ready within {:g} s: {}", options().startup_timeout_s, list));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void PlantService::apply_safety_commands(std::uint64_t k) {
  if (!safety_pending_.load(std::memory_order_acquire)) return;  // the step's usual case: no lock
  std::vector<idl::SafetyCommand> commands;
  {
    std::lock_guard<std::mutex> lock(safety_mutex_);
    commands.swap(pending_safety_);
    safety_pending_.store(false, std::memory_order_relaxed);
  }
  for (const auto& sc : commands) {
    // The free-text operator, then (secured) the authenticated identity that sent the command.
    const std::string who = (sc.operator_id().size() > 0 ? sc.operator_id().to_string() : "supervisor") +
                            authenticated_publisher(participant(), topics::kSafetyCommand);
    if (sc.action() == idl::SAFETY_ACTION_HOLD) {
      enter_hold(k, idl::PLANT_MODE_HOLD_SUPERVISOR,
                 fmt::format("HOLD from {} (alarm {:08x}): {}", who, sc.alarm_id(), sc.reason().to_string()));
    } else if (sc.action() == idl::SAFETY_ACTION_RESUME) {
      if (!guard_->resume(seconds(monotonic_ns()))) continue;
      log().warn("step {}: RESUME by {} ({}): applying the controller's commands again", k, who,
                 sc.reason().to_string());
      set_state(idl::SERVICE_STATE_RUNNING, "");
    }
  }
}

void PlantService::enter_hold(std::uint64_t k, idl::PlantMode mode, const std::string& reason) {
  if (!guard_->hold(static_cast<core::loop::PlantMode>(mode), last_y_)) return;
  const Vec2& p = guard_->hold_law().posture_rad();
  log().warn("step {}: {}; holding the posture [{:.4f}, {:.4f}] rad", k, reason, p(0), p(1));
  set_state(idl::SERVICE_STATE_RUNNING, "HOLD: " + reason);
}

void PlantService::publish_measurement(std::uint64_t k, double t) {
  channels_->push_truth(t, plant_->theta_rad());
  const Vec2 y = channels_->sensor().measure(t);
  last_y_ = y;
  apply_safety_commands(k);
  idl::JointMeasurement m;
  m.stamp().k(k);
  m.stamp().t_s(t);
  m.y_rad(to_array<2>(y));
  m.u_applied_nm(to_array<2>(u_applied_prev_));
  m.u_s_nm(to_array<2>(u_s_prev_));
  m.mode(mode());
  m.stamp().wall_ns(monotonic_ns());
  publish(measurement_writer_, m, log());
  measurement_tap_->add(m);
}

void PlantService::finish_step(std::uint64_t k, double t, const ReceivedCommand* cmd, StepResult r) {
  const double dt = scenario().sim.dt_s;
  const bool was_holding = holding();
  Vec2 cmd_u, cmd_u_s;
  if (cmd != nullptr) {
    cmd_u = to_vec(cmd->command.u_nm());
    cmd_u_s = to_vec(cmd->command.u_s_nm());
  }
  const core::loop::PlantGuard::Applied applied = guard_->apply(cmd != nullptr ? &cmd_u : nullptr,
                                                                cmd != nullptr ? &cmd_u_s : nullptr,
                                                                cmd != nullptr ? seconds(cmd->received_ns) : 0.0);
  const Vec2& u = applied.u;
  const Vec2& u_s = applied.u_s;
  r.held = applied.held;
  const std::uint64_t held = guard_->state().commands_held;
  if (applied.held && !was_holding && (held <= 20 || held % 1000 == 0))
    log().warn("step {}: no valid command; holding the last valid command ({} held so far)", k, held);
  channels_->push_command(t, u);
  const core::channels::ActuatorChannel& actuator = channels_->actuator();
  const core::channels::SensorChannel& sensor = channels_->sensor();
  u_applied_prev_ = actuator.delayed_saturated(t);  // reported with measurement k + 1
  u_s_prev_ = u_s;

  const Vec2& th = plant_->theta_rad();
  const Vec3 tip = plant_->model().tip_position(th);
  idl::GroundTruth g;
  g.stamp().k(k);
  g.stamp().t_s(t);
  g.theta_rad(to_array<2>(th));
  g.theta_dot_rad_s(to_array<2>(plant_->theta_dot_rad_s()));
  g.f_a_nm(to_array<2>(actuator.fault(t)));
  g.f_s_rad(to_array<2>(sensor.fault(t)));
  g.tau_s(to_array<2>(actuator.delay(t)));
  g.h_s(to_array<2>(sensor.delay(t)));
  g.force_nm(to_array<2>(actuator.applied_force(t)));
  g.tip_m(to_array<3>(tip));
  g.command_held(r.held);
  g.commands_rejected(commands_rejected_.load());
  g.release_jitter_ns(r.jitter_ns);
  g.loop_latency_ns(r.held && cmd == nullptr ? -1 : r.latency_ns);
  g.period_missed(r.period_missed);
  g.stamp().wall_ns(monotonic_ns());
  // The monitors read the tap; the loop topic is for drill tools and tests, and a
  // sample nobody reads still costs its serialisation and history.
  if (truth_readers_.any()) publish(truth_writer_, g, log());
  truth_tap_->add(g);

  plant_->advance(actuator, t, dt);
  if (!plant_->theta_rad().allFinite() || !plant_->theta_dot_rad_s().allFinite() ||
      plant_->theta_rad().cwiseAbs().maxCoeff() > 4.0 * M_PI)
    throw Diverged(fmt::format("plant state (|theta| beyond 4 pi or NaN) at step {} (t = {} s)", k, t));
  set_progress(k, t);
  ++steps_done_;
}

void PlantService::begin_step(std::uint64_t k) {
  apply_fault_commands(k);
  awaited_k_ = k;
  publish_measurement(k, static_cast<double>(k) * scenario().sim.dt_s);  // applies a pending SafetyCommand first
  paced_.store(holding());
}

void PlantService::end_step(std::uint64_t k, const ReceivedCommand* cmd) {
  finish_step(k, static_cast<double>(k) * scenario().sim.dt_s, cmd, {});
  step_k_.store(k + 1);
  driver_.stepped();
  if (k + 1 < steps()) begin_step(k + 1);
}

void PlantService::advance_lockstep() {
  // Command k (or the controller's bad command k) completes step k, in the
  // listener that delivers it (step_driver.hpp): no hand-off to the run thread.
  while (step_k_.load() < steps() && !paced_.load()) {
    const std::uint64_t k = step_k_.load();
    ReceivedCommand cmd;
    bool bad = false;
    const bool got = commands_.try_take(k, cmd);
    if (!got && !rejected_.try_take(k, bad)) return;
    end_step(k, got ? &cmd : nullptr);
  }
}

void PlantService::run_lockstep() {
  const double dt = scenario().sim.dt_s;
  const auto step_timeout = std::chrono::duration<double>(options().step_timeout_s);
  if (steps() == 0) return;
  begin_step(0);
  driver_.start([this] { advance_lockstep(); });
  while (!stop_requested() && step_k_.load() < steps()) {
    const bool moving = driver_.watch([this] { return step_k_.load() >= steps() || paced_.load(); }, step_timeout,
                                      step_timeout, stop_flag());
    if (stop_requested() || step_k_.load() >= steps()) break;
    if (!moving) {
      // No command within --step-timeout-s: hold, and go on in HOLD.
      const std::uint64_t k = step_k_.load();
      bool late = false;
      driver_.locked([&] {
        if (step_k_.load() != k || commands_.has(k) || rejected_.has(k)) {
          late = true;  // it came after all: advance() takes it
          return;
        }
        enter_hold(k, idl::PLANT_MODE_HOLD_COMMAND_DEADLINE,
                   fmt::format("no command for step {} within {:g} s: is the controller running?", k,
                               options().step_timeout_s));
        end_step(k, nullptr);
      });
      if (late) driver_.poke();
      continue;
    }
    // Nobody paces a held plant: real time, from this thread. A command that
    // arrives for a held step is dropped.
    while (paced_.load() && step_k_.load() < steps() && !stop_requested()) {
      std::this_thread::sleep_for(std::chrono::duration<double>(dt));
      driver_.locked([&] {
        const std::uint64_t k = step_k_.load();
        ReceivedCommand dropped;
        commands_.try_take(k, dropped);
        end_step(k, nullptr);
      });
    }
    driver_.poke();  // resumed: a command may already be waiting
  }
  driver_.halt();
}

void PlantService::run_realtime() {
  const double dt = scenario().sim.dt_s;
  latencies_ns_.reserve(steps());
  missed_steps_.reserve(std::min<std::uint64_t>(steps(), 100'000));
  const auto period_ns = static_cast<std::int64_t>(std::llround(dt * 1e9));
  const std::int64_t window_ns = period_ns * 9 / 10;
  const std::int64_t t0_ns = monotonic_ns() + 10'000'000;  // 10 ms lead
  guard_->reset(seconds(t0_ns));
  for (std::uint64_t k = 0; k < steps() && !stop_requested(); ++k) {
    const double t = static_cast<double>(k) * dt;
    const std::int64_t release_ns = t0_ns + static_cast<std::int64_t>(k) * period_ns;
    StepResult r;
    if (monotonic_ns() > release_ns + period_ns) {
      r.period_missed = true;
      ++periods_missed_;
    } else {
      sleep_until_ns(release_ns);
    }
    const std::int64_t start_ns = monotonic_ns();
    r.jitter_ns = start_ns - release_ns;
    apply_fault_commands(k);
    awaited_k_ = k;
    publish_measurement(k, t);
    const std::int64_t sent_ns = monotonic_ns();
    ReceivedCommand cmd;
    const std::int64_t wait_ns = std::max<std::int64_t>(release_ns + window_ns - monotonic_ns(), 0);
    const bool got = commands_.wait_take(k, cmd, std::chrono::nanoseconds(wait_ns), stop_flag());
    if (stop_requested()) return;
    if (got) {
      r.latency_ns = cmd.received_ns - sent_ns;
      if (latencies_ns_.size() < latencies_ns_.capacity()) latencies_ns_.push_back(r.latency_ns);
    }
    if (!got && missed_steps_.size() < missed_steps_.capacity()) missed_steps_.push_back(k);
    const double now_s = seconds(monotonic_ns());
    if (!got && guard_->deadline_expired(now_s))
      enter_hold(k, idl::PLANT_MODE_HOLD_COMMAND_DEADLINE,
                 fmt::format("no valid command for {:.1f} ms (deadline {:.1f} ms)",
                             (now_s - guard_->state().last_valid_command_s) * 1e3, command_deadline_s_ * 1e3));
    finish_step(k, t, got ? &cmd : nullptr, r);
  }
}

void PlantService::run() {
  wait_for_required_services();
  if (stop_requested()) return;
  set_state(idl::SERVICE_STATE_RUNNING);
  // The command deadline is watched from step 0 on, once the participant exists,
  // its endpoints have matched and the required services are READY: said here,
  // when it starts, not at configure (issue 10: it was logged before the
  // participant existed).
  if (options().clock == ClockMode::kRealtime)
    log().info("command deadline watch from step 0: self-HOLD after {:.1f} ms without a valid command (the "
               "ActuatorCommand deadline)",
               command_deadline_s_ * 1e3);
  else
    log().info("command deadline watch from step 0: self-HOLD after --step-timeout-s {:g} s without a command "
               "(lockstep; under realtime the ActuatorCommand deadline, {:.1f} ms)",
               options().step_timeout_s, command_deadline_s_ * 1e3);
  if (options().clock == ClockMode::kLockstep)
    run_lockstep();
  else
    run_realtime();
}

void PlantService::flush_taps() {
  driver_.halt();  // no step after this, even if run() ended by an exception
  if (measurement_tap_) measurement_tap_->finish();
  if (truth_tap_) truth_tap_->finish();
}

void PlantService::deactivate() {
  log().info("{} of {} steps; commands: {} applied, {} rejected, {} late, {} steps held; {} periods missed; "
             "fault commands: {} applied, {} refused; {} safe holds{}",
             steps_done_, steps(), command_listener_ ? command_listener_->counters().samples.load() : 0,
             commands_rejected_.load(), commands_late_.load(), guard_ ? guard_->state().commands_held : 0, periods_missed_, faults_applied_,
             faults_refused_, guard_ ? guard_->state().holds_entered : 0, guard_ && holding() ? " (ended in HOLD)" : "");
  if (!missed_steps_.empty()) {
    // Where the misses were, as ranges of steps: a periodic stall shows as ranges
    // spaced evenly (bench/udp_stall.sh counts them per second).
    constexpr std::size_t kMaxRanges = 5000;  // one line of at most ~60 kB
    std::string ranges;
    std::size_t n = 0;
    for (std::size_t i = 0; i < missed_steps_.size() && n < kMaxRanges; ++n) {
      std::size_t j = i;
      while (j + 1 < missed_steps_.size() && missed_steps_[j + 1] == missed_steps_[j] + 1) ++j;
      ranges += fmt::format("{}{}", ranges.empty() ? "" : " ",
                            i == j ? fmt::format("{}", missed_steps_[i])
                                   : fmt::format("{}-{}", missed_steps_[i], missed_steps_[j]));
      i = j + 1;
    }
    log().info("commands missed at steps ({} steps, first {} ranges): {}", missed_steps_.size(), n, ranges);
  }
  if (!latencies_ns_.empty()) {
    // The loop's own view of its latency, for a plant run without the launcher.
    auto at = [this](double q) {
      const auto i = static_cast<std::size_t>(q * static_cast<double>(latencies_ns_.size() - 1));
      std::nth_element(latencies_ns_.begin(), latencies_ns_.begin() + static_cast<std::ptrdiff_t>(i),
                       latencies_ns_.end());
      return static_cast<double>(latencies_ns_[i]) * 1e-3;
    };
    log().info("loop latency (measurement written -> command received) over {} commands: p50 {:.1f} us, "
               "p99 {:.1f} us, max {:.1f} us",
               latencies_ns_.size(), at(0.5), at(0.99), at(1.0));
  }
}

int plant_main(int argc, char** argv) {
  PlantService service;
  return service.main(argc, argv);
}

}  // namespace ptsurg::services
