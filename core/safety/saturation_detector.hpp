#pragma once
// Persistent-saturation detector per joint (technical): the command u exceeds the
// actuator limit, so the controller's u_s = sat(u) is not what the law asked for,
// and the prescribed-time guarantee does not cover the loop (the auxiliary
// compensator Δ of (78) only shapes the recovery).
//
//   raise  joint saturated continuously for persistence_s
//   clear  joint unsaturated continuously for clear_persistence_s
//
// Inputs:  t_s, saturated flag per joint (from the controller's output)
// Outputs: per joint a raise/clear edge

#include "core/common.hpp"
#include "core/safety/debouncer.hpp"

#include <array>
#include <string>

namespace ptsurg::core::safety {

struct SaturationConfig {
  double persistence_s = 0.5;        ///< saturated this long raises
  double clear_persistence_s = 0.2;  ///< unsaturated this long clears

  void validate(const std::string& prefix = "safety.saturation") const;
};

class SaturationDetector {
 public:
  using Result = std::array<Debouncer::Edge, kJoints>;

  explicit SaturationDetector(const SaturationConfig& config);

  const Result& step(double t_s, const std::array<bool, kJoints>& saturated);
  bool active(int joint) const { return debounce_[static_cast<std::size_t>(joint)].active(); }
  void reset();

 private:
  SaturationConfig config_;
  std::array<Debouncer, kJoints> debounce_{};
  Result result_{};
};

}  // namespace ptsurg::core::safety
