#pragma once
// The estimator service: core::observer::PtObserver (eqs. 31–47) on the bus.
//
// Per step k, as core/sim/simulator.cpp step 2:
//   ξ̂_k = observer.step({t_k, y_k, u_s,k−1}, k == 0 ? 0 : dt)       (reset at the first step)
// with y_k and u_s,k−1 from JointMeasurement k: the plant reports with each
// measurement the command it took for the step before (u_s of ActuatorCommand
// k−1, 0 at k = 0), or, with observer.input = applied, the u_τ(t_{k−1}) its
// actuator applied. Lockstep steps every measurement in order; realtime takes the
// newest, and steps the observer over a gap of n periods n times with the newest
// measurement held (PtObserver::step_over_gap). The step runs in the measurement's
// listener (step_driver.hpp).
// Controllers without an observer (smc, pid) get the measurement passed through
// (observer_active = false).
//
// Inputs:  ptsurg/joint_measurement (y, u_s or u_τ)
// Outputs: ptsurg/state_estimate and its tap (idl/tap.idl: with the measurement reader's health)

#include "core/observer/pt_observer.hpp"
#include "services/common/loop_tap.hpp"
#include "services/common/service.hpp"
#include "services/common/step_driver.hpp"
#include "services/common/step_mailbox.hpp"
#include "services/common/topic_listener.hpp"

#include <memory>
#include <optional>

namespace ptsurg::services {

class EstimatorService : public Service {
 public:
  EstimatorService() : Service("estimator") {}

 protected:
  void configure() override;
  void activate() override;
  std::vector<std::string> unmatched() const override;
  void run() override;
  void deactivate() override;
  void flush_taps() override {
    driver_.halt();  // no step after this, even if run() ended by an exception
    if (estimate_tap_) estimate_tap_->finish();
  }

 private:
  /// Step k, `periods` after the last one done (> 1: realtime, measurements missed).
  void step(std::uint64_t k, const idl::JointMeasurement& m, const core::Vec2& u_s_prev, double dt,
            std::uint64_t periods);
  /// Every step whose inputs are in (StepDriver, under its mutex).
  void advance();

  bool use_observer_ = false;
  bool observer_applied_ = false;  ///< observer.input = applied: u_τ from the measurement
  std::unique_ptr<core::observer::PtObserver> observer_;
  std::vector<TopicTiming> timing_;
  bool first_ = true;

  dds::DataWriter* estimate_writer_ = nullptr;
  std::unique_ptr<LoopTap<idl::StateEstimate>> estimate_tap_;
  dds::DataReader* measurement_reader_ = nullptr;
  std::unique_ptr<TopicListener<idl::JointMeasurement>> measurement_listener_;
  StepMailbox<idl::JointMeasurement> measurements_;
  StepDriver driver_;
  std::atomic<std::uint64_t> next_k_{0};     ///< lockstep: the next step to do; realtime: after the last done
  std::optional<std::uint64_t> last_k_;      ///< realtime: the last step done (driver only)
  std::atomic<std::int64_t> last_measurement_k_{-1};
  std::uint64_t steps_done_ = 0;
  std::uint64_t gap_periods_ = 0;  ///< realtime: missed measurements stepped over (held input)
};

}  // namespace ptsurg::services
