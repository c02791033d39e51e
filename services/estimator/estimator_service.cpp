#include "services/estimator/estimator_service.hpp"

#include "services/common/clock.hpp"
#include "services/common/sample_checks.hpp"

#include <fmt/format.h>

namespace ptsurg::services {

using core::Vec2;
using core::Vec4;

void EstimatorService::configure() {
  const auto& s = scenario();
  use_observer_ = s.uses_observer();  // ptftc, or a baseline fed the observer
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
  for (const std::size_t i : {0, 1})
    log().info("QoS {} ({})", describe(timing_[i]), policy.deadline ? "applied" : "lockstep: logged, not applied");
  estimate_writer_ = participant().writer<idl::StateEstimate>(&timing_[1], policy);
  measurement_listener_ = std::make_unique<TopicListener<idl::JointMeasurement>>(
      topics::kJointMeasurement, logger(),
      [this, dt](const idl::JointMeasurement& m, const dds::SampleInfo&) {
        std::string r = check_measurement(m, dt);
        if (!r.empty()) return Verdict(std::move(r));
        if (static_cast<std::int64_t>(m.stamp().k()) <= last_measurement_k_.load())
          return Verdict::stale(fmt::format("out of order: step {} after step {}", m.stamp().k(), last_measurement_k_.load()));
        return Verdict();
      },
      [this](const idl::JointMeasurement& m, const dds::SampleInfo&) {
        last_measurement_k_ = static_cast<std::int64_t>(m.stamp().k());
        measurements_.put(m.stamp().k(), m);
        driver_.poke();
      });
  measurement_reader_ =
      participant().reader<idl::JointMeasurement>(measurement_listener_.get(), &timing_[0], policy);
  estimate_tap_ = std::make_unique<LoopTap<idl::StateEstimate>>(participant(), name(), timing_[1], policy, log());
  estimate_tap_->report(topics::kJointMeasurement, measurement_listener_->counters());
}

std::vector<std::string> EstimatorService::unmatched() const {
  std::vector<std::string> missing;
  if (matched_count(measurement_reader_) == 0) missing.emplace_back(topics::kJointMeasurement);
  if (matched_count(estimate_writer_) == 0) missing.emplace_back(topics::kStateEstimate);
  return missing;
}

void EstimatorService::step(std::uint64_t k, const idl::JointMeasurement& m, const Vec2& u_s_prev, double dt,
                            std::uint64_t periods) {
  const double t = m.stamp().t_s();
  const Vec2 y = to_vec(m.y_rad());
  idl::StateEstimate e;
  e.stamp().k(k);
  e.stamp().t_s(t);
  e.y_rad(m.y_rad());
  e.observer_active(use_observer_);
  if (use_observer_) {
    if (first_) observer_->reset(t, y);  // observer.initial_estimate
    // A gap (realtime: measurements missed) is stepped period by period with the
    // newest y and u held, never in one step over the gap (pt_observer.hpp).
    const core::observer::ObserverOutput& o =
        first_ ? observer_->step({t, y, u_s_prev}, 0.0) : observer_->step_over_gap({t, y, u_s_prev}, dt, periods);
    if (!first_ && periods > 1) gap_periods_ += periods - 1;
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
  estimate_tap_->add(e);
  set_progress(k, t);
  ++steps_done_;
}

void EstimatorService::advance() {
  const double dt = scenario().sim.dt_s;
  // The observer's input u_{k−1} comes with measurement k: the command the plant
  // took for step k − 1 (u_s), or the signal its actuator applied (u_τ).
  auto input = [this](const idl::JointMeasurement& m) {
    return to_vec(observer_applied_ ? m.u_applied_nm() : m.u_s_nm());
  };
  idl::JointMeasurement m;
  if (options().clock == ClockMode::kLockstep) {
    while (next_k_ < steps() && measurements_.try_take(next_k_, m)) {
      step(next_k_, m, input(m), dt, 1);
      ++next_k_;
      driver_.stepped();
    }
    return;
  }
  std::uint64_t k = 0;  // realtime: the newest measurement
  if (!measurements_.try_take_newest(last_k_, m, k)) return;
  step(k, m, input(m), dt, last_k_ ? k - *last_k_ : 1);
  last_k_ = k;
  next_k_ = k + 1;
  driver_.stepped();
}

void EstimatorService::run() {
  set_state(idl::SERVICE_STATE_RUNNING);
  // The steps run in the listener that delivers the measurement (step_driver.hpp).
  drive(
      driver_, [this] { advance(); }, [this] { return next_k_.load() >= steps(); },
      [this] { estimate_tap_->flush_if_due(monotonic_ns()); },
      [this](double waited_s) {
        return fmt::format("no measurement for step {} within {:g} s: is the plant running?", next_k_.load(), waited_s);
      });
}

void EstimatorService::deactivate() {
  const TopicCounters* c = measurement_listener_ ? &measurement_listener_->counters() : nullptr;
  log().info("{} estimates published; measurements {} taken, {} rejected, {} stale; {} periods stepped over gaps",
             steps_done_, c ? c->samples.load() : 0, c ? c->rejected.load() : 0, c ? c->stale.load() : 0,
             gap_periods_);
}

int estimator_main(int argc, char** argv) {
  EstimatorService service;
  return service.main(argc, argv);
}

}  // namespace ptsurg::services
