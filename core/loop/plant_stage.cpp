#include "core/loop/plant_stage.hpp"

#include <cmath>

namespace ptsurg::core::loop {

void PlantStageConfig::validate() const {
  check::positive("sim.dt_s", dt_s);
  if (substeps < 1 || substeps > 100) throw ConfigError("sim.plant_substeps", "must be an integer in [1, 100]");
  channels.validate();
  guard.validate();
  if (!theta0_rad.allFinite()) throw ConfigError("initial.theta_rad", "must be finite");
  if (!theta_dot0_rad_s.allFinite()) throw ConfigError("initial.theta_dot_rad_s", "must be finite");
}

namespace {
const PlantStageConfig& validated(const PlantStageConfig& c) {
  c.validate();
  return c;
}
}  // namespace

PlantStage::PlantStage(const PlantStageConfig& config)
    : config_(validated(config)),
      plant_(config_.plant, config_.substeps),
      actuator_(config_.channels, config_.dt_s),
      sensor_(config_.channels, config_.dt_s, config_.theta0_rad),
      guard_(config_.guard) {
  plant_.reset(config_.theta0_rad, config_.theta_dot0_rad_s);
  guard_.reset(0.0);
}

void PlantStage::reset() {
  plant_.reset(config_.theta0_rad, config_.theta_dot0_rad_s);
  actuator_.reset();
  sensor_.reset(config_.theta0_rad);
  guard_.reset(0.0);
  state_ = State{};
}

const PlantStage::Measurement& PlantStage::measure(double t_s, SafetyAction safety) {
  Measurement& m = state_.last;
  m.t_s = t_s;
  sensor_.push_truth(t_s, plant_.theta_rad());
  m.y_rad = sensor_.measure(t_s);
  if (safety == SafetyAction::kHold) guard_.hold(PlantMode::kHoldSupervisor, m.y_rad);
  if (safety == SafetyAction::kResume) guard_.resume(t_s);
  m.u_applied_nm = state_.u_applied_prev;
  m.u_s_nm = state_.u_s_prev;
  m.mode = guard_.mode();
  return m;
}

const PlantStage::Truth& PlantStage::step(const Command* command, double dt_s) {
  const double t = state_.last.t_s;
  if (command == nullptr && guard_.deadline_expired(t)) guard_.hold(PlantMode::kHoldCommandDeadline, state_.last.y_rad);
  truth_.applied = guard_.apply(command ? &command->u_nm : nullptr, command ? &command->u_s_nm : nullptr, t);
  actuator_.push_command(t, truth_.applied.u);
  state_.u_applied_prev = actuator_.delayed_saturated(t);
  state_.u_s_prev = truth_.applied.u_s;

  Truth& g = truth_;
  g.t_s = t;
  g.theta_rad = plant_.theta_rad();
  g.theta_dot_rad_s = plant_.theta_dot_rad_s();
  g.f_a_nm = actuator_.fault(t);
  g.f_s_rad = sensor_.fault(t);
  g.tau_s = actuator_.delay(t);
  g.h_s = sensor_.delay(t);
  g.force_nm = actuator_.applied_force(t);
  g.tip_m = plant_.model().tip_position(g.theta_rad);
  g.command_held = g.applied.held;

  plant_.advance(actuator_, t, dt_s);
  return truth_;
}

bool PlantStage::diverged() const {
  return !plant_.theta_rad().allFinite() || !plant_.theta_dot_rad_s().allFinite() ||
         plant_.theta_rad().cwiseAbs().maxCoeff() > 4.0 * M_PI;
}

}  // namespace ptsurg::core::loop
