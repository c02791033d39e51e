#pragma once
// The scenario's `safety:` section: the alarm model and every detector of the
// supervisor, each with its threshold, persistence and clearing hysteresis.
// Priorities and kinds are not configurable (alarm.hpp, docs/safety.md): a scenario
// file must not be able to demote a high-priority condition.

#include "core/safety/actuator_fault_detector.hpp"
#include "core/safety/alarm_model.hpp"
#include "core/safety/deadline_monitor.hpp"
#include "core/safety/delay_monitor.hpp"
#include "core/safety/invalid_data_monitor.hpp"
#include "core/safety/saturation_detector.hpp"
#include "core/safety/sensor_fault_detector.hpp"
#include "core/safety/service_monitor.hpp"

#include <string>

namespace ptsurg::core::safety {

struct SafetyConfig {
  bool enabled = true;  ///< run the supervisor in `ptsurg sim` (ptftc only: it needs the observer)
  AlarmModelConfig alarms{};
  SensorFaultConfig sensor_fault{};
  ActuatorFaultConfig actuator_fault{};
  PtDeadlineConfig pt_deadline{};
  DelayBoundConfig delay{};
  ServiceConfig services{};
  SaturationConfig saturation{};
  InvalidDataConfig invalid_data{};

  void validate(const std::string& prefix = "safety") const;
};

}  // namespace ptsurg::core::safety
