#include "services/estimator/estimator_service.hpp"

#include "services/common/clock.hpp"
#include "services/common/sample_checks.hpp"

#include <fmt/format.h>

namespace ptsurg::services {

using core::Vec2;
using core::Vec4;

void EstimatorService::configure() {
  const auto& s = scenario();
  use_observer_ = s.controller == core::controller::ControllerKind::kPtftc;
  observer_applied_ = s.observer.input == core::observer::ObserverInputSource::kApplied;
  if (use_observer_) observer_ = std::make_unique<core::observer::PtObserver>(s.observer, s.robot);
  timing_ = loop_timing(s, options().qos_margin_s);
  log().info("{}", !use_observer_ ? "controller without observer: measurements passed through"
                   : observer_applied_ ? "prescribed-time observer driven by the applied signal u_tau"
                                       : "prescribed-time observer driven by the commanded u_s");
}

void EstimatorService::activate() {
  const TimingPolicy policy = timing_policy();
  const double dt = scenario().sim.dt_s;
  estimate_writer_ = participant().writer<idl::StateEstimate>(&timing_[1], policy);
  measurement_listener_ = std::make_unique<TopicListener<idl::JointMeasurement>>(
      topics::kJointMeasurement, logger(),
      [this, dt](const idl::JointMeasurement& m, const dds::SampleInfo&) {
        std::string r = check_measurement(m, dt);
        if (r.empty() && static_cast<std::int64_t>(m.stamp().k()) <= last_measurement_k_.load())
          r = fmt::format("out of order: step {} after step {}", m.stamp().k(), last_measurement_k_.load());
        return r;
      },
      [this](const idl::JointMeasurement& m, const dds::SampleInfo&) {
        last_measurement_k_ = static_cast<std::int64_t>(m.stamp().k());
        measurements_.put(m.stamp().k(), m);
      });
  measurement_reader_ =
      participant().reader<idl::JointMeasurement>(measurement_listener_.get(), &timing_[0], policy);
  const Vec2 u_max = scenario().channels.u_max_nm;
  command_listener_ = std::make_unique<TopicListener<idl::ActuatorCommand>>(
      topics::kActuatorCommand, logger(),
      [this, dt, u_max](const idl::ActuatorCommand& c, const dds::SampleInfo&) {
        std::string r = check_command(c, dt, u_max);
        if (r.empty() && static_cast<std::int64_t>(c.stamp().k()) <= last_command_k_.load())
          r = fmt::format("out of order: step {} after step {}", c.stamp().k(), last_command_k_.load());
        return r;
      },
      [this](const idl::ActuatorCommand& c, const dds::SampleInfo&) {
        last_command_k_ = static_cast<std::int64_t>(c.stamp().k());
        u_s_.put(c.stamp().k(), to_vec(c.u_s_nm()));
      });
  command_reader_ = participant().reader<idl::ActuatorCommand>(command_listener_.get(), &timing_[2], policy);
}

std::vector<std::string> EstimatorService::unmatched() const {
  std::vector<std::string> missing;
  if (matched_count(measurement_reader_) == 0) missing.emplace_back(topics::kJointMeasurement);
  if (matched_count(estimate_writer_) == 0) missing.emplace_back(topics::kStateEstimate);
  if (matched_count(command_reader_) == 0) missing.emplace_back(topics::kActuatorCommand);
  return missing;
}

void EstimatorService::step(std::uint64_t k, const idl::JointMeasurement& m, const Vec2& u_s_prev, double dt) {
  const double t = m.stamp().t_s();
  const Vec2 y = to_vec(m.y_rad());
  idl::StateEstimate e;
  e.stamp().k(k);
  e.stamp().t_s(t);
  e.y_rad(m.y_rad());
  e.observer_active(use_observer_);
  if (use_observer_) {
    if (first_) observer_->reset(t, y, (Vec4() << y, Vec2::Zero()).finished());
    const core::observer::ObserverOutput& o = observer_->step({t, y, u_s_prev}, first_ ? 0.0 : dt);
    e.xi_hat(to_array<4>(o.xi_hat));
    e.fs_hat_rad(to_array<2>(o.fs_hat));
    e.fa_hat_nm(to_array<2>(o.fa_hat));
    e.e_y_rad(to_array<2>(o.e_y));
    e.rho_o(o.rho_o);
    e.bounds(o.bounds);
  }
  first_ = false;
  e.stamp().wall_ns(monotonic_ns());
  publish(estimate_writer_, e, log());
  set_progress(k, t);
  ++steps_done_;
}

void EstimatorService::run() {
  set_state(idl::SERVICE_STATE_RUNNING);
  const double dt = scenario().sim.dt_s;
  const auto step_timeout = std::chrono::duration<double>(options().step_timeout_s);
  const auto first_timeout = std::chrono::duration<double>(options().startup_timeout_s);
  if (options().clock == ClockMode::kLockstep) {
    for (std::uint64_t k = 0; k < steps() && !stop_requested(); ++k) {
      idl::JointMeasurement m;
      if (!measurements_.wait_take(k, m, k == 0 ? first_timeout : step_timeout, stop_flag())) {
        if (stop_requested()) return;
        throw RunError(fmt::format("no measurement for step {} within {:g} s: is the plant running?", k,
                                   k == 0 ? options().startup_timeout_s : options().step_timeout_s));
      }
      Vec2 u_s_prev = observer_applied_ ? to_vec(m.u_applied_nm()) : Vec2::Zero();
      if (k > 0 && use_observer_ && !observer_applied_ &&
          !u_s_.wait_take(k - 1, u_s_prev, step_timeout, stop_flag())) {
        if (stop_requested()) return;
        throw RunError(fmt::format("no command for step {} within {:g} s: is the controller running?", k - 1,
                                   options().step_timeout_s));
      }
      step(k, m, u_s_prev, dt);
    }
    return;
  }
  // realtime: the newest measurement, with the newest command seen so far.
  std::optional<std::uint64_t> last;
  while (!stop_requested() && (!last || *last + 1 < steps())) {
    idl::JointMeasurement m;
    std::uint64_t k = 0;
    if (!measurements_.wait_newest(last, m, k, last ? step_timeout : first_timeout, stop_flag())) {
      if (stop_requested()) return;
      throw RunError(fmt::format("no measurement after step {} within {:g} s: is the plant running?",
                                 last ? static_cast<long long>(*last) : -1LL, options().step_timeout_s));
    }
    Vec2 u_s_prev = Vec2::Zero();
    std::uint64_t kc = 0;
    if (observer_applied_)
      u_s_prev = to_vec(m.u_applied_nm());
    else
      u_s_.peek_newest(u_s_prev, kc);
    const double step_dt = last ? static_cast<double>(k - *last) * dt : 0.0;
    step(k, m, u_s_prev, step_dt);
    last = k;
  }
}

void EstimatorService::deactivate() {
  log().info("{} estimates published; measurements {} taken, {} dropped; commands {} taken, {} dropped",
             steps_done_, measurement_listener_ ? measurement_listener_->counters().samples.load() : 0,
             measurement_listener_ ? measurement_listener_->counters().rejected.load() : 0,
             command_listener_ ? command_listener_->counters().samples.load() : 0,
             command_listener_ ? command_listener_->counters().rejected.load() : 0);
}

int estimator_main(int argc, char** argv) {
  EstimatorService service;
  return service.main(argc, argv);
}

}  // namespace ptsurg::services
