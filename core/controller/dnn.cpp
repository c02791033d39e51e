// Deep neural network of the composite controller, eqs. (20)–(27), (75), (79).
// See dnn.hpp for the layer convention, the back-propagation and the weight law.

#include "core/controller/dnn.hpp"

#include <cassert>
#include <cmath>
#include <random>

namespace ptsurg::core::controller {

namespace {

/// ψ'(a) expressed through h = ψ(a) (no extra storage): tanh' = 1 − h²,
/// logistic' = h (1 − h), linear' = 1.
double derivative_from_output(Activation a, double h) {
  switch (a) {
    case Activation::kTanh:
      return 1.0 - h * h;
    case Activation::kLogistic:
      return h * (1.0 - h);
    case Activation::kLinear:
      return 1.0;
  }
  return 1.0;
}

void activate(Activation a, const Eigen::VectorXd& pre, Eigen::VectorXd& out) {
  switch (a) {
    case Activation::kTanh:
      out = pre.array().tanh().matrix();
      return;
    case Activation::kLogistic:
      // 1 / (1 + e^{−a}): e^{−a} → +inf gives 0, never NaN.
      out = (1.0 + (-pre.array()).exp()).inverse().matrix();
      return;
    case Activation::kLinear:
      out = pre;
      return;
  }
}

bool known(Activation a) {
  return a == Activation::kTanh || a == Activation::kLogistic || a == Activation::kLinear;
}

}  // namespace

Activation activation_from_string(const std::string& key, const std::string& name) {
  if (name == "tanh") return Activation::kTanh;
  if (name == "logistic") return Activation::kLogistic;
  if (name == "linear") return Activation::kLinear;
  throw ConfigError(key, "unknown activation '" + name + "' (allowed: tanh, logistic, linear)");
}

std::string to_string(Activation a) {
  switch (a) {
    case Activation::kTanh:
      return "tanh";
    case Activation::kLogistic:
      return "logistic";
    case Activation::kLinear:
      return "linear";
  }
  return "unknown";
}

void DnnConfig::validate(const std::string& prefix) const {
  if (layers.size() < 2)
    throw ConfigError(prefix + ".layers", "needs at least 2 sizes (input incl. bias, output); got " +
                                              std::to_string(layers.size()));
  for (std::size_t i = 0; i < layers.size(); ++i) {
    if (layers[i] < 1 || layers[i] > kMaxLayerWidth)
      throw ConfigError(prefix + ".layers[" + std::to_string(i) + "]",
                        "must be in [1, " + std::to_string(kMaxLayerWidth) + "] (got " +
                            std::to_string(layers[i]) + ")");
  }
  if (activations.size() != layers.size() - 1)
    throw ConfigError(prefix + ".activations",
                      "needs one activation per weight layer: " + std::to_string(layers.size() - 1) +
                          " for " + std::to_string(layers.size()) + " layers (got " +
                          std::to_string(activations.size()) + ")");
  for (std::size_t i = 0; i < activations.size(); ++i) {
    if (!known(activations[i]))
      throw ConfigError(prefix + ".activations[" + std::to_string(i) + "]",
                        "must be tanh, logistic or linear");
  }
  check::non_negative(prefix + ".init_weight_scale", init_weight_scale);
  check::non_negative(prefix + ".gamma", gamma);  // 0: learning off (the ablation of compare)
  check::non_negative(prefix + ".sigma", sigma);
  check::non_negative(prefix + ".rho_leak", rho_leak);
}

Dnn::Dnn(const DnnConfig& config) : config_(config) {
  config_.validate("dnn");
  const std::size_t n = config_.layers.size() - 1;  // weight layers κ + 1
  const Eigen::Index out = config_.layers.back();
  weights_.resize(n);
  inputs_.resize(n);
  pre_.resize(n);
  sens_.resize(n);
  psi_.resize(n);
  sens_t_g_.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Index lj = config_.layers[j];
    const Eigen::Index lj1 = config_.layers[j + 1];
    weights_[j] = Eigen::MatrixXd::Zero(lj, lj1);
    inputs_[j] = Eigen::VectorXd::Zero(lj);
    pre_[j] = Eigen::VectorXd::Zero(lj1);
    sens_[j] = Eigen::MatrixXd::Zero(out, lj1);
    psi_[j] = Eigen::MatrixXd::Zero(out, lj * lj1);
    sens_t_g_[j] = Eigen::VectorXd::Zero(lj1);
  }
  output_ = Eigen::VectorXd::Zero(out);
  inputs_[0](inputs_[0].size() - 1) = 1.0;  // bias; x = 0 until the first forward()
  draw_weights();
}

