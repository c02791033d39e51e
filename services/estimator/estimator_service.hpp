#pragma once
// The estimator service: core::observer::PtObserver (eqs. 31–47) on the bus.
//
// Per step k, as core/sim/simulator.cpp step 2:
//   ξ̂_k = observer.step({t_k, y_k, u_s,k−1}, k == 0 ? 0 : dt)       (reset at the first step)
// with y_k from JointMeasurement k and u_s,k−1 from ActuatorCommand k−1 (0 at k = 0),
// or, with observer.input = applied, the u_τ(t_{k−1}) the plant reports with y_k.
// Lockstep waits for both; realtime takes the newest measurement and the newest
// command received so far. Controllers without an observer (smc, pid) get the
// measurement passed through (observer_active = false).
//
// Inputs:  ptsurg/joint_measurement (y), ptsurg/actuator_command (u_s)
// Outputs: ptsurg/state_estimate

#include "core/observer/pt_observer.hpp"
#include "services/common/service.hpp"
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

 private:
  void step(std::uint64_t k, const idl::JointMeasurement& m, const core::Vec2& u_s_prev, double dt);

  bool use_observer_ = false;
  bool observer_applied_ = false;  ///< observer.input = applied: u_τ from the measurement
  std::unique_ptr<core::observer::PtObserver> observer_;
  std::vector<TopicTiming> timing_;
  bool first_ = true;

  dds::DataWriter* estimate_writer_ = nullptr;
  dds::DataReader* measurement_reader_ = nullptr;
  dds::DataReader* command_reader_ = nullptr;
  std::unique_ptr<TopicListener<idl::JointMeasurement>> measurement_listener_;
  std::unique_ptr<TopicListener<idl::ActuatorCommand>> command_listener_;
  StepMailbox<idl::JointMeasurement> measurements_;
  StepMailbox<core::Vec2> u_s_;
  std::atomic<std::int64_t> last_measurement_k_{-1};
  std::atomic<std::int64_t> last_command_k_{-1};
  std::uint64_t steps_done_ = 0;
};

}  // namespace ptsurg::services
