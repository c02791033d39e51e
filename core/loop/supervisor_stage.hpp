#pragma once
// SupervisorStage: the safety supervisor (core/safety/supervisor.hpp) with the
// safety interlock (safety_interlock.hpp). Fed one step's samples, it returns the
// alarm transitions of the step and the SafetyAction for the plant: HOLD when a
// hold-causing alarm is raised (once per hold). `ptsurg sim` routes that action to
// the PlantStage at the start of the next step; the supervisor service journals and
// publishes it as a SafetyCommand (services/supervisor, which also answers RESUME
// through interlock()).
//
// Inputs:  core::safety::SupervisorInput (StateEstimate, ActuatorCommand, events,
//          topic health, heartbeats), the loop time t_k
// Outputs: the step's AlarmTransitions; SafetyAction HOLD with its cause

#include "core/loop/plant_stage.hpp"
#include "core/loop/safety_interlock.hpp"
#include "core/safety/supervisor.hpp"

#include <optional>
#include <span>

namespace ptsurg::core::loop {

class SupervisorStage {
 public:
  struct Output {
    std::span<const safety::AlarmTransition> transitions;  ///< valid until the next call
    SafetyAction action = SafetyAction::kNone;
    std::optional<HoldCommand> hold;  ///< with action == kHold: its cause
  };

  SupervisorStage(const safety::SafetyConfig& config, const safety::SupervisorSetup& setup);

  Output step(const safety::SupervisorInput& in, double t_s);

  const safety::Supervisor& supervisor() const { return supervisor_; }
  SafetyInterlock& interlock() { return interlock_; }

 private:
  safety::Supervisor supervisor_;
  SafetyInterlock interlock_;
};

}  // namespace ptsurg::core::loop
