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
  check::positive(prefix + ".pt_max_rate_dt", pt_max_rate_dt);
  if (pt_max_rate_dt > 0.5)
    throw ConfigError(prefix + ".pt_max_rate_dt",
                      "must be <= 0.5 (the scaled poles of A_r must change slowly per step; got " +
                          std::to_string(pt_max_rate_dt) + ")");
  dnn.validate(prefix + ".dnn");
  const int inputs = dnn_input == DnnInput::kPosture ? 3 : 7;
  if (dnn.layers.front() != inputs || dnn.layers.back() != 2)
    throw ConfigError(prefix + ".dnn.layers",
                      dnn_input == DnnInput::kPosture
                          ? "must start with 3 (θ and the bias, dnn_input: posture) and end with 2"
                          : "must start with 7 (ẑ and the bias) and end with 2 (one output per joint)");
  check::positive(prefix + ".dnn_output_scale", dnn_output_scale);
  check::non_negative(prefix + ".dnn_prediction_gain", dnn_prediction_gain);
  check::non_negative(prefix + ".dnn_tracking_gain", dnn_tracking_gain);
  check::positive(prefix + ".dnn_quasi_static_rad_s", dnn_quasi_static_rad_s);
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
