#include "core/observer/pt_observer.hpp"

#include "core/linalg.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace ptsurg::core::observer {

void ObserverConfig::validate(const std::string& prefix) const {
  timebase.validate(prefix + ".timebase");
  check::positive(prefix + ".y_gain", y_gain);
  check::non_negative(prefix + ".l_fa", l_fa);
  for (auto [k, v] : {std::pair{"l_theta", l_theta}, {"l_omega", l_omega}, {"l_fs", l_fs},
                      {"pi_theta", pi_theta}, {"pi_omega", pi_omega}, {"pi_fs", pi_fs}})
    check::finite(prefix + "." + k, v);
  for (auto [k, v] : {std::pair{"gamma_l", gamma_l}, {"gamma_w", gamma_w}, {"gamma_u", gamma_u},
                      {"gamma_omega", gamma_omega}, {"gamma_f", gamma_f},
                      {"gamma_eps", gamma_eps}, {"gamma_fs", gamma_fs}, {"q_u", q_u},
                      {"q_omega", q_omega}, {"q_f", q_f}, {"q_eps", q_eps}, {"q_fs", q_fs},
                      {"boundary_layer_rad", boundary_layer_rad}})
    check::non_negative(prefix + "." + k, v);
  if (rbf_centres < 1 || rbf_centres > 500)
    throw ConfigError(prefix + ".rbf_centres",
                      "must be an integer in [1, 500] (got " + std::to_string(rbf_centres) + ")");
  check::positive(prefix + ".rbf_width", rbf_width);
  check::positive(prefix + ".rbf_span_rad", rbf_span_rad);
  check::non_negative(prefix + ".pi_fa", pi_fa);
  check::positive(prefix + ".pt_max_rate_dt", pt_max_rate_dt);
  if (pt_max_rate_dt > 0.5)
    throw ConfigError(prefix + ".pt_max_rate_dt",
                      "must be <= 0.5: the scaled poles (2ν for pi = 6, 12, 8) must stay inside RK4's "
                      "stability region at every step (got " + std::to_string(pt_max_rate_dt) + ")");
  if (pt_form == timebase::PtForm::kTimeScaled) {
    if (!healthy_sensor_in_window)
      throw ConfigError(prefix + ".healthy_sensor_in_window",
                        "must be true with pt_form: time_scaled (the window's law converges the state "
                        "only while the residual is the state error)");
    for (auto [k, v] : {std::pair{"pi_theta", pi_theta}, {"pi_omega", pi_omega}})
      if (!(v > 0.0))
        throw ConfigError(prefix + "." + k, "must be > 0 with pt_form: time_scaled (got " +
                                                std::to_string(v) + ")");
    if (pi_fa > 0.0 && !(pi_theta * pi_omega > pi_fa))
      throw ConfigError(prefix + ".pi_fa",
                        "the window's polynomial s³ + pi_theta s² + pi_omega s + pi_fa must be Hurwitz "
                        "(pi_theta·pi_omega > pi_fa)");
  }
  check::all_finite(prefix + ".initial_estimate.theta_rad", initial_estimate.theta_rad);
  check::all_finite(prefix + ".initial_estimate.theta_dot_rad_s", initial_estimate.theta_dot_rad_s);
}

