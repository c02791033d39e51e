#pragma once
// The scenario file schema: one table per Config struct, listing each YAML key
// and the field it maps to. This is the only place the key names are written;
// the reader (file and --set), the unknown-key check, the type check and the
// writer (dump_scenario) all walk these same tables through a visitor.
//
// A visitor V provides
//   v.field(key, member)            a key mapped to a member (scalar, list or struct)
//   v.field(key, member, opts)      … with per-field options (e.g. +inf allowed)
//   v.group(key, fn)                a YAML mapping with no struct of its own:
//                                   fn(sub_visitor) visits its keys
// and calls describe(sub_visitor, member) for a member that is itself a struct.
//
// Layout note: the Scenario struct keeps the controller kind and the three
// controller configs as top-level members (controller, ptftc, smc, pid); the
// file nests them as controller{kind, ptftc, smc, pid}, matching the prefixes
// "controller.ptftc" etc. that the configs' validate() report.

#include "core/sim/scenario.hpp"

#include <array>
#include <cstdint>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace ptsurg::config {

/// Options of one field.
struct FieldOpts {
  bool allow_pos_inf = false;  ///< +inf is a valid value (Profile::until_s)
};

// ---- enum names (first entry of each table is also what the writer emits) ----

template <class E>
struct EnumNames;

template <>
struct EnumNames<core::sim::ReferenceConfig::Kind> {
  static constexpr std::array<std::pair<core::sim::ReferenceConfig::Kind, std::string_view>, 2>
      values{{{core::sim::ReferenceConfig::Kind::kSteps, "steps"},
              {core::sim::ReferenceConfig::Kind::kSinusoid, "sinusoid"}}};
};

template <>
struct EnumNames<core::sim::ReferenceConfig::Shaping> {
  static constexpr std::array<std::pair<core::sim::ReferenceConfig::Shaping, std::string_view>, 2>
      values{{{core::sim::ReferenceConfig::Shaping::kNone, "none"},
              {core::sim::ReferenceConfig::Shaping::kMinJerk, "min_jerk"}}};
};

template <>
struct EnumNames<core::timebase::AfterWindow> {
  static constexpr std::array<std::pair<core::timebase::AfterWindow, std::string_view>, 2> values{
      {{core::timebase::AfterWindow::kHold, "hold"},
       {core::timebase::AfterWindow::kRelease, "release"}}};
};

template <>
struct EnumNames<core::controller::ControllerKind> {
  static constexpr std::array<std::pair<core::controller::ControllerKind, std::string_view>, 3>
      values{{{core::controller::ControllerKind::kPtftc, "ptftc"},
              {core::controller::ControllerKind::kSmc, "smc"},
              {core::controller::ControllerKind::kPid, "pid"}}};
};

template <>
struct EnumNames<core::controller::ReferenceModelMode> {
  static constexpr std::array<std::pair<core::controller::ReferenceModelMode, std::string_view>, 2>
      values{{{core::controller::ReferenceModelMode::kSetpoint, "setpoint"},
              {core::controller::ReferenceModelMode::kFilter, "filter"}}};
};

template <>
struct EnumNames<core::observer::ObserverInputSource> {
  static constexpr std::array<std::pair<core::observer::ObserverInputSource, std::string_view>, 2>
      values{{{core::observer::ObserverInputSource::kCommanded, "commanded"},
              {core::observer::ObserverInputSource::kApplied, "applied"}}};
};

template <>
struct EnumNames<core::controller::PtForm> {
  static constexpr std::array<std::pair<core::controller::PtForm, std::string_view>, 2> values{
      {{core::controller::PtForm::kLinear, "linear"},
       {core::controller::PtForm::kTimeScaled, "time_scaled"}}};
};

template <>
struct EnumNames<core::controller::Activation> {
  static constexpr std::array<std::pair<core::controller::Activation, std::string_view>, 3> values{
      {{core::controller::Activation::kTanh, "tanh"},
       {core::controller::Activation::kLogistic, "logistic"},
       {core::controller::Activation::kLinear, "linear"}}};
};

template <class E>
std::string_view enum_name(E e) {
  for (const auto& [value, name] : EnumNames<E>::values)
    if (value == e) return name;
  return "?";
}

// ---- field tables ----

template <class V>
void describe(V& v, core::sim::SimConfig& s) {
  v.field("duration_s", s.duration_s);
  v.field("dt_s", s.dt_s);
  v.field("plant_substeps", s.plant_substeps);
  v.field("command_loss_s", s.command_loss_s);
}

