#include "core/safety/safety_config.hpp"

namespace ptsurg::core::safety {

void SafetyConfig::validate(const std::string& prefix) const {
  alarms.validate(prefix + ".alarms");
  sensor_fault.validate(prefix + ".sensor_fault");
  actuator_fault.validate(prefix + ".actuator_fault");
  pt_deadline.validate(prefix + ".pt_deadline");
  delay.validate(prefix + ".delay");
  services.validate(prefix + ".services");
  saturation.validate(prefix + ".saturation");
  invalid_data.validate(prefix + ".invalid_data");
}

}  // namespace ptsurg::core::safety
