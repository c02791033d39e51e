// Deep neural network of the composite controller (eqs. 20–27, 75, 79):
// Ψ_j against central finite differences of the output, the weight law (79)
// against the formula applied by hand, decay, a gradient-descent sanity check,
// determinism of the initial weights, no allocation in the step.

#include "core/controller/dnn.hpp"

#include "tests/support/alloc_counter.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>


using ptsurg::core::ConfigError;
using namespace ptsurg::core::controller;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Central-difference step on a weight, and the relative tolerance of Ψ_j against it
/// (truncation O(h²) ≈ 1e-10, round-off ε|φ|/h ≈ 1e-11, relative to max|Ψ_j|).
constexpr double kFdStep = 1e-5;
constexpr double kFdRelTol = 1e-6;
/// Two evaluations of the same law in a different order of operations: round-off only.
constexpr double kRoundOffTol = 1e-14;

Eigen::VectorXd uniform_vector(std::mt19937_64& rng, Eigen::Index n, double scale) {
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i)
    v(i) = scale * (2.0 * static_cast<double>(rng() >> 11) * 0x1.0p-53 - 1.0);
  return v;
}

DnnConfig architecture_a() {  // section 4.1 default
  DnnConfig c;
  c.layers = {7, 7, 8, 9, 2};
  c.activations = {Activation::kTanh, Activation::kTanh, Activation::kLogistic, Activation::kLinear};
  return c;
}

DnnConfig architecture_b() {
  DnnConfig c;
  c.layers = {7, 15, 15, 15, 15, 2};
  c.activations = {Activation::kTanh, Activation::kTanh, Activation::kTanh, Activation::kLogistic,
                   Activation::kLinear};
  return c;
}

DnnConfig tiny() {
  DnnConfig c;
  c.layers = {3, 2, 2};
  c.activations = {Activation::kTanh, Activation::kLinear};
  c.init_weight_scale = 0.8;
  c.gamma = 0.7;
  c.sigma = 0.3;
  return c;
}

std::string rejected_key(const DnnConfig& c) {
  try {
    c.validate("controller.ptftc.dnn");
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "<accepted>";
}

Eigen::VectorXd vec(const Eigen::MatrixXd& m) {
  return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
}

}  // namespace

TEST_CASE("regression matrices match central finite differences", "[dnn]") {
  std::mt19937_64 rng(20240611);
  for (const DnnConfig& base : {architecture_a(), architecture_b()}) {
    for (double scale : {0.1, 0.7}) {  // near-linear and saturating regimes
      DnnConfig c = base;
      c.init_weight_scale = scale;
      Dnn dnn(c);
      const Eigen::VectorXd x = uniform_vector(rng, dnn.input_dim(), 1.5);
      dnn.forward(x);
      for (int j = 0; j < dnn.weight_layers(); ++j) {
        const Eigen::MatrixXd psi = dnn.regression(j);
        const Eigen::Index lj = c.layers[static_cast<std::size_t>(j)];
        const Eigen::Index lj1 = c.layers[static_cast<std::size_t>(j) + 1];
        REQUIRE(psi.rows() == dnn.output_dim());
        REQUIRE(psi.cols() == lj * lj1);
        const double ref = std::max(psi.cwiseAbs().maxCoeff(), 1e-12);
        double worst = 0.0;
        for (Eigen::Index r = 0; r < lj; ++r) {
          for (Eigen::Index col = 0; col < lj1; ++col) {
            const double w0 = dnn.weights(j)(r, col);
            dnn.weights(j)(r, col) = w0 + kFdStep;
            const Eigen::VectorXd plus = dnn.forward(x);
            dnn.weights(j)(r, col) = w0 - kFdStep;
            const Eigen::VectorXd minus = dnn.forward(x);
            dnn.weights(j)(r, col) = w0;
            const Eigen::VectorXd fd = (plus - minus) / (2.0 * kFdStep);
            worst = std::max(worst, (fd - psi.col(r + col * lj)).cwiseAbs().maxCoeff());  // Vec index
          }
        }
        INFO("layers " << c.layers.size() << ", scale " << scale << ", j = " << j
                       << ": max|Ψ| = " << ref << ", max|FD − Ψ| = " << worst);
        REQUIRE(worst <= kFdRelTol * ref);
        REQUIRE(ref > 1e-8);  // the check is not vacuous
      }
    }
  }
}