template <class V>
void describe(V& v, core::model::RobotParams& s) {
  v.field("segment_length_m", s.segment_length_m);
  v.field("disks_per_segment", s.disks_per_segment);
  v.field("disk_mass_kg", s.disk_mass_kg);
  v.field("disk_inertia_kgm2", s.disk_inertia_kgm2);
  v.field("youngs_modulus_pa", s.youngs_modulus_pa);
  v.field("area_moment_m4", s.area_moment_m4);
  v.field("gravity_mps2", s.gravity_mps2);
  v.field("gravity_direction", s.gravity_direction);
  v.field("damping_nms_per_rad", s.damping_nms_per_rad);
}

template <class V>
void describe(V& v, core::sim::Uncertainty& s) {
  v.field("mass_scale", s.mass_scale);
  v.field("stiffness_scale", s.stiffness_scale);
  v.field("damping_scale", s.damping_scale);
}

template <class V>
void describe(V& v, core::sim::ReferenceStep& s) {
  v.field("t_s", s.t_s);
  v.field("value_rad", s.value_rad);
}

template <class V>
void describe(V& v, core::channels::Profile& s) {
  v.field("onset_s", s.onset_s);
  v.field("until_s", s.until_s, FieldOpts{.allow_pos_inf = true});
  v.field("offset", s.offset);
  v.field("amplitude", s.amplitude);
  v.field("freq_rad_s", s.freq_rad_s);
  v.field("phase_rad", s.phase_rad);
}

template <class V>
void describe(V& v, core::sim::ReferenceConfig& s) {
  v.field("kind", s.kind);
  v.field("steps", s.steps);
  v.field("sinusoid", s.sinusoid);
  v.field("shaping", s.shaping);
  v.field("max_speed_rad_s", s.max_speed_rad_s);
  v.field("max_accel_rad_s2", s.max_accel_rad_s2);
}

template <class V>
void describe(V& v, core::channels::ChannelsConfig& s) {
  v.field("u_max_nm", s.u_max_nm);
  v.field("actuator_fault_nm", s.actuator_fault_nm);
  v.field("sensor_fault_rad", s.sensor_fault_rad);
  v.field("input_delay_s", s.input_delay_s);
  v.field("output_delay_s", s.output_delay_s);
  v.field("disturbance_nm", s.disturbance_nm);
}

template <class V>
void describe(V& v, core::timebase::TimeBaseConfig& s) {
  v.field("tp_s", s.tp_s);
  v.field("k_rho", s.k_rho);
  v.field("exponent", s.exponent);
  v.field("rho_max", s.rho_max);
  v.field("after_window", s.after_window);
}

template <>
struct EnumNames<core::observer::InitialEstimateSource> {
  static constexpr std::array<std::pair<core::observer::InitialEstimateSource, std::string_view>, 2>
      values{{{core::observer::InitialEstimateSource::kMeasurement, "measurement"},
              {core::observer::InitialEstimateSource::kValues, "values"}}};
};

template <class V>
void describe(V& v, core::observer::InitialEstimate& s) {
  v.field("from", s.from);
  v.field("theta_rad", s.theta_rad);
  v.field("theta_dot_rad_s", s.theta_dot_rad_s);
}

template <class V>
void describe(V& v, core::observer::ObserverConfig& s) {
  v.field("timebase", s.timebase);
  v.field("y_gain", s.y_gain);
  v.field("l_theta", s.l_theta);
  v.field("l_omega", s.l_omega);
  v.field("l_fs", s.l_fs);
  v.field("l_fa", s.l_fa);
  v.field("pi_theta", s.pi_theta);
  v.field("pi_omega", s.pi_omega);
  v.field("pi_fs", s.pi_fs);
  v.field("pt_form", s.pt_form);
  v.field("pi_fa", s.pi_fa);
  v.field("pt_max_rate_dt", s.pt_max_rate_dt);
  v.field("initial_estimate", s.initial_estimate);
  v.field("restart_at_reference_steps", s.restart_at_reference_steps);
  v.field("gamma_l", s.gamma_l);
  v.field("rbf_centres", s.rbf_centres);
  v.field("rbf_width", s.rbf_width);
  v.field("rbf_span_rad", s.rbf_span_rad);
  v.field("gamma_w", s.gamma_w);
  v.field("gamma_u", s.gamma_u);
  v.field("gamma_omega", s.gamma_omega);
  v.field("gamma_f", s.gamma_f);
  v.field("gamma_eps", s.gamma_eps);
  v.field("gamma_fs", s.gamma_fs);
  v.field("q_u", s.q_u);
  v.field("q_omega", s.q_omega);
  v.field("q_f", s.q_f);
  v.field("q_eps", s.q_eps);
  v.field("q_fs", s.q_fs);
  v.field("boundary_layer_rad", s.boundary_layer_rad);
  v.field("nominal_model", s.nominal_model);
  v.field("input", s.input);
  v.field("healthy_sensor_in_window", s.healthy_sensor_in_window);
}

