#pragma once
// Actuator-fault detector per joint, from the observer's actuator-fault channel
//
//   f̂_a' = −l_fa (S̄ξ̂ − y)        (core/observer/pt_observer.hpp)
//
// i.e. the integral of the output residual that the observer books as a generalised
// force entering beside u_s (N·m). Evidence: |f̂_a,j| > threshold_nm for
// persistence_s; clear: |f̂_a,j| < clear_nm for clear_persistence_s.
//
// Isolation: after a sensor fault the observer re-books the (persisting) sensor fault
// into f̂_a within a fraction of a second (docs/control-design.md §1.1), so f̂_a of
// that joint no longer tells an actuator fault from a sensor fault. While `inhibit`
// is set for a joint (the supervisor sets it while that joint's sensor-fault alarm is
// open) a raise is withheld; it is reported when the inhibition has ended, on the
// first sample with |f̂_a,j| above the threshold. An actuator alarm already raised stays.
//
// Inputs:  t_s, f̂_a (N·m), inhibit per joint
// Outputs: per joint a raise/clear edge and f̂_a,j

#include "core/common.hpp"
#include "core/safety/debouncer.hpp"

#include <array>
#include <string>

namespace ptsurg::core::safety {

struct ActuatorFaultConfig {
  double threshold_nm = 0.03;        ///< |f̂_a| above this is evidence
  double clear_nm = 0.015;           ///< … below this clears (hysteresis); < threshold_nm
  double persistence_s = 0.02;       ///< evidence this long raises
  double clear_persistence_s = 0.5;  ///< below clear_nm this long clears

  void validate(const std::string& prefix = "safety.actuator_fault") const;
};

class ActuatorFaultDetector {
 public:
  struct JointResult {
    Debouncer::Edge edge;
    double estimate_nm = 0.0;
  };
  using Result = std::array<JointResult, kJoints>;

  explicit ActuatorFaultDetector(const ActuatorFaultConfig& config);

  const Result& step(double t_s, const Vec2& fa_hat_nm, const std::array<bool, kJoints>& inhibit);
  /// The raise has been reported (the alarm condition is present).
  bool active(int joint) const { return reported_[static_cast<std::size_t>(joint)]; }
  void reset();

 private:
  ActuatorFaultConfig config_;
  std::array<Debouncer, kJoints> debounce_{};
  std::array<bool, kJoints> reported_{};
  std::array<double, kJoints> onset_s_{};
  Result result_{};
};

}  // namespace ptsurg::core::safety
