#pragma once
// The DDS topic names of ptsurg, one per IDL type (idl/*.idl). No DDS here, so
// pure code (timing_qos) can name topics too; the type traits are in dds_types.hpp.
//
//   topic                      type               writer        readers
//   ptsurg/joint_measurement   JointMeasurement   plant         estimator
//   ptsurg/state_estimate      StateEstimate      estimator     controller
//   ptsurg/actuator_command    ActuatorCommand    controller    plant
//   ptsurg/reference_command   ReferenceCommand   console       controller, supervisor
//   ptsurg/ground_truth        GroundTruth        plant (sim)   (drills, tests; the monitors read its tap)
//   ptsurg/tap/<loop topic>    <Type>Tap          its writer    supervisor, recorder (idl/tap.idl)
//   ptsurg/fault_command       FaultCommand       drill console plant, supervisor
//   ptsurg/heartbeat           Heartbeat          every service supervisor, launcher, plant
//   ptsurg/alarm               Alarm              supervisor    console
//   ptsurg/alarm_ack           AlarmAck           console       supervisor
//   ptsurg/safety_command      SafetyCommand      supervisor    plant

namespace ptsurg::services::topics {

inline constexpr const char* kJointMeasurement = "ptsurg/joint_measurement";
inline constexpr const char* kStateEstimate = "ptsurg/state_estimate";
inline constexpr const char* kActuatorCommand = "ptsurg/actuator_command";
inline constexpr const char* kReferenceCommand = "ptsurg/reference_command";
inline constexpr const char* kGroundTruth = "ptsurg/ground_truth";
inline constexpr const char* kFaultCommand = "ptsurg/fault_command";
inline constexpr const char* kHeartbeat = "ptsurg/heartbeat";
inline constexpr const char* kAlarm = "ptsurg/alarm";
inline constexpr const char* kAlarmAck = "ptsurg/alarm_ack";
inline constexpr const char* kSafetyCommand = "ptsurg/safety_command";
inline constexpr const char* kJointMeasurementTap = "ptsurg/tap/joint_measurement";
inline constexpr const char* kStateEstimateTap = "ptsurg/tap/state_estimate";
inline constexpr const char* kActuatorCommandTap = "ptsurg/tap/actuator_command";
inline constexpr const char* kGroundTruthTap = "ptsurg/tap/ground_truth";

}  // namespace ptsurg::services::topics