TEST_CASE("forward is eq. 75 with the bias appended to the input", "[dnn]") {
  Dnn dnn(tiny());
  const Eigen::Vector2d x{0.4, -1.3};
  const Eigen::VectorXd phi = dnn.forward(x);
  const Eigen::Vector3d xa{x(0), x(1), 1.0};
  const Eigen::VectorXd h1 = (dnn.weights(0).transpose() * xa).array().tanh().matrix();
  const Eigen::VectorXd expected = dnn.weights(1).transpose() * h1;
  REQUIRE((phi - expected).cwiseAbs().maxCoeff() <= kRoundOffTol);
  REQUIRE(dnn.output() == phi);
  REQUIRE(dnn.input_dim() == 2);
  REQUIRE(dnn.output_dim() == 2);
  REQUIRE(dnn.weight_layers() == 2);
}

TEST_CASE("update applies eq. 79 with every Psi_j taken before any change", "[dnn]") {
  for (const DnnConfig& base : {tiny(), architecture_a()}) {
    DnnConfig c = base;
    c.init_weight_scale = 0.8;
    c.gamma = 0.7;
    c.sigma = 0.3;
    Dnn dnn(c);
    std::mt19937_64 rng(99);
    const Eigen::VectorXd x = uniform_vector(rng, dnn.input_dim(), 1.0);
    const Eigen::VectorXd g = uniform_vector(rng, dnn.output_dim(), 3.0);
    const double rho = 2.5, dt = 0.05;  // large enough that a stale Ψ would show

    dnn.forward(x);
    std::vector<Eigen::VectorXd> expected;
    for (int j = 0; j < dnn.weight_layers(); ++j) {
      const Eigen::VectorXd w = vec(dnn.weights(j));
      const Eigen::MatrixXd psi = dnn.regression(j);
      expected.push_back(w + dt * c.gamma * (-c.sigma * w - rho * w + psi.transpose() * g));
    }
    dnn.update(g, rho, dt);
    for (int j = 0; j < dnn.weight_layers(); ++j) {
      const Eigen::VectorXd got = vec(dnn.weights(j));
      INFO("layer " << j);
      REQUIRE((got - expected[static_cast<std::size_t>(j)]).cwiseAbs().maxCoeff() <= kRoundOffTol);
    }
  }
}

TEST_CASE("with g = 0 the weights decay by exactly (1 - dt Gamma (sigma + rho))", "[dnn]") {
  DnnConfig c = architecture_b();
  c.gamma = 2.0;
  c.sigma = 0.4;
  Dnn dnn(c);
  dnn.forward(Eigen::VectorXd::Constant(dnn.input_dim(), 0.3));
  std::vector<Eigen::MatrixXd> before;
  for (int j = 0; j < dnn.weight_layers(); ++j) before.push_back(dnn.weights(j));
  const double rho = 7.0, dt = 1e-3;
  dnn.update(Eigen::VectorXd::Zero(dnn.output_dim()), rho, dt);
  const double factor = 1.0 - dt * c.gamma * (c.sigma + rho);
  for (int j = 0; j < dnn.weight_layers(); ++j) {
    const Eigen::MatrixXd expected = before[static_cast<std::size_t>(j)] * factor;
    // One multiplication by the same factor: equal to the last bit.
    REQUIRE((dnn.weights(j) - expected).cwiseAbs().maxCoeff() <=
            std::numeric_limits<double>::epsilon() * expected.cwiseAbs().maxCoeff());
  }
}

