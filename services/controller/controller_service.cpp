#include "services/controller/controller_service.hpp"

#include "core/controller/controller_config.hpp"
#include "core/sim/simulator.hpp"
#include "services/common/clock.hpp"
#include "services/common/sample_checks.hpp"

#include <fmt/format.h>

namespace ptsurg::services {

using core::Vec2;

void ControllerService::configure() {
  const auto& s = scenario();
  controller_ = core::sim::make_controller(s);
  controller_name_ = core::controller::to_string(s.controller);
  events_ = s.reference.event_times();
  timing_ = loop_timing(s, options().qos_margin_s);
  log().info("controller {}; {} reference step event(s)", controller_name_, events_.size());
}

void ControllerService::activate() {
  const TimingPolicy policy = timing_policy();
  const double dt = scenario().sim.dt_s;
  for (const std::size_t i : {1, 2})
    log().info("QoS {} ({})", describe(timing_[i]), policy.deadline ? "applied" : "lockstep: logged, not applied");
  command_writer_ = participant().writer<idl::ActuatorCommand>(&timing_[2], policy);
  estimate_listener_ = std::make_unique<TopicListener<idl::StateEstimate>>(
      topics::kStateEstimate, logger(),
      [this, dt](const idl::StateEstimate& e, const dds::SampleInfo&) {
        std::string r = check_estimate(e, dt);
        if (!r.empty()) return Verdict(std::move(r));
        if (static_cast<std::int64_t>(e.stamp().k()) <= last_estimate_k_.load())
          return Verdict::stale(fmt::format("out of order: step {} after step {}", e.stamp().k(), last_estimate_k_.load()));
        return Verdict();
      },
      [this](const idl::StateEstimate& e, const dds::SampleInfo&) {
        last_estimate_k_ = static_cast<std::int64_t>(e.stamp().k());
        estimates_.put(e.stamp().k(), e);
        driver_.poke();
      });
  estimate_reader_ = participant().reader<idl::StateEstimate>(estimate_listener_.get(), &timing_[1], policy);
  command_tap_ = std::make_unique<LoopTap<idl::ActuatorCommand>>(participant(), name(), timing_[2], policy, log());
  command_tap_->report(topics::kStateEstimate, estimate_listener_->counters());
  reference_listener_ = std::make_unique<TopicListener<idl::ReferenceCommand>>(
      topics::kReferenceCommand, logger(),
      [dt](const idl::ReferenceCommand& r, const dds::SampleInfo&) { return check_reference(r, dt); },
      [this](const idl::ReferenceCommand& r, const dds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(reference_mutex_);
        if (!operator_reference_) log().info("operator reference received: it replaces the scenario's profile");
        operator_reference_ = r;
        if (r.event()) operator_event_pending_ = true;
      });
  participant().reader<idl::ReferenceCommand>(reference_listener_.get());
}

std::vector<std::string> ControllerService::unmatched() const {
  std::vector<std::string> missing;
  if (matched_count(estimate_reader_) == 0) missing.emplace_back(topics::kStateEstimate);
  if (matched_count(command_writer_) == 0) missing.emplace_back(topics::kActuatorCommand);
  return missing;
}

void ControllerService::step(std::uint64_t k, const idl::StateEstimate& e) {
  const auto& s = scenario();
  const double dt = s.sim.dt_s;
  const double t = e.stamp().t_s();
  const Vec2 y = to_vec(e.y_rad());
  if (first_) controller_->reset(t, y);
  first_ = false;

  core::controller::ControlInput in;
  in.t_s = t;
  bool operator_active = false;
  {
    std::lock_guard<std::mutex> lock(reference_mutex_);
    if (operator_reference_) {
      operator_active = true;
      in.r_rad = to_vec(operator_reference_->r_rad());
      in.r_dot_rad_s = to_vec(operator_reference_->r_dot_rad_s());
      in.r_ddot_rad_s2 = to_vec(operator_reference_->r_ddot_rad_s2());
      if (operator_event_pending_) {
        controller_->on_event(t);
        operator_event_pending_ = false;
      }
    }
  }
  if (!operator_active) {
    while (next_event_ < events_.size() && events_[next_event_] <= t + 0.5 * dt) {
      controller_->on_event(t);
      ++next_event_;
    }
    in.r_rad = s.reference.value(t);
    in.r_dot_rad_s = s.reference.velocity(t);
    in.r_ddot_rad_s2 = s.reference.acceleration(t);
  }
  in.y_rad = y;
  if (e.observer_active()) {
    in.xi_hat = to_vec(e.xi_hat());
    in.fs_hat = to_vec(e.fs_hat_rad());
    in.fa_hat = to_vec(e.fa_hat_nm());
    in.e_y = to_vec(e.e_y_rad());
  }
  const core::controller::ControlOutput& c = controller_->step(in, dt);
  if (!c.u_nm.allFinite() && ++non_finite_ <= 20)
    log().error("step {}: the control law produced a non-finite u; the plant will reject it", k);

  idl::ActuatorCommand cmd;
  cmd.stamp().k(k);
  cmd.stamp().t_s(t);
  cmd.controller(controller_name_);
  cmd.r_rad(to_array<2>(in.r_rad));
  cmd.u_nm(to_array<2>(c.u_nm));
  cmd.u_s_nm(to_array<2>(c.u_s_nm));
  cmd.saturated(c.saturated);
  cmd.delta(to_array<2>(c.delta));
  cmd.rho(c.rho);
  cmd.dnn_output_norm(c.dnn_output_norm);
  cmd.dnn_weight_norm(c.dnn_weight_norm);
  cmd.theta_hat_rad(to_array<2>(c.theta_hat_rad));
  cmd.theta_dot_hat_rad_s(to_array<2>(c.theta_dot_hat_rad_s));
  cmd.stamp().wall_ns(monotonic_ns());
  publish(command_writer_, cmd, log());
  command_tap_->add(cmd);
  set_progress(k, t);
  ++steps_done_;
}

void ControllerService::advance() {
  idl::StateEstimate e;
  if (options().clock == ClockMode::kLockstep) {
    while (next_k_ < steps() && estimates_.try_take(next_k_, e)) {
      step(next_k_, e);
      ++next_k_;
      driver_.stepped();
    }
    return;
  }
  std::uint64_t k = 0;  // realtime: the newest estimate
  if (!estimates_.try_take_newest(last_k_, e, k)) return;
  step(k, e);
  last_k_ = k;
  next_k_ = k + 1;
  driver_.stepped();
}

void ControllerService::run() {
  set_state(idl::SERVICE_STATE_RUNNING);
  // The steps run in the listener that delivers the estimate (step_driver.hpp).
  drive(
      driver_, [this] { advance(); }, [this] { return next_k_.load() >= steps(); },
      [this] { command_tap_->flush_if_due(monotonic_ns()); },
      [this](double waited_s) {
        return fmt::format("no state estimate for step {} within {:g} s: is the estimator running?", next_k_.load(),
                           waited_s);
      });
}

void ControllerService::deactivate() {
  log().info("{} commands published ({} non-finite); estimates {} taken, {} rejected, {} stale", steps_done_, non_finite_,
             estimate_listener_ ? estimate_listener_->counters().samples.load() : 0,
             estimate_listener_ ? estimate_listener_->counters().rejected.load() : 0,
             estimate_listener_ ? estimate_listener_->counters().stale.load() : 0);
}

int controller_main(int argc, char** argv) {
  ControllerService service;
  return service.main(argc, argv);
}

}  // namespace ptsurg::services
