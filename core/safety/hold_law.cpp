#include "core/safety/hold_law.hpp"

#include "core/channels/channels.hpp"

namespace ptsurg::core::safety {

HoldLaw::HoldLaw(const model::RobotParams& nominal, const Vec2& u_max_nm) : model_(nominal), u_max_(u_max_nm) {
  engage(Vec2::Zero());
  engaged_ = false;
}

void HoldLaw::engage(const Vec2& y_rad) {
  if (y_rad.allFinite()) theta_hold_ = y_rad;
  command_ = channels::saturate(model_.potential_force(theta_hold_), u_max_);
  engaged_ = true;
}

}  // namespace ptsurg::core::safety
