#pragma once
// Deep neural network φ̂(ẑ_a) of the composite controller (eqs. 20–27, 75, 79).
//
// Weight layer j (j = 0 … κ) maps h_j ∈ R^{l_j} to a_j = ϑ̂_jᵀ h_j ∈ R^{l_{j+1}},
// then h_{j+1} = ψ_{j+1}(a_j) with the layer's activation; h_0 = [x; 1] (the bias
// is appended to the input, so layers[0] = dim(x) + 1) and the output is h_{κ+1}.
// With layers [7, 7, 8, 9, 2] and activations {tanh, tanh, logistic, linear}
// this is the network of section 4.1.
//
// Ψ_j = ∂φ̂ / ∂Vec(ϑ̂_j) (dim output × l_j·l_{j+1}, Vec column-major) is computed
// exactly by back-propagation (eq. 27 without the Taylor remainder).
//
// Weight law (79), explicit Euler over dt:
//   Vec(ϑ̂_j) ← Vec(ϑ̂_j) + dt · Γ_ϑ ( −σ_ϑ Vec(ϑ̂_j) − ρ Vec(ϑ̂_j) + Ψ_jᵀ g ),
//   g = Bᵀ P ẑ + M e_y  (dim output), supplied by the controller.
//
// All storage is allocated at construction; forward/update do not allocate.

#include "core/common.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace ptsurg::core::controller {

enum class Activation { kTanh, kLogistic, kLinear };

Activation activation_from_string(const std::string& key, const std::string& name);  // throws ConfigError
std::string to_string(Activation a);

struct DnnConfig {
  std::vector<int> layers{7, 7, 8, 9, 2};  ///< l_0 … l_{κ+1}; l_0 includes the bias input
  std::vector<Activation> activations{Activation::kTanh, Activation::kTanh, Activation::kLogistic,
                                      Activation::kLinear};  ///< one per weight layer
  double init_weight_scale = 0.1;  ///< initial weights uniform in ±scale (fixed seed)
  std::uint64_t seed = 1234;
  double gamma = 1.0;  ///< Γ_ϑ (scalar × I)
  double sigma = 1.0;  ///< σ_ϑ (scalar × I)

  void validate(const std::string& prefix) const;  ///< ≥ 2 layers, sizes ≥ 1, #activations = #layers − 1
};

class Dnn {
 public:
  explicit Dnn(const DnnConfig& config);  // validates

  int input_dim() const { return config_.layers.front() - 1; }  ///< dim(x), without the bias
  int output_dim() const { return config_.layers.back(); }
  int weight_layers() const { return static_cast<int>(weights_.size()); }  ///< κ + 1

  /// φ̂([x; 1]) (eq. 75). Stores the intermediate values for regression()/update().
  const Eigen::VectorXd& forward(const Eigen::Ref<const Eigen::VectorXd>& x);
  const Eigen::VectorXd& output() const { return output_; }

  /// Ψ_j at the input of the last forward() call.
  const Eigen::MatrixXd& regression(int j);

  /// One Euler step of (79) for every layer, at the input of the last forward() call.
  void update(const Eigen::Ref<const Eigen::VectorXd>& g, double rho, double dt_s);

  const Eigen::MatrixXd& weights(int j) const { return weights_[static_cast<std::size_t>(j)]; }
  Eigen::MatrixXd& weights(int j) { return weights_[static_cast<std::size_t>(j)]; }
  bool weights_finite() const;

  void reset();  ///< re-draws the initial weights from the seed
  const DnnConfig& config() const { return config_; }

 private:
  DnnConfig config_;
  std::vector<Eigen::MatrixXd> weights_;      // ϑ̂_j, l_j × l_{j+1}
  std::vector<Eigen::VectorXd> inputs_;       // h_j
  std::vector<Eigen::VectorXd> pre_;          // a_j
  std::vector<Eigen::MatrixXd> sens_;         // ∂φ̂/∂a_j, output × l_{j+1}
  std::vector<Eigen::MatrixXd> psi_;          // Ψ_j
  Eigen::VectorXd output_;
};

}  // namespace ptsurg::core::controller
