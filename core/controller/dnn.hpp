#pragma once
// Deep neural network φ̂(ẑ_a) of the composite controller (eqs. 20–27, 75, 79).
//
// Weight layer j (j = 0 … κ) maps h_j ∈ R^{l_j} to a_j = ϑ̂_jᵀ h_j ∈ R^{l_{j+1}},
// then h_{j+1} = ψ(a_j) with the layer's activation activations[j]; h_0 = [x; 1] (the bias
// is appended to the input, so layers[0] = dim(x) + 1) and the output is h_{κ+1}.
// With layers [7, 7, 8, 9, 2] and activations {tanh, tanh, logistic, linear}
// this is the network of section 4.1.
//
// Ψ_j = ∂φ̂ / ∂Vec(ϑ̂_j) (dim output × l_j·l_{j+1}, Vec column-major) is computed
// exactly by back-propagation (eq. 27 without the Taylor remainder).
//
// With S_j = ∂φ̂/∂a_j (output × l_{j+1}) the back-propagation is
//   S_κ = diag(ψ'_κ(a_κ)),   S_{j−1} = S_j ϑ̂_jᵀ diag(ψ'_{j−1}(a_{j−1})),
// and Ψ_j = S_j ⊗ h_jᵀ, i.e. column r + c·l_j of Ψ_j is h_j(r) · S_j(:, c)
// (entry (r, c) of ϑ̂_j is Vec index r + c·l_j); this is Ξ_j (I ⊗ ψ̂_jᵀ) of (27).
//
// Weight law (79) over dt, the leak integrated exactly and the drive held:
//   Vec(ϑ̂_j) ← e^{−dt Γ_ϑ (σ_ϑ + κ_ρ ρ)} Vec(ϑ̂_j) + dt · Γ_ϑ Ψ_jᵀ g,
//   g = Bᵀ P ẑ + M e_y  (dim output), supplied by the controller.
// (Explicit Euler on the leak, 1 − dt Γ (σ + ρ), flips sign once Γ ρ dt > 1, which a
// growing ρ reaches inside a window.) Every Ψ_j is taken at the last forward() input
// with the weights before the step. Implemented as ϑ̂_j ← a ϑ̂_j + dt Γ h_j (S_jᵀ g)ᵀ
// (Ψ_jᵀ g reshaped to l_j × l_{j+1} is h_j (S_jᵀ g)ᵀ).
//
// Initial weights: std::mt19937_64(seed), drawn layer by layer in Vec order,
// each w = scale · (2u − 1) with u = (raw >> 11) · 2⁻⁵³ ∈ [0, 1) — the same on
// every platform (no std::uniform_real_distribution).
//
// All storage is allocated at construction; forward/regression/update do not
// allocate. After update() (or a write through weights(j)) the next regression()
// or update() first re-runs the forward pass at the stored input, so Ψ_j always
// matches the current weights; output() keeps the last forward() value until then.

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
  /// The last weight layer starts at zero (the hidden layers as drawn): φ̂ ≡ 0 until it
  /// learns, so "learning off" (gamma 0) is exactly the controller without the network.
  bool zero_initial_output = false;
  double gamma = 1.0;  ///< Γ_ϑ (scalar × I); 0 switches learning off (the ablation)
  double sigma = 1.0;  ///< σ_ϑ (scalar × I)
  double rho_leak = 1.0;  ///< κ_ρ: the leak of (79) is −(σ_ϑ + κ_ρ ρ)ϑ̂ (paper: κ_ρ = 1)

  /// ≥ 2 layers, sizes in [1, kMaxLayerWidth], #activations = #layers − 1,
  /// init_weight_scale ≥ 0, gamma ≥ 0 (0: learning off), sigma ≥ 0, rho_leak ≥ 0, all finite.
  void validate(const std::string& prefix) const;
  static constexpr int kMaxLayerWidth = 4096;
};

class Dnn {
 public:
  explicit Dnn(const DnnConfig& config);  // validates (key prefix "dnn")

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
  /// Mutable access marks the cached forward pass stale (write before the next regression()).
  Eigen::MatrixXd& weights(int j) {
    forward_stale_ = true;
    return weights_[static_cast<std::size_t>(j)];
  }
  bool weights_finite() const;
  double weight_norm() const;  ///< Frobenius norm over all layers

  void reset();  ///< re-draws the initial weights from the seed
  const DnnConfig& config() const { return config_; }

 private:
  DnnConfig config_;
  std::vector<Eigen::MatrixXd> weights_;      // ϑ̂_j, l_j × l_{j+1}
  std::vector<Eigen::VectorXd> inputs_;       // h_j
  std::vector<Eigen::VectorXd> pre_;          // a_j
  std::vector<Eigen::MatrixXd> sens_;         // ∂φ̂/∂a_j, output × l_{j+1}
  std::vector<Eigen::MatrixXd> psi_;          // Ψ_j
  std::vector<Eigen::VectorXd> sens_t_g_;     // S_jᵀ g, l_{j+1} (update scratch)
  Eigen::VectorXd output_;
  bool forward_stale_ = true;  // weights changed since the cached forward pass
  bool sens_valid_ = false;    // sens_ matches the cached forward pass

  void draw_weights();
  void run_forward();   // h_0 = inputs_[0] → pre_, inputs_, output_
  void refresh();       // forward (if stale) and back-propagation (if not valid)
  void backpropagate();
};

}  // namespace ptsurg::core::controller