TEST_CASE("regression after update reflects the new weights", "[dnn]") {
  Dnn dnn(architecture_a());
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(6, -1.0, 1.0);
  dnn.forward(x);
  dnn.update(Eigen::Vector2d{1.0, -2.0}, 1.0, 0.1);
  Dnn fresh(architecture_a());
  for (int j = 0; j < dnn.weight_layers(); ++j) fresh.weights(j) = dnn.weights(j);
  fresh.forward(x);
  for (int j = 0; j < dnn.weight_layers(); ++j) REQUIRE(dnn.regression(j) == fresh.regression(j));
  REQUIRE(dnn.output() == fresh.output());
}

TEST_CASE("gradient descent with g = target - output reduces the error", "[dnn]") {
  for (const DnnConfig& base : {architecture_a(), architecture_b()}) {
    DnnConfig c = base;
    c.sigma = 0.0;  // plain gradient flow on ½‖φ̂ − target‖²
    c.gamma = 1.0;
    Dnn dnn(c);
    const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(dnn.input_dim(), -0.5, 0.8);
    const Eigen::Vector2d target{0.6, -0.4};
    const double e0 = (dnn.forward(x) - target).norm();
    double prev = e0;
    for (int k = 0; k < 500; ++k) {
      const Eigen::VectorXd g = target - dnn.forward(x);
      dnn.update(g, 0.0, 0.02);
      const double e = (dnn.forward(x) - target).norm();
      REQUIRE(e <= prev);  // small step: monotone descent
      prev = e;
    }
    INFO("initial error " << e0 << ", final " << prev);
    REQUIRE(prev < 1e-3 * e0);
    REQUIRE(dnn.weights_finite());
  }
}

TEST_CASE("initial weights are deterministic from the seed", "[dnn]") {
  // The standard fixes mt19937_64: the 10000th output of the default seed.
  std::mt19937_64 check;
  check.discard(9999);
  REQUIRE(check() == 9981545732273789042ull);

  DnnConfig c = architecture_a();
  c.init_weight_scale = 0.25;
  Dnn a(c), b(c);
  std::mt19937_64 rng(c.seed);
  for (int j = 0; j < a.weight_layers(); ++j) {
    REQUIRE(a.weights(j) == b.weights(j));
    REQUIRE(a.weights(j).cwiseAbs().maxCoeff() <= 0.25);
    REQUIRE(a.weights(j).rows() == c.layers[static_cast<std::size_t>(j)]);
    REQUIRE(a.weights(j).cols() == c.layers[static_cast<std::size_t>(j) + 1]);
    for (Eigen::Index i = 0; i < a.weights(j).size(); ++i) {  // documented mapping, Vec order
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      REQUIRE(a.weights(j).data()[i] == 0.25 * (2.0 * u - 1.0));
    }
  }
  const Eigen::MatrixXd w0 = a.weights(0);
  a.update(Eigen::Vector2d{1.0, 1.0}, 1.0, 0.1);
  REQUIRE(a.weights(0) != w0);
  a.reset();
  REQUIRE(a.weights(0) == w0);

  c.seed = 4321;
  Dnn other(c);
  REQUIRE(other.weights(0) != w0);
}

