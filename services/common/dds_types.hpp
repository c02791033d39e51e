#pragma once
// The IDL types (generated into the build tree from idl/*.idl) with their topic
// names and endpoint profiles, and conversions between IDL arrays and core's
// Eigen vectors.

#include "core/common.hpp"
#include "services/common/topics.hpp"

#include "idl/alarmPubSubTypes.h"
#include "idl/commandPubSubTypes.h"
#include "idl/estimatePubSubTypes.h"
#include "idl/faultPubSubTypes.h"
#include "idl/ground_truthPubSubTypes.h"
#include "idl/heartbeatPubSubTypes.h"
#include "idl/measurementPubSubTypes.h"
#include "idl/referencePubSubTypes.h"
#include "idl/safetyPubSubTypes.h"
#include "idl/tapPubSubTypes.h"

#include <array>
#include <cmath>

namespace ptsurg::services {

/// The endpoint profiles of deploy/qos/ptsurg_qos.xml.
///   kLoop     timed loop topics        kState    last sample per key (heartbeats)
///   kEvent    operator / drill events  kAlarm    last sample per alarm id, many ids
///   kRequest  operator requests: reliable but VOLATILE, never replayed
///   kTap      loop taps: batches of loop samples for the monitors (idl/tap.idl)
enum class EndpointKind { kLoop, kState, kEvent, kAlarm, kRequest, kTap };

template <class T>
struct TopicTraits;

#define PTSURG_TOPIC_TRAITS(Type, topic_name, kind_)        \
  template <>                                              \
  struct TopicTraits<idl::Type> {                          \
    using PubSubType = idl::Type##PubSubType;              \
    static constexpr const char* name = topic_name;        \
    static constexpr const char* type = #Type;             \
    static constexpr EndpointKind kind = kind_;            \
  }

PTSURG_TOPIC_TRAITS(JointMeasurement, topics::kJointMeasurement, EndpointKind::kLoop);
PTSURG_TOPIC_TRAITS(StateEstimate, topics::kStateEstimate, EndpointKind::kLoop);
PTSURG_TOPIC_TRAITS(ActuatorCommand, topics::kActuatorCommand, EndpointKind::kLoop);
PTSURG_TOPIC_TRAITS(GroundTruth, topics::kGroundTruth, EndpointKind::kLoop);
PTSURG_TOPIC_TRAITS(ReferenceCommand, topics::kReferenceCommand, EndpointKind::kEvent);
PTSURG_TOPIC_TRAITS(FaultCommand, topics::kFaultCommand, EndpointKind::kEvent);
PTSURG_TOPIC_TRAITS(Heartbeat, topics::kHeartbeat, EndpointKind::kState);
PTSURG_TOPIC_TRAITS(Alarm, topics::kAlarm, EndpointKind::kAlarm);
PTSURG_TOPIC_TRAITS(AlarmAck, topics::kAlarmAck, EndpointKind::kRequest);
PTSURG_TOPIC_TRAITS(SafetyCommand, topics::kSafetyCommand, EndpointKind::kEvent);
PTSURG_TOPIC_TRAITS(JointMeasurementTap, topics::kJointMeasurementTap, EndpointKind::kTap);
PTSURG_TOPIC_TRAITS(StateEstimateTap, topics::kStateEstimateTap, EndpointKind::kTap);
PTSURG_TOPIC_TRAITS(ActuatorCommandTap, topics::kActuatorCommandTap, EndpointKind::kTap);
PTSURG_TOPIC_TRAITS(GroundTruthTap, topics::kGroundTruthTap, EndpointKind::kTap);

#undef PTSURG_TOPIC_TRAITS

/// The tap (batch) type of a loop sample type: TapOf<idl::JointMeasurement>::type.
template <class T>
struct TapOf;
template <> struct TapOf<idl::JointMeasurement> { using type = idl::JointMeasurementTap; };
template <> struct TapOf<idl::StateEstimate> { using type = idl::StateEstimateTap; };
template <> struct TapOf<idl::ActuatorCommand> { using type = idl::ActuatorCommandTap; };
template <> struct TapOf<idl::GroundTruth> { using type = idl::GroundTruthTap; };

/// Most samples in one tap (the bound of the sequences in idl/tap.idl).
inline constexpr std::size_t kTapMaxSamples = 64;
/// Most reader reports in one tap.
inline constexpr std::size_t kTapMaxReaders = 4;

// ---------------------------------------------------------------- conversions
// Doubles go over the wire unchanged, so these are exact.

template <std::size_t N>
inline Eigen::Matrix<double, static_cast<int>(N), 1> to_vec(const std::array<double, N>& a) {
  Eigen::Matrix<double, static_cast<int>(N), 1> v;
  for (std::size_t i = 0; i < N; ++i) v(static_cast<Eigen::Index>(i)) = a[i];
  return v;
}

template <std::size_t N, class Derived>
inline std::array<double, N> to_array(const Eigen::MatrixBase<Derived>& v) {
  std::array<double, N> a{};
  for (std::size_t i = 0; i < N; ++i) a[i] = v(static_cast<Eigen::Index>(i));
  return a;
}

template <std::size_t N>
inline bool all_finite(const std::array<double, N>& a) {
  for (double x : a)
    if (!std::isfinite(x)) return false;
  return true;
}

const char* to_string(idl::ServiceState s);

}  // namespace ptsurg::services
