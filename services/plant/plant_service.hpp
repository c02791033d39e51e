#pragma once
// The plant service: the robot's face on the bus and the loop's time master.
//
// Owns core::sim::Plant (RK4 of eqs. 5–7), the ActuatorChannel and SensorChannel
// of eq. (9), and runs, per control step k (t_k = k·dt), the plant's share of
// core/sim/simulator.cpp in the same order:
//
//   1. sensor.push_truth(t_k, θ); y_k = sensor.measure(t_k)    → JointMeasurement k
//      (with u_τ(t_{k−1}), the signal the actuator applied at the previous step)
//   2. wait for ActuatorCommand k (lockstep: indefinitely, up to --step-timeout-s;
//      realtime: until 0.9 T_s after the period's absolute deadline)
//   3. actuator.push_command(t_k, u_k)  — u_k is the last valid command if the
//      command of step k is missing, non-finite or out of range (command_held)
//   4. GroundTruth k (θ, θ̇, f_a, f_s, τ, h, F, tip, realtime diagnostics)
//   5. plant.advance over [t_k, t_k + dt]
//
// Before step 0 it waits until the services named by --require report READY on
// ptsurg/heartbeat. A FaultCommand starts, stops or changes one channel profile;
// it takes effect at the start of the next step (channel_set.hpp). The timing QoS
// stays the one computed from the scenario's delay bounds: a drill that exceeds
// them is what the supervisor's delay-bound alarm is for.
//
// Safe hold (docs/safety.md): the policy is core::loop::PlantGuard's (run/hold modes,
// last valid command, command deadline). In HOLD the plant applies
// core::safety::HoldLaw — the nominal static force at the posture it measured when
// the hold began — and ignores the controller until a SafetyCommand RESUME. It enters HOLD
//   - on a SafetyCommand HOLD, at the start of the next step (within one period);
//   - by itself when no valid command has arrived for the ActuatorCommand deadline
//     (timing_qos.hpp; realtime, wall time), or, under lockstep, within
//     --step-timeout-s; the lockstep run then goes on in HOLD at real-time pace.
// The mode is in every JointMeasurement (RUN, HOLD_SUPERVISOR,
// HOLD_COMMAND_DEADLINE) and in the heartbeat's detail. STOP ends the run.
//
// Inputs:  ptsurg/actuator_command, ptsurg/safety_command, ptsurg/fault_command, ptsurg/heartbeat
// Outputs: ptsurg/joint_measurement, ptsurg/ground_truth and their taps (idl/tap.idl;
//          the JointMeasurement tap reports the plant's ActuatorCommand reader)

#include "core/loop/plant_guard.hpp"
#include "core/sim/plant.hpp"
#include "services/plant/channel_set.hpp"
#include "services/common/loop_tap.hpp"
#include "services/common/service.hpp"
#include "services/common/step_driver.hpp"
#include "services/common/step_mailbox.hpp"
#include "services/common/topic_listener.hpp"

#include <map>
#include <memory>
#include <optional>

namespace ptsurg::services {

class PlantService : public Service {
 public:
  PlantService() : Service("plant") {}

 protected:
  void add_options(CLI::App& app) override;
  void configure() override;
  void activate() override;
  std::vector<std::string> unmatched() const override;
  void run() override;
  void deactivate() override;
  void flush_taps() override;

 private:
  struct ReceivedCommand {
    idl::ActuatorCommand command;
    std::int64_t received_ns = 0;
  };
  struct StepResult {
    bool held = false;
    std::int64_t latency_ns = 0;
    std::int64_t jitter_ns = 0;
    bool period_missed = false;
  };

