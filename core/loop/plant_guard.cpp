#include "core/loop/plant_guard.hpp"

#include <cmath>

namespace ptsurg::core::loop {

std::string_view to_string(PlantMode mode) {
  switch (mode) {
    case PlantMode::kRun: return "run";
    case PlantMode::kHoldSupervisor: return "hold_supervisor";
    case PlantMode::kHoldCommandDeadline: return "hold_command_deadline";
  }
  return "?";
}

void PlantGuardConfig::validate(const std::string& prefix) const {
  if (std::isnan(command_deadline_s) || command_deadline_s <= 0.0)
    throw ConfigError(prefix + ".command_deadline_s", "must be > 0 (got " + std::to_string(command_deadline_s) + ")");
  for (int j = 0; j < 2; ++j)
    if (std::isnan(u_max_nm(j)) || u_max_nm(j) <= 0.0)
      throw ConfigError(prefix + ".u_max_nm", "must be > 0 per joint (got " + std::to_string(u_max_nm(j)) + ")");
}

namespace {
const PlantGuardConfig& validated(const PlantGuardConfig& c) {
  c.validate();
  return c;
}
}  // namespace

PlantGuard::PlantGuard(const PlantGuardConfig& config)
    : config_(validated(config)), hold_law_(config_.nominal, config_.u_max_nm) {}

void PlantGuard::reset(double now_s) {
  state_ = State{};
  state_.last_valid_command_s = now_s;
}

bool PlantGuard::hold(PlantMode mode, const Vec2& y_rad) {
  if (mode == PlantMode::kRun) return false;
  if (state_.mode == PlantMode::kHoldSupervisor) return false;  // already held, by the supervisor
  if (state_.mode == mode) return false;
  if (!holding()) {
    hold_law_.engage(y_rad);
    state_.last_valid_u = hold_law_.command();
    state_.last_valid_u_s = state_.last_valid_u;  // the hold law's command is saturated already
    ++state_.holds_entered;
  }
  state_.mode = mode;
  return true;
}

bool PlantGuard::resume(double now_s) {
  if (!holding()) return false;
  state_.mode = PlantMode::kRun;
  state_.last_valid_command_s = now_s;
  return true;
}

bool PlantGuard::deadline_expired(double now_s) const {
  return !holding() && now_s - state_.last_valid_command_s > config_.command_deadline_s;
}

PlantGuard::Applied PlantGuard::apply(const Vec2* u, const Vec2* u_s, double received_s) {
  Applied a;
  if (u != nullptr) state_.last_valid_command_s = received_s;
  if (holding()) {
    a.u = hold_law_.command();
    a.u_s = a.u;
    a.held = true;
    ++state_.commands_held;
  } else if (u != nullptr) {
    a.u = *u;
    a.u_s = u_s != nullptr ? *u_s : *u;
    state_.last_valid_u = a.u;
    state_.last_valid_u_s = a.u_s;
  } else {
    a.u = state_.last_valid_u;
    a.u_s = state_.last_valid_u_s;
    a.held = true;
    ++state_.commands_held;
  }
  return a;
}

}  // namespace ptsurg::core::loop