template <>
struct EnumNames<core::controller::DnnInput> {
  static constexpr std::array<std::pair<core::controller::DnnInput, std::string_view>, 2> values{
      {{core::controller::DnnInput::kTrackingError, "z"},
       {core::controller::DnnInput::kPosture, "posture"}}};
};

template <class V>
void describe(V& v, core::controller::DnnConfig& s) {
  v.field("layers", s.layers);
  v.field("activations", s.activations);
  v.field("init_weight_scale", s.init_weight_scale);
  v.field("seed", s.seed);
  v.field("zero_initial_output", s.zero_initial_output);
  v.field("gamma", s.gamma);
  v.field("sigma", s.sigma);
  v.field("rho_leak", s.rho_leak);
}

template <class V>
void describe(V& v, core::controller::FaultPredictorConfig& s) {
  v.field("enabled", s.enabled);
  v.field("horizon_s", s.horizon_s);
  v.field("omega0_rad_s", s.omega0_rad_s);
  v.field("omega_min_rad_s", s.omega_min_rad_s);
  v.field("omega_max_rad_s", s.omega_max_rad_s);
  v.field("sogi_gain", s.sogi_gain);
  v.field("fll_gain", s.fll_gain);
  v.field("derivative_cutoff_rad_s", s.derivative_cutoff_rad_s);
  v.field("amplitude_floor_nm_s", s.amplitude_floor_nm_s);
}

template <class V>
void describe(V& v, core::controller::PtftcConfig& s) {
  v.field("timebase", s.timebase);
  v.field("a_m", s.a_m);
  v.field("a_r", s.a_r);
  v.field("k_i", s.k_i);
  v.field("pt_form", s.pt_form);
  v.field("pt_max_rate_dt", s.pt_max_rate_dt);
  v.field("reference_model", s.reference_model);
  v.field("dnn", s.dnn);
  v.field("dnn_input", s.dnn_input);
  v.field("dnn_output_scale", s.dnn_output_scale);
  v.field("dnn_prediction_gain", s.dnn_prediction_gain);
  v.field("dnn_tracking_gain", s.dnn_tracking_gain);
  v.field("dnn_quasi_static_rad_s", s.dnn_quasi_static_rad_s);
  v.field("m_gain", s.m_gain);
  v.field("k_delta", s.k_delta);
  v.field("gamma_delta", s.gamma_delta);
  v.field("sigma_delta", s.sigma_delta);
  v.field("alpha6", s.alpha6);
  v.field("delta_min", s.delta_min);
  v.field("nominal_feedforward", s.nominal_feedforward);
  v.field("compensate_actuator_fault", s.compensate_actuator_fault);
  v.field("fa_predictor", s.fa_predictor);
}

template <class V>
void describe(V& v, core::controller::SmcConfig& s) {
  v.field("lambda", s.lambda);
  v.field("eta", s.eta);
  v.field("phi", s.phi);
  v.field("velocity_cutoff_hz", s.velocity_cutoff_hz);
  v.field("nominal_feedforward", s.nominal_feedforward);
  v.field("use_observer", s.use_observer);
}

template <class V>
void describe(V& v, core::controller::PidConfig& s) {
  v.field("kp", s.kp);
  v.field("ki", s.ki);
  v.field("kd", s.kd);
  v.field("velocity_cutoff_hz", s.velocity_cutoff_hz);
  v.field("nominal_feedforward", s.nominal_feedforward);
  v.field("use_observer", s.use_observer);
}

template <class V>
void describe(V& v, core::sim::MetricsConfig& s) {
  v.field("settling_fraction", s.settling_fraction);
  v.field("settling_floor_rad", s.settling_floor_rad);
  v.field("recovery_band_rad", s.recovery_band_rad);
  v.field("transient_s", s.transient_s);
  v.field("pt_error_bound_rad", s.pt_error_bound_rad);
  v.field("physical_theta_max_rad", s.physical_theta_max_rad);
  v.field("physical_theta_dot_max_rad_s", s.physical_theta_dot_max_rad_s);
}

// ---- safety supervisor (core/safety, docs/safety.md) ----

template <class V>
void describe(V& v, core::safety::AlarmModelConfig& s) {
  v.field("escalate_after_s", s.escalate_after_s);
  v.field("audio_pause_s", s.audio_pause_s);
}

