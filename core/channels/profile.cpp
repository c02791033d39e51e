// Validation of a scalar channel profile (see profile.hpp).

#include "core/channels/profile.hpp"

#include <cmath>

namespace ptsurg::core::channels {

void Profile::validate(const std::string& key) const {
  check::finite(key + ".onset_s", onset_s);
  check::finite(key + ".offset", offset);
  check::finite(key + ".amplitude", amplitude);
  check::finite(key + ".freq_rad_s", freq_rad_s);
  check::finite(key + ".phase_rad", phase_rad);
  if (std::isnan(until_s) || until_s == -std::numeric_limits<double>::infinity())
    throw ConfigError(key + ".until_s", "must be a number or +inf");
  if (!(until_s > onset_s))
    throw ConfigError(key + ".until_s", "must be > onset_s = " + std::to_string(onset_s) +
                                            " (got " + std::to_string(until_s) + ")");
}

}  // namespace ptsurg::core::channels