void Dnn::draw_weights() {
  std::mt19937_64 rng(config_.seed);
  constexpr double kTwoPowMinus53 = 1.0 / 9007199254740992.0;  // 2⁻⁵³
  for (auto& w : weights_) {
    for (Eigen::Index i = 0; i < w.size(); ++i) {  // column-major: Vec order
      const double u = static_cast<double>(rng() >> 11) * kTwoPowMinus53;  // [0, 1)
      w.data()[i] = config_.init_weight_scale * (2.0 * u - 1.0);
    }
  }
  if (config_.zero_initial_output) weights_.back().setZero();
  forward_stale_ = true;
  sens_valid_ = false;
}

void Dnn::reset() { draw_weights(); }

double Dnn::weight_norm() const {
  double s = 0.0;
  for (const auto& w : weights_) s += w.squaredNorm();
  return std::sqrt(s);
}

bool Dnn::weights_finite() const {
  for (const auto& w : weights_)
    if (!w.allFinite()) return false;
  return true;
}

void Dnn::run_forward() {
  const std::size_t n = weights_.size();
  for (std::size_t j = 0; j < n; ++j) {
    // a_j = ϑ̂_jᵀ h_j; lazy (coefficient-based) product: no temporary, no allocation.
    pre_[j].noalias() = weights_[j].transpose().lazyProduct(inputs_[j]);
    activate(config_.activations[j], pre_[j], j + 1 < n ? inputs_[j + 1] : output_);
  }
  forward_stale_ = false;
  sens_valid_ = false;
}

const Eigen::VectorXd& Dnn::forward(const Eigen::Ref<const Eigen::VectorXd>& x) {
  assert(x.size() == input_dim());
  inputs_[0].head(x.size()) = x;
  inputs_[0](inputs_[0].size() - 1) = 1.0;
  run_forward();
  return output_;
}

void Dnn::backpropagate() {
  const std::size_t n = weights_.size();
  // S_κ = diag(ψ'_κ(a_κ)).
  Eigen::MatrixXd& last = sens_[n - 1];
  last.setZero();
  for (Eigen::Index i = 0; i < output_.size(); ++i)
    last(i, i) = derivative_from_output(config_.activations[n - 1], output_(i));
  // S_{j−1} = S_j ϑ̂_jᵀ diag(ψ'_{j−1}(a_{j−1})), with ψ_{j−1}(a_{j−1}) = h_j.
  for (std::size_t j = n - 1; j >= 1; --j) {
    Eigen::MatrixXd& s = sens_[j - 1];
    s.noalias() = sens_[j].lazyProduct(weights_[j].transpose());
    const Activation act = config_.activations[j - 1];
    for (Eigen::Index c = 0; c < s.cols(); ++c) s.col(c) *= derivative_from_output(act, inputs_[j](c));
  }
  sens_valid_ = true;
}

void Dnn::refresh() {
  if (forward_stale_) run_forward();
  if (!sens_valid_) backpropagate();
}

const Eigen::MatrixXd& Dnn::regression(int j) {
  assert(j >= 0 && j < weight_layers());
  refresh();
  const auto k = static_cast<std::size_t>(j);
  const Eigen::VectorXd& h = inputs_[k];
  const Eigen::MatrixXd& s = sens_[k];
  Eigen::MatrixXd& psi = psi_[k];
  const Eigen::Index lj = h.size();
  // Ψ_j = S_j ⊗ h_jᵀ: column r + c·l_j is h_j(r) · S_j(:, c).
  for (Eigen::Index c = 0; c < s.cols(); ++c)
    for (Eigen::Index r = 0; r < lj; ++r) psi.col(r + c * lj) = h(r) * s.col(c);
  return psi;
}

void Dnn::update(const Eigen::Ref<const Eigen::VectorXd>& g, double rho, double dt_s) {
  assert(g.size() == output_dim());
  refresh();  // every Ψ_j (through S_j, h_j) at the current weights, before any change
  const double gain = dt_s * config_.gamma;
  const double decay = std::exp(-gain * (config_.sigma + config_.rho_leak * rho));
  const std::size_t n = weights_.size();
  // All S_jᵀ g first: S_j depends on the weights of the layers above j.
  for (std::size_t j = 0; j < n; ++j) sens_t_g_[j].noalias() = sens_[j].transpose().lazyProduct(g);
  for (std::size_t j = 0; j < n; ++j) {
    Eigen::MatrixXd& w = weights_[j];
    const Eigen::VectorXd& h = inputs_[j];
    const Eigen::VectorXd& v = sens_t_g_[j];
    w *= decay;
    // += dt Γ h_j (S_jᵀ g)ᵀ, column by column (no outer-product temporary).
    for (Eigen::Index c = 0; c < w.cols(); ++c) w.col(c) += (gain * v(c)) * h;
  }
  forward_stale_ = true;
  sens_valid_ = false;
}

}  // namespace ptsurg::core::controller