namespace {

// S̄ = [I 0 I]: S̄ x = θ-part + fs-part.
Vec2 sbar(const Vec6& x) { return x.head<2>() + x.tail<2>(); }

Mat6 h_inverse(double y) {
  // H = E + J S̄ = [[I4, 0], [Y S, Y]]  ⇒  H⁻¹ = [[I4, 0], [−S, Y⁻¹]]
  Mat6 hi = Mat6::Zero();
  hi.topLeftCorner<4, 4>().setIdentity();
  hi.block<2, 2>(4, 0) = -Mat2::Identity();
  hi.block<2, 2>(4, 4) = Mat2::Identity() / y;
  return hi;
}

Mat62 stacked(double a, double b, double c) {
  Mat62 m = Mat62::Zero();
  m.block<2, 2>(0, 0) = a * Mat2::Identity();
  m.block<2, 2>(2, 0) = b * Mat2::Identity();
  m.block<2, 2>(4, 0) = c * Mat2::Identity();
  return m;
}

// Radical inverse in base b: a deterministic, well-spread set of RBF centres.
double halton(int index, int base) {
  double f = 1.0, r = 0.0;
  for (int i = index; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

// One classical RK4 step of x' = f(x) over dt.
template <class V, class F>
V rk4(const V& x, double dt, F&& f) {
  const V k1 = f(x);
  const V k2 = f(V(x + 0.5 * dt * k1));
  const V k3 = f(V(x + 0.5 * dt * k2));
  const V k4 = f(V(x + dt * k3));
  return x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace

Mat6 PtObserver::a_l(const ObserverConfig& c) {
  // Ā = diag(Λ, −I), Λ the double integrator of (8); S̄ = [I 0 I].
  Mat6 a_bar = Mat6::Zero();
  a_bar.block<2, 2>(0, 2).setIdentity();
  a_bar.block<2, 2>(4, 4) = -Mat2::Identity();
  Mat26 s_bar = Mat26::Zero();
  s_bar.block<2, 2>(0, 0).setIdentity();
  s_bar.block<2, 2>(0, 4).setIdentity();
  return h_inverse(c.y_gain) * (a_bar - stacked(c.l_theta, c.l_omega, c.l_fs) * s_bar);
}

LyapunovCheck PtObserver::check_gains(const ObserverConfig& c) {
  LyapunovCheck r;
  const Mat6 al = a_l(c);
  r.max_real_eig_al = spectral_abscissa(al);
  r.p = solve_lyapunov<6>(al, Mat6::Identity());
  Eigen::SelfAdjointEigenSolver<Mat6> es(r.p);
  r.min_eig_p = es.eigenvalues().minCoeff();
  const double residual = (al.transpose() * r.p + r.p * al + Mat6::Identity()).norm();
  r.ok = r.p.allFinite() && r.min_eig_p > 0.0 && r.max_real_eig_al < 0.0 && residual < 1e-6;
  return r;
}

PtObserver::PtObserver(const ObserverConfig& config, const model::RobotParams& nominal)
    : config_(config), model_(nominal), tbg_((config.validate(), config.timebase)) {
  const LyapunovCheck lc = check_gains(config_);
  if (!lc.ok)
    throw ConfigError("observer.l_theta",
                      "gains (l_theta, l_omega, l_fs, y_gain) fail condition (54): no P > 0 with "
                      "P·Ā_L + Ā_Lᵀ·P = −I (spectral abscissa of Ā_L = " +
                          std::to_string(lc.max_real_eig_al) +
                          ", min eig P = " + std::to_string(lc.min_eig_p) + ")");
  h_inv_ = h_inverse(config_.y_gain);
  l_ = stacked(config_.l_theta, config_.l_omega, config_.l_fs);
  pi_ = stacked(config_.pi_theta, config_.pi_omega, config_.pi_fs);
  q_y_ = stacked(config_.q_eps, config_.q_eps, 0.0);
  Mat6 h = Mat6::Zero();  // H = [[I4, 0], [Y S, Y]]
  h.topLeftCorner<4, 4>().setIdentity();
  h.block<2, 2>(4, 0) = config_.y_gain * Mat2::Identity();
  h.block<2, 2>(4, 4) = config_.y_gain * Mat2::Identity();
  q_w_ = h * q_y_;
  g1_.block<2, 2>(2, 0) = model_.inertia(Vec2::Zero()).inverse();
  m_bar_.block<2, 2>(4, 0) = Mat2::Identity() / config_.y_gain;

  const int l = config_.rbf_centres;
  centres_.resize(l, 6);
  phi_.resize(l);
  w_hat_.resize(l, 6);
  const int primes[6] = {2, 3, 5, 7, 11, 13};
  for (int i = 0; i < l; ++i)
    for (int d = 0; d < 6; ++d) centres_(i, d) = 2.0 * halton(i + 1, primes[d]) - 1.0;
  const double span = config_.rbf_span_rad;
  rbf_scale_ << span, span, 10.0 * span, 10.0 * span, 10.0, 10.0;
  reset(0.0, Vec2::Zero(), Vec4::Zero());
}

void PtObserver::reset(double t0_s, const Vec2& y0_rad, const Vec4& xi_hat0) {
  tbg_.restart(t0_s);
  // ξ̂ = π̂ + [0; y] with ξ̂_fs(0) = 0 (the sensor is presumed healthy at start, so an
  // initial discrepancy shows in the residual and is corrected within T_p)  ⇒  π̂_fs(0) = −y0.
  pi_hat_.head<4>() = xi_hat0;
  pi_hat_.tail<2>() = -y0_rad;
  l_hat_ = l_;
  w_hat_.setZero();
  rho_hat_.fill(0.0);
  fa_hat_.setZero();
  fs_hold_.setZero();
  nu_ = 0.0;
  out_ = ObserverOutput{};
  out_.xi_hat = xi_hat0;
  out_.fs_hat.setZero();
  out_.e_y = y0_rad - xi_hat0.head<2>();
  out_.rho_o = tbg_.rho(t0_s);
}

double PtObserver::sgn(double s) const {
  const double eps = config_.boundary_layer_rad;
  if (eps > 0.0) return std::clamp(s / eps, -1.0, 1.0);
  return (s > 0.0) - (s < 0.0);
}

Vec6 PtObserver::drift(const Vec6& xi, const Vec2& force) const {
  // [f₀(ξ̂, u_s); −ξ̂_fs]: the first four rows of Ā ξ̂ + Ḡ₁u_s + Ḡ_ϖ ϖ(ξ̂), the last −ξ̂_fs.
  Vec6 f;
  const Vec2 th = xi.head<2>(), om = xi.segment<2>(2);
  f.head<2>() = om;
  if (config_.nominal_model)
    f.segment<2>(2) = model_.acceleration(th, om, force);
  else
    f.segment<2>(2) = g1_.block<2, 2>(2, 0) * force;
  f.tail<2>() = -xi.tail<2>();
  return f;
}

void PtObserver::rbf_features(const Vec6& xi, const Vec2& u_s) {
  Vec6 x;
  x << xi.head<4>(), u_s;
  x = x.cwiseQuotient(rbf_scale_);
  const double w2 = config_.rbf_width * config_.rbf_width;
  for (int i = 0; i < phi_.size(); ++i)
    phi_(i) = std::exp(-(x.transpose() - centres_.row(i)).squaredNorm() / w2);
}

const ObserverOutput& PtObserver::step(const ObserverInput& in, double dt_s) {
  const Vec2& y = in.y_rad;
  const Vec2& u_s = in.u_s_nm;
  const double rho_o = tbg_.rho(in.t_s);

  if (dt_s > 0.0) {
    // Compensation terms (36)–(40) and the RBF features, frozen over the step.
    Vec6 xi0 = pi_hat_;
    xi0.tail<2>() += y;
    const Vec2 s0 = sbar(xi0) - y;
    auto sg = [&](double q) { return Vec2(sgn(q * s0(0)), sgn(q * s0(1))); };
    const Vec2 v1 = -rho_hat_[0] * sg(config_.q_u);
    const Vec2 v2 = -rho_hat_[1] * sg(config_.q_omega);
    const Vec2 v3 = -rho_hat_[2] * sg(config_.q_f);
    const Vec6 qe_s = q_y_ * s0;
    Vec6 v_eps;
    for (int i = 0; i < 6; ++i) v_eps(i) = -rho_hat_[3] * sgn(qe_s(i));
    const Vec2 v4 = -rho_hat_[4] * sg(config_.q_fs);
    rbf_features(xi0, u_s);
    const Vec6 w_phi = w_hat_.transpose() * phi_;
    const Vec6 constant = g1_ * (v1 + v2 + v3) + m_bar_ * v4 + h_inv_ * (v_eps + (l_hat_ - l_) * y) + w_phi;
    const bool time_scaled = config_.pt_form == timebase::PtForm::kTimeScaled;
    bool hold_faults = config_.healthy_sensor_in_window && tbg_.in_window(in.t_s);
    if (!time_scaled) {
      const Mat62 pi_rho = rho_o * pi_;
      // π̂' of (33), integrated with RK4 over the step (y and u_s held): the
      // nominal model has a stiff second mode that explicit Euler would not damp.
      auto deriv = [&](const Vec6& p) {
        Vec6 xi = p;
        xi.tail<2>() += y;
        const Vec2 s = sbar(xi) - y;
        return Vec6(h_inv_ * (drift(xi, u_s + fa_hat_) - l_ * s) - pi_rho * s + constant);
      };
      pi_hat_ = rk4(pi_hat_, dt_s, deriv);
      if (hold_faults) pi_hat_.tail<2>() = -y;  // ξ̂_fs = 0
    } else {
      // [π̂; f̂_a] integrated together with RK4 (f̂_a is a state of the law, not a slow bias).
      // Inside the window: the prescribed-time extended-state observer
      //   θ̂' = θ̂̇ − π_θ ν s,  θ̂̇' = f₀(θ̂, θ̂̇, u_s + f̂_a) − π_ω ν² s,  f̂_a' = −π_fa ν³ M̄(θ̂) s,
      // s = θ̂ + ξ̂_fs − y with ξ̂_fs held at its value at t0; outside, (33) with the base L and
      // f̂_a' = −l_fa s.
      nu_ = tbg_.rate(in.t_s, config_.pt_max_rate_dt / dt_s);
      const bool window = tbg_.in_window(in.t_s);
      using Vec8 = Eigen::Matrix<double, 8, 1>;
      const Mat2 m_th = model_.inertia(xi0.head<2>());
      auto deriv = [&](const Vec8& x) {
        Vec6 xi = x.head<6>();
        xi.tail<2>() += y;
        if (window) xi.tail<2>() = fs_hold_;
        const Vec2 fa = x.tail<2>();
        const Vec2 s = sbar(xi) - y;
        Vec8 d;
        if (window) {
          const Vec6 f = drift(xi, u_s + fa);
          d.head<2>() = f.head<2>() - config_.pi_theta * nu_ * s + constant.head<2>();
          d.segment<2>(2) = f.segment<2>(2) - config_.pi_omega * nu_ * nu_ * s + constant.segment<2>(2);
          d.segment<2>(4).setZero();  // π̂_fs = ξ̂_fs,hold − y, y held over the step
          d.tail<2>() = -config_.pi_fa * nu_ * nu_ * nu_ * (m_th * s);
        } else {
          d.head<6>() = h_inv_ * (drift(xi, u_s + fa) - l_ * s) + constant;
          d.tail<2>() = -config_.l_fa * s;
        }
        return d;
      };
      Vec8 x;
      x << pi_hat_, fa_hat_;
      if (window) x.segment<2>(4) = fs_hold_ - y;
      x = rk4(x, dt_s, deriv);
      pi_hat_ = x.head<6>();
      fa_hat_ = x.tail<2>();
      if (window) pi_hat_.tail<2>() = fs_hold_ - y;
      hold_faults = true;  // f̂_a already integrated above
    }

    // Adaptive laws (41)–(47): x' = γ(drive − ρ_o x) each, integrated exactly over the
    // step with drive held (x⁺ = a x + (1 − a) drive/ρ_o, a = e^{−γρ_o dt}); explicit Euler
    // would diverge once γ ρ_o dt > 2, which the retuned gains of section 4.5 reach.
    auto decay = [&](double gamma) { return std::exp(-gamma * rho_o * dt_s); };
    auto gain = [&](double gamma, double a) {  // (1 − a)/ρ_o, → γ dt as ρ_o → 0
      return rho_o > 0.0 ? (1.0 - a) / rho_o : gamma * dt_s;
    };
    const double gammas[5] = {config_.gamma_u, config_.gamma_omega, config_.gamma_f,
                              config_.gamma_eps, config_.gamma_fs};
    const double drive[5] = {(config_.q_u * s0).lpNorm<1>(), (config_.q_omega * s0).lpNorm<1>(),
                             (config_.q_f * s0).lpNorm<1>(), qe_s.lpNorm<1>(),
                             (config_.q_fs * s0).lpNorm<1>()};
    for (int i = 0; i < 5; ++i) {
      const double a = decay(gammas[i]);
      rho_hat_[i] = std::max(0.0, a * rho_hat_[i] + gain(gammas[i], a) * drive[i]);
    }
    const double al = decay(config_.gamma_l);
    l_hat_ = l_ + al * (l_hat_ - l_) - gain(config_.gamma_l, al) * ((q_y_ * s0) * y.transpose());
    const double aw = decay(config_.gamma_w);
    w_hat_ *= aw;
    const Vec6 w_drive = gain(config_.gamma_w, aw) * (q_w_ * s0);  // fixed size: no temporary on the heap
    w_hat_.noalias() -= phi_ * w_drive.transpose();
    if (!hold_faults) fa_hat_ -= dt_s * config_.l_fa * s0;
  }

  Vec6 xi = pi_hat_;
  xi.tail<2>() += y;  // (34): ξ̂ = π̂ + H⁻¹J y, H⁻¹J = [0; I]
  out_.xi_hat = xi.head<4>();
  out_.fs_hat = xi.tail<2>();
  out_.fa_hat = fa_hat_;
  out_.e_y = y - out_.fs_hat - out_.xi_hat.head<2>();
  out_.rho_o = rho_o;
  out_.bounds = rho_hat_;
  return out_;
}

const ObserverOutput& PtObserver::step_over_gap(const ObserverInput& in, double dt_s, std::uint64_t n) {
  if (n <= 1) return step(in, dt_s);
  const std::uint64_t m = std::min(n, kMaxGapSteps);
  const double h = dt_s * static_cast<double>(n) / static_cast<double>(m);
  ObserverInput sub = in;
  for (std::uint64_t i = 1; i <= m; ++i) {
    sub.t_s = in.t_s - static_cast<double>(m - i) * h;
    step(sub, h);
  }
  return out_;
}

}  // namespace ptsurg::core::observer
