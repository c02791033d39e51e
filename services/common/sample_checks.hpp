#pragma once
// Validation of received samples, used by the listener callbacks (style.md 9).
// Each returns an empty string for a good sample, else why it is bad. Order and
// freshness depend on the receiving loop and are checked there.

#include "services/common/dds_types.hpp"

#include <string>

namespace ptsurg::services {

/// |θ| beyond this is not a bending angle of this robot (rad); the simulator's divergence bound.
inline constexpr double kMaxAngleRad = 4.0 * M_PI;
/// A command |u_i| beyond this multiple of u_max_i is a corrupted sample, not a control law output.
inline constexpr double kMaxCommandFactor = 1.0e3;

/// k·dt = t_s (to 1e-6 of a period), t_s finite and ≥ 0.
std::string check_stamp(const idl::StepStamp& s, double dt_s);
std::string check_measurement(const idl::JointMeasurement& m, double dt_s);
std::string check_estimate(const idl::StateEstimate& e, double dt_s);
/// u, u_s, Δ, ρ, r, the estimates finite; |u_i| ≤ kMaxCommandFactor·u_max_i;
/// |u_s,i| ≤ u_max_i (u_s is saturated).
std::string check_command(const idl::ActuatorCommand& c, double dt_s, const core::Vec2& u_max_nm);
std::string check_reference(const idl::ReferenceCommand& r, double dt_s);

}  // namespace ptsurg::services