template <class V>
void describe(V& v, core::safety::SensorFaultConfig& s) {
  v.field("threshold_rad", s.threshold_rad);
  v.field("clear_rad", s.clear_rad);
  v.field("jump_rad", s.jump_rad);
  v.field("persistence_s", s.persistence_s);
  v.field("slow_persistence_s", s.slow_persistence_s);
  v.field("clear_persistence_s", s.clear_persistence_s);
  v.field("motion_margin", s.motion_margin);
  v.field("motion_window_s", s.motion_window_s);
}

template <class V>
void describe(V& v, core::safety::ActuatorFaultConfig& s) {
  v.field("threshold_nm", s.threshold_nm);
  v.field("clear_nm", s.clear_nm);
  v.field("persistence_s", s.persistence_s);
  v.field("clear_persistence_s", s.clear_persistence_s);
}

template <class V>
void describe(V& v, core::safety::PtDeadlineConfig& s) {
  v.field("e_y_bound_rad", s.e_y_bound_rad);
  v.field("e_y_clear_rad", s.e_y_clear_rad);
  v.field("tracking_bound_rad", s.tracking_bound_rad);
  v.field("tracking_clear_rad", s.tracking_clear_rad);
  v.field("persistence_s", s.persistence_s);
  v.field("clear_persistence_s", s.clear_persistence_s);
}

template <class V>
void describe(V& v, core::safety::DelayBoundConfig& s) {
  v.field("margin_s", s.margin_s);
  v.field("clear_persistence_s", s.clear_persistence_s);
  v.field("repeat_count", s.repeat_count);
  v.field("repeat_window_s", s.repeat_window_s);
}

template <class V>
void describe(V& v, core::safety::ServiceConfig& s) {
  v.field("heartbeat_timeout_s", s.heartbeat_timeout_s);
  v.field("startup_timeout_s", s.startup_timeout_s);
}

template <class V>
void describe(V& v, core::safety::SaturationConfig& s) {
  v.field("persistence_s", s.persistence_s);
  v.field("clear_persistence_s", s.clear_persistence_s);
}

template <class V>
void describe(V& v, core::safety::InvalidDataConfig& s) {
  v.field("clear_persistence_s", s.clear_persistence_s);
}

template <class V>
void describe(V& v, core::safety::SafetyConfig& s) {
  v.field("enabled", s.enabled);
  v.field("alarms", s.alarms);
  v.field("sensor_fault", s.sensor_fault);
  v.field("actuator_fault", s.actuator_fault);
  v.field("pt_deadline", s.pt_deadline);
  v.field("delay", s.delay);
  v.field("services", s.services);
  v.field("saturation", s.saturation);
  v.field("invalid_data", s.invalid_data);
}

template <class V>
void describe(V& v, core::sim::Scenario& s) {
  v.field("name", s.name);
  v.field("description", s.description);
  v.field("sim", s.sim);
  v.field("robot", s.robot);
  v.field("uncertainty", s.uncertainty);
  v.field("initial_theta_rad", s.initial_theta_rad);
  v.field("initial_theta_dot_rad_s", s.initial_theta_dot_rad_s);
  v.field("reference", s.reference);
  v.field("channels", s.channels);
  v.field("observer", s.observer);
  v.group("controller", [&s](auto& g) {
    g.field("kind", s.controller);
    g.field("ptftc", s.ptftc);
    g.field("smc", s.smc);
    g.field("pid", s.pid);
  });
  v.field("metrics", s.metrics);
  v.field("safety", s.safety);
}

// ---- categories of member types, shared by the visitors ----

/// A visitor that visits nothing; used to detect types with a describe() table.
struct NullVisitor {
  template <class T>
  void field(const char*, T&, FieldOpts = {}) {}
  template <class F>
  void group(const char*, F&&) {}
};

template <class T>
concept Described = requires(NullVisitor& v, T& t) { describe(v, t); };

template <class T>
struct IsStdArray : std::false_type {};
template <class T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};

template <class T>
struct IsStdVector : std::false_type {};
template <class T, class A>
struct IsStdVector<std::vector<T, A>> : std::true_type {};

/// A fixed-size Eigen matrix of doubles (Vec2, Mat2, Mat6, …).
template <class T>
concept FixedMatrix = std::is_base_of_v<Eigen::MatrixBase<T>, T> &&
                      std::is_same_v<typename T::Scalar, double> && (T::RowsAtCompileTime > 0) &&
                      (T::ColsAtCompileTime > 0);

/// A fixed-size Eigen column vector of doubles (Vec2, …).
template <class T>
concept FixedVector = FixedMatrix<T> && (T::ColsAtCompileTime == 1);

template <class T>
concept EnumWithNames = std::is_enum_v<T> && requires { EnumNames<T>::values; };

}  // namespace ptsurg::config