TEST_CASE("forward, regression and update do not allocate", "[dnn][alloc]") {
  {  // the counter works (Eigen allocates through malloc)
    ptsurg::support::AllocScope scope;
    Eigen::VectorXd v = Eigen::VectorXd::Zero(50);
    [[maybe_unused]] static volatile double sink = 0.0;
    sink = v.sum();
    REQUIRE(scope.stop().total() >= 1);
  }
  for (const DnnConfig& c : {architecture_a(), architecture_b()}) {
    Dnn dnn(c);
    Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(dnn.input_dim(), -1.0, 1.0);
    Eigen::VectorXd g = Eigen::VectorXd::Constant(dnn.output_dim(), 0.5);
    double acc = 0.0;
    ptsurg::support::AllocScope scope;
    for (int k = 0; k < 50; ++k) {
      x(0) = 0.01 * k;
      acc += dnn.forward(x).sum();
      for (int j = 0; j < dnn.weight_layers(); ++j) acc += dnn.regression(j)(0, 0);
      dnn.update(g, 3.0, 1e-3);
      acc += dnn.regression(0)(1, 2);  // re-runs the stale forward pass
    }
    const long allocations = scope.stop().total();
    REQUIRE(std::isfinite(acc));
    REQUIRE(allocations == 0);
  }
}

TEST_CASE("activation names", "[dnn][validate]") {
  for (Activation a : {Activation::kTanh, Activation::kLogistic, Activation::kLinear})
    REQUIRE(activation_from_string("k", to_string(a)) == a);
  try {
    activation_from_string("controller.ptftc.dnn.activations[2]", "relu");
    FAIL("relu accepted");
  } catch (const ConfigError& e) {
    REQUIRE(e.key() == "controller.ptftc.dnn.activations[2]");
    const std::string what = e.what();
    REQUIRE(what.find("relu") != std::string::npos);
    REQUIRE(what.find("tanh") != std::string::npos);
    REQUIRE(what.find("logistic") != std::string::npos);
    REQUIRE(what.find("linear") != std::string::npos);
  }
}

TEST_CASE("DnnConfig::validate names the offending key", "[dnn][validate]") {
  REQUIRE(rejected_key(architecture_a()) == "<accepted>");
  REQUIRE(rejected_key(architecture_b()) == "<accepted>");
  auto with = [](auto mutate) {
    DnnConfig c = architecture_a();
    mutate(c);
    return rejected_key(c);
  };
  const std::string p = "controller.ptftc.dnn";
  CHECK(with([](DnnConfig& c) { c.layers = {7}; }) == p + ".layers");
  CHECK(with([](DnnConfig& c) { c.layers = {}; }) == p + ".layers");
  CHECK(with([](DnnConfig& c) { c.layers[2] = 0; }) == p + ".layers[2]");
  CHECK(with([](DnnConfig& c) { c.layers[0] = -3; }) == p + ".layers[0]");
  CHECK(with([](DnnConfig& c) { c.layers[1] = 1 << 20; }) == p + ".layers[1]");
  CHECK(with([](DnnConfig& c) { c.activations.pop_back(); }) == p + ".activations");
  CHECK(with([](DnnConfig& c) { c.activations.push_back(Activation::kTanh); }) == p + ".activations");
  CHECK(with([](DnnConfig& c) { c.init_weight_scale = -0.1; }) == p + ".init_weight_scale");
  CHECK(with([](DnnConfig& c) { c.init_weight_scale = kNaN; }) == p + ".init_weight_scale");
  CHECK(with([](DnnConfig& c) { c.gamma = -1.0; }) == p + ".gamma");  // 0 is learning off (accepted)
  CHECK(with([](DnnConfig& c) { c.gamma = kNaN; }) == p + ".gamma");
  CHECK(with([](DnnConfig& c) { c.sigma = -1.0; }) == p + ".sigma");
  CHECK(with([](DnnConfig& c) { c.sigma = std::numeric_limits<double>::infinity(); }) ==
        p + ".sigma");
  CHECK(with([](DnnConfig& c) { c.sigma = 0.0; }) == "<accepted>");
  CHECK(with([](DnnConfig& c) { c.init_weight_scale = 0.0; }) == "<accepted>");
  CHECK(with([](DnnConfig& c) {
          c.layers = {1, 1};
          c.activations = {Activation::kLinear};
        }) == "<accepted>");

  DnnConfig bad = architecture_a();
  bad.gamma = -1.0;
  REQUIRE_THROWS_AS(Dnn(bad), ConfigError);
}