  void wait_for_required_services();
  Verdict check_command_sample(const idl::ActuatorCommand& c, const dds::SampleInfo& info);
  void publish_measurement(std::uint64_t k, double t);
  /// Applies command k (or holds), publishes GroundTruth k, integrates one period.
  void finish_step(std::uint64_t k, double t, const ReceivedCommand* cmd, StepResult r);
  void run_lockstep();
  /// Lockstep: step k's start (faults, SafetyCommands, measurement k) and end
  /// (finish_step, then the next start); under the driver's mutex.
  void begin_step(std::uint64_t k);
  void end_step(std::uint64_t k, const ReceivedCommand* cmd);
  /// Lockstep: every step whose command is in (StepDriver, in the command listener).
  void advance_lockstep();
  void run_realtime();
  std::string check_fault_sample(const idl::FaultCommand& f) const;
  void apply_fault_commands(std::uint64_t k);
  /// Applies a pending SafetyCommand at the start of step k.
  void apply_safety_commands(std::uint64_t k);
  void enter_hold(std::uint64_t k, idl::PlantMode mode, const std::string& reason);
  bool holding() const { return guard_->holding(); }
  idl::PlantMode mode() const { return static_cast<idl::PlantMode>(guard_->mode()); }

  std::vector<std::string> required_;
  std::unique_ptr<core::sim::Plant> plant_;
  std::unique_ptr<ChannelSet> channels_;
  std::vector<TopicTiming> timing_;

  dds::DataWriter* measurement_writer_ = nullptr;
  dds::DataWriter* truth_writer_ = nullptr;
  MatchCounter truth_readers_;  ///< GroundTruth is written only while someone reads it
  std::unique_ptr<LoopTap<idl::JointMeasurement>> measurement_tap_;
  std::unique_ptr<LoopTap<idl::GroundTruth>> truth_tap_;
  dds::DataReader* command_reader_ = nullptr;
  std::unique_ptr<TopicListener<idl::ActuatorCommand>> command_listener_;
  std::unique_ptr<TopicListener<idl::Heartbeat>> heartbeat_listener_;
  std::unique_ptr<TopicListener<idl::SafetyCommand>> safety_listener_;
  std::unique_ptr<TopicListener<idl::FaultCommand>> fault_listener_;
  std::mutex faults_mutex_;
  std::vector<idl::FaultCommand> pending_faults_;
  std::uint64_t faults_applied_ = 0, faults_refused_ = 0;

  StepMailbox<ReceivedCommand> commands_;
  StepMailbox<bool> rejected_;  ///< steps whose command, from the controller's writer, was bad
  StepDriver driver_;                      ///< lockstep: steps run in the command listener
  std::atomic<std::uint64_t> step_k_{0};   ///< lockstep: the step whose command is awaited
  std::atomic<bool> paced_{false};         ///< lockstep: held, so the run thread paces the steps
  std::atomic<std::uint64_t> awaited_k_{0};
  std::optional<dds::InstanceHandle_t> controller_writer_;

  std::mutex heartbeats_mutex_;
  std::map<std::string, idl::ServiceState> heartbeats_;

  std::mutex safety_mutex_;
  std::vector<idl::SafetyCommand> pending_safety_;  ///< from the listener, applied by the step loop
  std::atomic<bool> safety_pending_{false};         ///< pending_safety_ is not empty
  /// Mode, fallback command and command deadline (on the monotonic clock, in s);
  /// the stepping thread only (lockstep: under driver_).
  std::unique_ptr<core::loop::PlantGuard> guard_;
  core::Vec2 last_y_ = core::Vec2::Zero();          ///< the measurement of the current step
  double command_deadline_s_ = 0.0;

  core::Vec2 u_applied_prev_ = core::Vec2::Zero();  ///< u_τ(t_{k−1}), the drive's report
  core::Vec2 u_s_prev_ = core::Vec2::Zero();        ///< u_s taken for step k−1 (JointMeasurement::u_s_nm)
  std::atomic<std::uint32_t> commands_rejected_{0};  ///< malformed, non-finite or out of range
  std::atomic<std::uint32_t> commands_late_{0};      ///< for a step already done
  std::uint64_t periods_missed_ = 0;
  std::vector<std::int64_t> latencies_ns_;  ///< realtime: per command received in its window
  std::vector<std::uint64_t> missed_steps_;  ///< realtime: steps without their command in the window
  std::uint64_t steps_done_ = 0;
};

}  // namespace ptsurg::services
