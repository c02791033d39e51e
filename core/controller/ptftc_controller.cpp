#include "core/controller/ptftc_controller.hpp"

#include "core/channels/channels.hpp"
#include "core/linalg.hpp"

#include <cmath>

namespace ptsurg::core::controller {

namespace {

// 𝒜 of (57) over x = [θ; θ̇; σ] with Λ the double integrator and σ' = K_I θ.
Mat6 augmented_a(double k_i) {
  Mat6 a = Mat6::Zero();
  a.block<2, 2>(0, 2).setIdentity();
  a.block<2, 2>(4, 0) = k_i * Mat2::Identity();
  return a;
}

// K from A = 𝒜 − ℬK with ℬ = [0; I; 0]: the actuated rows give K = −A(2:3, :),
// the other rows must equal 𝒜's.
Eigen::Matrix<double, 2, 6> gain_from(const Mat6& a, double k_i, const std::string& key) {
  const Mat6 aa = augmented_a(k_i);
  for (int r : {0, 1, 4, 5})
    if ((a.row(r) - aa.row(r)).cwiseAbs().maxCoeff() > 1e-9)
      throw ConfigError(key, "rows 1, 2, 5, 6 must equal those of 𝒜 = [[0 I 0]; [0 0 0]; [K_I·I 0 0]] "
                             "with K_I = " + std::to_string(k_i) + " (row " + std::to_string(r + 1) +
                             " differs)");
  return -a.block<2, 6>(2, 0);
}

}  // namespace

PtftcController::PtftcController(const PtftcConfig& config, const model::RobotParams& nominal,
                                 const Vec2& u_max_nm)
    : config_((config.validate(), config)),
      model_(nominal),
      u_max_(u_max_nm),
      tbg_(config.timebase),
      dnn_(config.dnn),
      fa_predictor_(config.fa_predictor) {
  k_ = gain_from(config_.a_m, config_.k_i, "controller.ptftc.a_m");
  k_r_ = gain_from(config_.a_r, config_.k_i, "controller.ptftc.a_r");
  a_m_ = config_.a_m;
  if (spectral_abscissa(a_m_) >= 0.0)
    throw ConfigError("controller.ptftc.a_m", "must be Hurwitz (A_m = 𝒜 − ℬK < 0 of (62))");
  p_ = solve_lyapunov<6>(a_m_, Mat6::Identity());
  reset(0.0, Vec2::Zero());
}

void PtftcController::reset(double t0_s, const Vec2& y0_rad) {
  tbg_.restart(t0_s);
  dnn_.reset();
  fa_predictor_.reset();
  sigma_.setZero();
  delta_.setZero();
  x_m_.setZero();
  x_m_.head<2>() = y0_rad;
  z_hat_.setZero();
  out_ = ControlOutput{};
}

const ControlOutput& PtftcController::step(const ControlInput& in, double dt_s) {
  const Vec2 th = in.xi_hat.head<2>();
  const Vec2 om = in.xi_hat.tail<2>();
  const double rho = tbg_.rho(in.t_s);

  Vec6 x_hat;
  x_hat << th, om, sigma_;
  if (config_.reference_model == ReferenceModelMode::kSetpoint) {
    x_m_ << in.r_rad, in.r_dot_rad_s, Vec2::Zero();
  }
  z_hat_ = x_hat - x_m_;

  // Prescribed-time term: −ρ K_r ẑ as printed, or K_r's poles scaled by the rate ν
  // (s → s/ν: diag(ν², ν, ν³) over [θ, θ̇, σ]) inside the window and off outside it.
  Vec6 z_pt = z_hat_;
  if (config_.pt_form == PtForm::kTimeScaled) {
    nu_ = dt_s > 0.0 ? tbg_.rate(in.t_s, config_.pt_max_rate_dt / dt_s) : 0.0;
    z_pt.head<2>() *= nu_ * nu_;
    z_pt.segment<2>(2) *= nu_;
    z_pt.tail<2>() *= nu_ * nu_ * nu_;
  } else {
    z_pt *= rho;
  }
  const Vec6& x_bar = config_.reference_model == ReferenceModelMode::kSetpoint ? z_hat_ : x_hat;
  const bool posture = config_.dnn_input == DnnInput::kPosture;
  // (77)'s −φ̂(ẑ) in acceleration units; with posture input φ̂(θ) is a force, applied below.
  const Vec2 phi = posture ? Vec2::Zero() : Vec2(dnn_.forward(z_hat_));
  const Vec2 v = -k_ * x_bar - k_r_ * z_pt + config_.k_delta * delta_ - phi;  // (77)
  Vec2 phi_th = Vec2::Zero(), phi_r = Vec2::Zero();  // posture: φ̂(θ̂), φ̂(r) in N·m
  if (posture) {
    phi_r = config_.dnn_output_scale * dnn_.forward(in.r_rad);
    // Last, so the network's stored input is θ̂: the update below takes Ψ_j there.
    phi_th = config_.dnn_output_scale * dnn_.forward(th);
  }

  Vec2 u;
  Mat2 m_bar;
  if (config_.nominal_feedforward) {
    m_bar = model_.inertia(th);
    // Elastic and gravity load at the reference, not at θ̂: compensating K(θ̂) through an
    // input delay is positive position feedback (docs/control-design.md).
    u = m_bar * (v + in.r_ddot_rad_s2) + model_.coriolis(th, om) * om +
        model_.potential_force(in.r_rad) + model_.damping_force(om);
  } else {
    m_bar = model_.inertia(Vec2::Zero());
    u = m_bar * v;
  }
  if (config_.compensate_actuator_fault) {
    // With posture learning, the part of f̂_a that φ̂ explains at θ̂ is replaced by its value
    // at the reference: f̂_a − φ̂(θ̂) + φ̂(r).
    u -= fa_predictor_.step(in.fa_hat - phi_th, dt_s) + phi_r;
  } else {
    u -= phi_r;
  }
  const Vec2 u_s = channels::saturate(u, u_max_);  // (35)

  if (dt_s > 0.0) {
    // (78) with Δu in acceleration units.
    const Vec2 du = m_bar.ldlt().solve(u_s - u);
    const Vec6 pz = p_ * z_hat_;
    const Vec2 bpz = pz.segment<2>(2);  // ℬᵀ P ẑ
    const double dn2 = delta_.squaredNorm();
    double frac = 0.0;
    if (dn2 >= config_.delta_min * config_.delta_min) {
      const Vec2 mdu = config_.m_gain.transpose() * du;
      frac = (std::abs(bpz.dot(du)) + std::abs(in.e_y.dot(mdu)) + config_.alpha6 * mdu.squaredNorm()) / dn2;
    }
    // The leak −(σ_Δ + ρ + frac)Δ integrated exactly over the step (drive Δu held): explicit
    // Euler diverges once Γ_Δ ρ dt > 2, which a growing ρ reaches inside a window.
    const double leak = config_.gamma_delta * (config_.sigma_delta + rho + frac);
    const double a = std::exp(-leak * dt_s);
    const double drive_gain = leak > 0.0 ? (1.0 - a) / leak : dt_s;
    delta_ = a * delta_ + drive_gain * config_.gamma_delta * du;
    // (79): g = ℬᵀPẑ + 𝓜 e_y (weighted), plus with posture input the prediction error
    // f̂_a − φ̂(θ̂) while quasi-static (the gradient of ½‖f̂_a − φ̂(θ̂)‖² up to Γ's scale).
    Vec2 g = config_.dnn_tracking_gain * (bpz + config_.m_gain * in.e_y);
    if (posture) {
      if (om.cwiseAbs().maxCoeff() < config_.dnn_quasi_static_rad_s)
        g += config_.dnn_prediction_gain * (in.fa_hat - phi_th);  // Ψ_j at θ̂ (forward above)
    }
    if (config_.dnn.gamma > 0.0) dnn_.update(g, rho, dt_s);
    // (56) and, in filter mode, (59).
    sigma_ += dt_s * config_.k_i * (th - in.r_rad);
    if (config_.reference_model == ReferenceModelMode::kFilter) {
      Vec6 b_m_r = Vec6::Zero();
      b_m_r.tail<2>() = -config_.k_i * in.r_rad;
      x_m_ += dt_s * (a_m_ * x_m_ + b_m_r);
    }
  }

  out_.u_nm = u;
  out_.u_s_nm = u_s;
  out_.delta = delta_;
  out_.rho = rho;
  out_.dnn_output_norm = posture ? phi_r.norm() : phi.norm();
  out_.dnn_weight_norm = dnn_.weight_norm();
  out_.theta_hat_rad = th;
  out_.theta_dot_hat_rad_s = om;
  for (int i = 0; i < 2; ++i) out_.saturated[static_cast<std::size_t>(i)] = u_s(i) != u(i);
  return out_;
}

}  // namespace ptsurg::core::controller
