#include "core/loop/supervisor_stage.hpp"

namespace ptsurg::core::loop {

SupervisorStage::SupervisorStage(const safety::SafetyConfig& config, const safety::SupervisorSetup& setup)
    : supervisor_(config, setup) {}

SupervisorStage::Output SupervisorStage::step(const safety::SupervisorInput& in, double t_s) {
  Output out;
  out.transitions = supervisor_.step(in, t_s);
  out.hold = interlock_.on_transitions(out.transitions);
  if (out.hold) out.action = SafetyAction::kHold;
  return out;
}

}  // namespace ptsurg::core::loop
