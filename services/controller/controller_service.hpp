#pragma once
// The controller service: the law core::sim::make_controller builds for the
// scenario (ptftc, eqs. 56–79, or the smc / pid baselines) on the bus.
//
// Per step k, as core/sim/simulator.cpp step 3:
//   reset at the first step; on_event at each reference step t_e ≤ t_k + dt/2;
//   u_k = controller.step({t_k, r(t_k), ṙ, r̈, y_k, ξ̂_k, ξ̂_fs,k, f̂_a,k, e_y,k}, dt)
// with the estimate from StateEstimate k. The reference is the scenario's
// profile until a ReferenceCommand arrives; from then on the operator's newest
// setpoint (its `event` flag restarts the time base like a scenario step).
//
// Inputs:  ptsurg/state_estimate, ptsurg/reference_command
// Outputs: ptsurg/actuator_command (u, u_s, saturation, Δ, ρ, and the r and
//          estimate the law used), and its tap (idl/tap.idl: with the health of the
//          StateEstimate reader)

#include "core/controller/controller.hpp"
#include "services/common/loop_tap.hpp"
#include "services/common/service.hpp"
#include "services/common/step_driver.hpp"
#include "services/common/step_mailbox.hpp"
#include "services/common/topic_listener.hpp"

#include <memory>
#include <optional>

namespace ptsurg::services {

class ControllerService : public Service {
 public:
  ControllerService() : Service("controller") {}

 protected:
  void configure() override;
  void activate() override;
  std::vector<std::string> unmatched() const override;
  void run() override;
  void deactivate() override;
  void flush_taps() override {
    driver_.halt();  // no step after this, even if run() ended by an exception
    if (command_tap_) command_tap_->finish();
  }

 private:
  void step(std::uint64_t k, const idl::StateEstimate& e);
  /// Every step whose estimate is in (StepDriver, under its mutex).
  void advance();

  std::unique_ptr<core::controller::Controller> controller_;
  std::string controller_name_;
  std::vector<double> events_;
  std::size_t next_event_ = 0;
  std::vector<TopicTiming> timing_;
  bool first_ = true;

  dds::DataWriter* command_writer_ = nullptr;
  std::unique_ptr<LoopTap<idl::ActuatorCommand>> command_tap_;
  dds::DataReader* estimate_reader_ = nullptr;
  std::unique_ptr<TopicListener<idl::StateEstimate>> estimate_listener_;
  std::unique_ptr<TopicListener<idl::ReferenceCommand>> reference_listener_;
  StepMailbox<idl::StateEstimate> estimates_;
  StepDriver driver_;
  std::atomic<std::uint64_t> next_k_{0};  ///< lockstep: the next step to do; realtime: after the last done
  std::optional<std::uint64_t> last_k_;   ///< realtime: the last step done (driver only)
  std::atomic<std::int64_t> last_estimate_k_{-1};

  std::mutex reference_mutex_;
  std::optional<idl::ReferenceCommand> operator_reference_;
  bool operator_event_pending_ = false;
  std::uint64_t steps_done_ = 0;
  std::uint64_t non_finite_ = 0;
};

}  // namespace ptsurg::services
