#include "core/controller/controller_config.hpp"

namespace ptsurg::core::controller {

ControllerKind controller_kind_from_string(const std::string& key, const std::string& name) {
  if (name == "ptftc") return ControllerKind::kPtftc;
  if (name == "smc") return ControllerKind::kSmc;
  if (name == "pid") return ControllerKind::kPid;
  throw ConfigError(key, "must be one of ptftc, smc, pid (got '" + name + "')");
}

std::string to_string(ControllerKind k) {
  switch (k) {
    case ControllerKind::kPtftc: return "ptftc";
    case ControllerKind::kSmc: return "smc";
    case ControllerKind::kPid: return "pid";
  }
  return "?";
}

void PtftcConfig::validate(const std::string& prefix) const {
  timebase.validate(prefix + ".timebase");
  check::all_finite(prefix + ".a_m", a_m);
  check::all_finite(prefix + ".a_r", a_r);
  check::positive(prefix + ".k_i", k_i);
  dnn.validate(prefix + ".dnn");
  if (dnn.layers.front() != 7 || dnn.layers.back() != 2)
    throw ConfigError(prefix + ".dnn.layers",
                      "must start with 7 (ẑ and the bias) and end with 2 (one output per joint)");
  check::all_finite(prefix + ".m_gain", m_gain);
  check::non_negative(prefix + ".k_delta", k_delta);
  check::positive(prefix + ".gamma_delta", gamma_delta);
  check::non_negative(prefix + ".sigma_delta", sigma_delta);
  check::non_negative(prefix + ".alpha6", alpha6);
  check::positive(prefix + ".delta_min", delta_min);
  fa_predictor.validate(prefix + ".fa_predictor");
}

void SmcConfig::validate(const std::string& prefix) const {
  check::positive(prefix + ".lambda", lambda);
  check::non_negative(prefix + ".eta", eta);
  check::positive(prefix + ".phi", phi);
  check::positive(prefix + ".velocity_cutoff_hz", velocity_cutoff_hz);
}

void PidConfig::validate(const std::string& prefix) const {
  check::non_negative(prefix + ".kp", kp);
  check::non_negative(prefix + ".ki", ki);
  check::non_negative(prefix + ".kd", kd);
  check::positive(prefix + ".velocity_cutoff_hz", velocity_cutoff_hz);
}

}  // namespace ptsurg::core::controller
