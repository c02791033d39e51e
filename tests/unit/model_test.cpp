// Cross-checks of the two-segment PCC robot model (core/model/robot_model.hpp):
// analytic derivatives against finite differences, Ṁ − 2C skew symmetry, the
// Christoffel C against the Euler–Lagrange terms, energy conservation of the
// unforced undamped plant, the θ → 0 limit, the 3-D kinematics of eqs. 1–3
// against the planar disk positions, and validate().

#include "core/model/robot_model.hpp"

#include "tests/support/alloc_counter.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using ptsurg::core::ConfigError;
using ptsurg::core::Mat2;
using ptsurg::core::Vec2;
using ptsurg::core::Vec3;
using ptsurg::core::model::RobotModel;
using ptsurg::core::model::RobotParams;

constexpr double kPi = 3.14159265358979323846;
constexpr unsigned kSeed = 1234;

// Named tolerances. FD steps are chosen so truncation (∝ h²) and round-off
// (∝ ε/h) are both far below the tolerance.
constexpr double kFdStep = 1.0e-6;           ///< central-difference step in θ, rad
constexpr double kFdRelTol = 1.0e-7;         ///< FD vs analytic, relative to the quantity's scale
constexpr double kRoundOffRelTol = 1.0e-13;  ///< identities exact up to round-off
constexpr double kEnergyRelDriftTol = 1.0e-9;  ///< RK4, dt = 1e-5 s, 1 s
constexpr double kContinuityLipschitz = 10.0;  ///< |X(ε) − X(0)| ≤ L·ε·scale(X)

double mat_scale(const Mat2& m) { return std::max(m.cwiseAbs().maxCoeff(), 1e-300); }

std::vector<Vec2> workspace_samples(int count) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  std::vector<Vec2> out;
  // Fixed points: zero, near zero, both sides of the series switch (|a| = 0.5
  // for the tip disk and, at θ = 2.5, for the first of five disks), the corners.
  for (const Vec2& v : {Vec2(0.0, 0.0), Vec2(1e-7, -1e-7), Vec2(0.4999, 0.5001), Vec2(-0.5001, 0.4999),
                        Vec2(2.4999, -2.5001), Vec2(kPi, kPi), Vec2(-kPi, kPi), Vec2(kPi, 0.0),
                        Vec2(0.0, -kPi)})
    out.push_back(v);
  while (static_cast<int>(out.size()) < count) out.emplace_back(u(rng), u(rng));
  return out;
}

Vec2 random_velocity(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  return {u(rng), u(rng)};
}

/// Independent closed form of a PCC arc point (x, z) = l/θ (1 − cos θ, sin θ),
/// using the half-angle form of 1 − cos; valid only away from θ = 0.
Vec2 arc_point_closed_form(double length, double theta) {
  const double h = std::sin(0.5 * theta);
  return {length * 2.0 * h * h / theta, length * std::sin(theta) / theta};
}

struct PlantState {
  Vec2 theta;
  Vec2 theta_dot;
};

PlantState rk4_step(const RobotModel& model, const PlantState& x, double dt_s) {
  const Vec2 f = Vec2::Zero();
  auto deriv = [&](const PlantState& s) {
    return PlantState{s.theta_dot, model.acceleration(s.theta, s.theta_dot, f)};
  };
  auto add = [](const PlantState& a, const PlantState& b, double h) {
    return PlantState{a.theta + h * b.theta, a.theta_dot + h * b.theta_dot};
  };
  const PlantState k1 = deriv(x);
  const PlantState k2 = deriv(add(x, k1, 0.5 * dt_s));
  const PlantState k3 = deriv(add(x, k2, 0.5 * dt_s));
  const PlantState k4 = deriv(add(x, k3, dt_s));
  return PlantState{x.theta + dt_s / 6.0 * (k1.theta + 2.0 * k2.theta + 2.0 * k3.theta + k4.theta),
                    x.theta_dot + dt_s / 6.0 * (k1.theta_dot + 2.0 * k2.theta_dot + 2.0 * k3.theta_dot +
                                                k4.theta_dot)};
}

double total_energy(const RobotModel& model, const PlantState& x) {
  return model.kinetic_energy(x.theta, x.theta_dot) + model.potential_energy(x.theta);
}

}  // namespace

TEST_CASE("M(θ) is symmetric positive definite over the workspace", "[model]") {
  const RobotModel model(RobotParams{});
  // 41 × 41 grid over [−π, π]² plus seeded samples.
  std::vector<Vec2> points = workspace_samples(200);
  constexpr int kGrid = 41;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j)
      points.emplace_back(-kPi + 2.0 * kPi * i / (kGrid - 1), -kPi + 2.0 * kPi * j / (kGrid - 1));
  for (const Vec2& th : points) {
    const Mat2 m = model.inertia(th);
    INFO("theta = " << th.transpose());
    REQUIRE(m.allFinite());
    REQUIRE(std::abs(m(0, 1) - m(1, 0)) <= kRoundOffRelTol * mat_scale(m));
    const Eigen::SelfAdjointEigenSolver<Mat2> eig(m);
    REQUIRE(eig.eigenvalues().minCoeff() > 0.0);
    REQUIRE(m.llt().info() == Eigen::Success);
  }
}

TEST_CASE("kinetic energy equals ½ Σ m |ṗ|² + ½ Σ I φ̇² of the disks", "[model]") {
  // Independent of M: disk velocities by central differences of disk_position_m.
  const RobotParams prm{};
  const RobotModel model(prm);
  std::mt19937 rng(kSeed);
  for (const Vec2& th : workspace_samples(40)) {
    const Vec2 thd = random_velocity(rng);
    double t_ref = 0.0;
    for (int seg = 0; seg < 2; ++seg) {
      for (int j = 1; j <= prm.disks_per_segment; ++j) {
        const Vec2 v = (model.disk_position_m(seg, j, th + kFdStep * thd) -
                        model.disk_position_m(seg, j, th - kFdStep * thd)) /
                       (2.0 * kFdStep);
        const double sigma = static_cast<double>(j) / prm.disks_per_segment;
        const double phi_dot = seg == 0 ? sigma * thd[0] : thd[0] + sigma * thd[1];
        t_ref += 0.5 * prm.disk_mass_kg * v.squaredNorm() + 0.5 * prm.disk_inertia_kgm2 * phi_dot * phi_dot;
      }
    }
    INFO("theta = " << th.transpose() << ", theta_dot = " << thd.transpose());
    REQUIRE(model.kinetic_energy(th, thd) == Approx(t_ref).epsilon(kFdRelTol));
  }
}

TEST_CASE("∂M/∂θ matches central finite differences of M", "[model]") {
  const RobotModel model(RobotParams{});
  for (const Vec2& th : workspace_samples(100)) {
    const auto dm = model.inertia_derivative(th);
    const double scale = mat_scale(model.inertia(th));
    for (int k = 0; k < 2; ++k) {
      const Vec2 e = Vec2::Unit(k) * kFdStep;
      const Mat2 fd = (model.inertia(th + e) - model.inertia(th - e)) / (2.0 * kFdStep);
      INFO("theta = " << th.transpose() << ", k = " << k << "\nanalytic\n" << dm[k] << "\nfd\n" << fd);
      REQUIRE((dm[k] - fd).cwiseAbs().maxCoeff() <= kFdRelTol * scale);
      REQUIRE(std::abs(dm[k](0, 1) - dm[k](1, 0)) <= kRoundOffRelTol * scale);
    }
  }
}

TEST_CASE("Ṁ − 2C is skew-symmetric", "[model]") {
  const RobotModel model(RobotParams{});
  std::mt19937 rng(kSeed);
  for (const Vec2& th : workspace_samples(100)) {
    const Vec2 thd = random_velocity(rng);
    const Mat2 c = model.coriolis(th, thd);
    const double scale = mat_scale(model.inertia(th)) * thd.cwiseAbs().maxCoeff();
    INFO("theta = " << th.transpose() << ", theta_dot = " << thd.transpose());

    // Ṁ by central differences along θ̇.
    const Mat2 m_dot_fd =
        (model.inertia(th + kFdStep * thd) - model.inertia(th - kFdStep * thd)) / (2.0 * kFdStep);
    const Mat2 n_fd = m_dot_fd - 2.0 * c;
    REQUIRE((n_fd + n_fd.transpose()).cwiseAbs().maxCoeff() <= kFdRelTol * scale);

    // With the analytic Ṁ = Σ_k ∂M/∂θ_k θ̇_k the identity holds to round-off.
    const auto dm = model.inertia_derivative(th);
    const Mat2 n = dm[0] * thd[0] + dm[1] * thd[1] - 2.0 * c;
    REQUIRE((n + n.transpose()).cwiseAbs().maxCoeff() <= kRoundOffRelTol * scale);
  }
}

TEST_CASE("C θ̇ equals the Euler–Lagrange velocity terms Ṁ θ̇ − ½ ∂(θ̇ᵀ M θ̇)/∂θ", "[model]") {
  const RobotModel model(RobotParams{});
  std::mt19937 rng(kSeed + 1);
  for (const Vec2& th : workspace_samples(60)) {
    const Vec2 thd = random_velocity(rng);
    const Mat2 m_dot =
        (model.inertia(th + kFdStep * thd) - model.inertia(th - kFdStep * thd)) / (2.0 * kFdStep);
    Vec2 dt_dtheta;
    for (int i = 0; i < 2; ++i) {
      const Vec2 e = Vec2::Unit(i) * kFdStep;
      dt_dtheta[i] = (model.kinetic_energy(th + e, thd) - model.kinetic_energy(th - e, thd)) / (2.0 * kFdStep);
    }
    const Vec2 expected = m_dot * thd - dt_dtheta;
    const Vec2 got = model.coriolis(th, thd) * thd;
    const double scale = mat_scale(model.inertia(th)) * thd.squaredNorm();
    INFO("theta = " << th.transpose() << ", got " << got.transpose() << ", expected " << expected.transpose());
    REQUIRE((got - expected).cwiseAbs().maxCoeff() <= kFdRelTol * scale);
  }
}

TEST_CASE("K(θ) matches central finite differences of the potential energy", "[model]") {
  RobotParams vertical{};
  vertical.gravity_direction = {0.3, -1.0};  // a tilted base, so both gravity components act
  for (const RobotParams& prm : {RobotParams{}, vertical}) {
    const RobotModel model(prm);
    for (const Vec2& th : workspace_samples(100)) {
      const Vec2 k = model.potential_force(th);
      Vec2 fd;
      for (int i = 0; i < 2; ++i) {
        const Vec2 e = Vec2::Unit(i) * kFdStep;
        fd[i] = (model.potential_energy(th + e) - model.potential_energy(th - e)) / (2.0 * kFdStep);
      }
      // Scale: the elastic torque at the workspace edge.
      const double scale = model.stiffness_nm_per_rad().maxCoeff() * kPi;
      INFO("theta = " << th.transpose() << ", K = " << k.transpose() << ", fd = " << fd.transpose());
      REQUIRE((k - fd).cwiseAbs().maxCoeff() <= kFdRelTol * scale);
    }
  }
}

TEST_CASE("potential energy is zero at θ = 0 and K is purely elastic without gravity", "[model]") {
  const RobotModel model(RobotParams{});
  // Same disk loop and summation order as the stored θ = 0 offset: exact.
  REQUIRE(model.potential_energy(Vec2::Zero()) == 0.0);

  RobotParams no_gravity{};
  no_gravity.gravity_mps2 = 0.0;
  const RobotModel elastic(no_gravity);
  const Vec2 kb = elastic.stiffness_nm_per_rad();
  for (const Vec2& th : workspace_samples(30)) {
    const Vec2 expected(kb[0] * th[0], kb[1] * th[1]);
    REQUIRE((elastic.potential_force(th) - expected).cwiseAbs().maxCoeff() <=
            kRoundOffRelTol * kb.maxCoeff() * kPi);
    REQUIRE(elastic.potential_energy(th) ==
            Approx(0.5 * (kb[0] * th[0] * th[0] + kb[1] * th[1] * th[1])).epsilon(kRoundOffRelTol).margin(1e-300));
  }
}

TEST_CASE("acceleration solves M θ̈ = F − C θ̇ − K − D θ̇", "[model]") {
  RobotParams prm{};
  prm.damping_nms_per_rad = {0.02, 0.01};
  const RobotModel model(prm);
  std::mt19937 rng(kSeed + 2);
  std::uniform_real_distribution<double> uf(-1.0, 1.0);
  for (const Vec2& th : workspace_samples(60)) {
    const Vec2 thd = random_velocity(rng);
    const Vec2 f(uf(rng), uf(rng));
    const Vec2 acc = model.acceleration(th, thd, f);
    const Vec2 residual = model.inertia(th) * acc + model.coriolis(th, thd) * thd + model.potential_force(th) +
                          model.damping_force(thd) - f;
    const double scale = std::max({f.cwiseAbs().maxCoeff(), model.potential_force(th).cwiseAbs().maxCoeff(),
                                   (model.inertia(th) * acc).cwiseAbs().maxCoeff()});
    INFO("theta = " << th.transpose());
    REQUIRE(acc.allFinite());
    REQUIRE(residual.cwiseAbs().maxCoeff() <= 1e-12 * scale);
  }
}

TEST_CASE("the unforced undamped plant conserves energy (RK4, 1 s)", "[model]") {
  RobotParams prm{};
  prm.damping_nms_per_rad = {0.0, 0.0};
  const RobotModel model(prm);
  // The fast mode is ≈ 548 rad/s (docs/model.md): dt = 1e-5 s keeps ω·dt ≈ 0.005.
  constexpr double kDt = 1.0e-5;
  constexpr int kSteps = 100000;  // 1 s: ≈ 9 periods of the slow mode, ≈ 87 of the fast one
  PlantState x{Vec2(0.8, -0.6), Vec2(1.0, -2.0)};
  const double e0 = total_energy(model, x);
  REQUIRE(e0 > 0.0);
  double max_drift = 0.0;
  double max_excursion = 0.0;
  for (int k = 0; k < kSteps; ++k) {
    x = rk4_step(model, x, kDt);
    max_drift = std::max(max_drift, std::abs(total_energy(model, x) - e0));
    max_excursion = std::max(max_excursion, (x.theta - Vec2(0.8, -0.6)).cwiseAbs().maxCoeff());
  }
  INFO("E0 = " << e0 << " J, max |E − E0| = " << max_drift << " J");
  REQUIRE(max_drift <= kEnergyRelDriftTol * e0);
  REQUIRE(max_excursion > 0.1);  // the motion is non-trivial, not a resting state
}

TEST_CASE("with damping the energy decays at the rate −θ̇ᵀ D θ̇", "[model]") {
  RobotParams prm{};
  prm.damping_nms_per_rad = {0.01, 0.005};
  const RobotModel model(prm);
  constexpr double kDt = 1.0e-4;
  constexpr int kSteps = 5000;
  PlantState x{Vec2(0.8, -0.6), Vec2(1.0, -2.0)};
  double e = total_energy(model, x);
  double dissipated = 0.0;  // ∫ θ̇ᵀ D θ̇ dt by the trapezoidal rule
  const double e0 = e;
  for (int k = 0; k < kSteps; ++k) {
    const double p0 = x.theta_dot.dot(model.damping_force(x.theta_dot));
    const PlantState next = rk4_step(model, x, kDt);
    const double p1 = next.theta_dot.dot(model.damping_force(next.theta_dot));
    dissipated += 0.5 * kDt * (p0 + p1);
    const double e_next = total_energy(model, next);
    REQUIRE(e_next <= e + 1e-12 * e0);
    e = e_next;
    x = next;
  }
  // Trapezoidal quadrature error ∝ dt²: a looser tolerance than pure conservation.
  REQUIRE(e0 - e == Approx(dissipated).epsilon(1e-5));
}

TEST_CASE("θ → 0: every quantity is finite and continuous at zero", "[model]") {
  RobotParams prm{};
  prm.damping_nms_per_rad = {0.01, 0.01};
  const RobotModel model(prm);
  const Vec2 zero = Vec2::Zero();
  const Vec2 thd(0.7, -1.3);
  const Vec2 f(0.1, -0.05);

  const Mat2 m0 = model.inertia(zero);
  const Mat2 c0 = model.coriolis(zero, thd);
  const Vec2 k0 = model.potential_force(zero);
  const Vec2 a0 = model.acceleration(zero, thd, f);
  const auto dm0 = model.inertia_derivative(zero);
  REQUIRE(m0.allFinite());
  REQUIRE(c0.allFinite());
  REQUIRE(k0.allFinite());
  REQUIRE(a0.allFinite());
  REQUIRE(dm0[0].allFinite());
  REQUIRE(dm0[1].allFinite());

  const double m_scale = mat_scale(m0);
  const double c_scale = m_scale * thd.cwiseAbs().maxCoeff();
  const double k_scale = model.stiffness_nm_per_rad().maxCoeff();
  // θ̈ varies with θ at the rate ≈ stiffness / λ_min(M) (the fast mode's ω²).
  const double a_scale = k_scale / Eigen::SelfAdjointEigenSolver<Mat2>(m0).eigenvalues().minCoeff();

  for (const double eps : {1e-9, -1e-9, 1e-6, -1e-6}) {
    for (const Vec2& dir : {Vec2(1.0, 0.0), Vec2(0.0, 1.0), Vec2(1.0, 1.0), Vec2(1.0, -1.0)}) {
      const Vec2 th = eps * dir;
      const double bound = kContinuityLipschitz * std::abs(eps);
      INFO("theta = " << th.transpose());
      REQUIRE((model.inertia(th) - m0).cwiseAbs().maxCoeff() <= bound * m_scale);
      REQUIRE((model.coriolis(th, thd) - c0).cwiseAbs().maxCoeff() <= bound * c_scale);
      REQUIRE((model.potential_force(th) - k0).cwiseAbs().maxCoeff() <= bound * k_scale);
      REQUIRE((model.acceleration(th, thd, f) - a0).cwiseAbs().maxCoeff() <= bound * a_scale);
      REQUIRE(std::abs(model.potential_energy(th)) <= bound * k_scale);
      REQUIRE((model.tip_position(th) - model.tip_position(zero)).norm() <=
              bound * (prm.segment_length_m[0] + prm.segment_length_m[1]));
    }
  }

  // The straight robot: tip on the base axis, exactly.
  const Vec3 tip0 = model.tip_position(zero, Vec2(0.4, -1.1));
  REQUIRE(tip0.x() == 0.0);
  REQUIRE(tip0.y() == 0.0);
  REQUIRE(tip0.z() == prm.segment_length_m[0] + prm.segment_length_m[1]);
}

TEST_CASE("disk positions match the closed form and segment-2 disks are tips of shorter arcs",
          "[model]") {
  const RobotParams prm{};
  const RobotModel model(prm);
  const int n = prm.disks_per_segment;
  const double l1 = prm.segment_length_m[0];
  const double l2 = prm.segment_length_m[1];
  // θ values on both sides of the series switch and well inside each branch.
  for (const double th1 : {-3.0, -0.7, -0.49, -1e-3, 1e-5, 0.2, 0.51, 2.0, kPi}) {
    for (int j = 1; j <= n; ++j) {
      const double sigma = static_cast<double>(j) / n;
      const Vec2 ref = arc_point_closed_form(l1 * sigma, th1 * sigma);
      const Vec2 got = model.disk_position_m(0, j, Vec2(th1, 0.3));
      INFO("theta1 = " << th1 << ", disk " << j);
      REQUIRE((got - ref).norm() <= kRoundOffRelTol * l1 * 10.0);
    }
  }
  // Disk j of segment 2 is the tip (eqs. 1–3) of a robot with l2' = σ l2, θ2' = σ θ2.
  for (const Vec2& th : workspace_samples(40)) {
    for (int j = 1; j <= n; ++j) {
      const double sigma = static_cast<double>(j) / n;
      RobotParams shorter = prm;
      shorter.segment_length_m = {l1, sigma * l2};
      const Vec3 tip = RobotModel(shorter).tip_position(Vec2(th[0], sigma * th[1]));
      const Vec2 got = model.disk_position_m(1, j, th);
      INFO("theta = " << th.transpose() << ", disk " << j);
      REQUIRE(std::abs(got.x() - tip.x()) <= kRoundOffRelTol * (l1 + l2) * 10.0);
      REQUIRE(std::abs(got.y() - tip.z()) <= kRoundOffRelTol * (l1 + l2) * 10.0);
      REQUIRE(tip.y() == 0.0);
    }
  }
}

TEST_CASE("tip_position: planar agreement, rotation invariance and eq. 2", "[model]") {
  const RobotParams prm{};
  const RobotModel model(prm);
  const int n = prm.disks_per_segment;
  const double l = prm.segment_length_m[0] + prm.segment_length_m[1];
  const double tol = kRoundOffRelTol * l * 10.0;
  std::mt19937 rng(kSeed + 3);
  std::uniform_real_distribution<double> ud(-kPi, kPi);
  for (const Vec2& th : workspace_samples(100)) {
    INFO("theta = " << th.transpose());
    const Vec2 planar = model.disk_position_m(1, n, th);
    const Vec3 tip = model.tip_position(th);
    REQUIRE(std::abs(tip.x() - planar.x()) <= tol);
    REQUIRE(tip.y() == 0.0);
    REQUIRE(std::abs(tip.z() - planar.y()) <= tol);

    // δ1 = δ2 = δ rotates the whole robot about the base axis: the tip's
    // distance from the axis is |x_planar|, its height is z_planar, its azimuth δ.
    const double delta = ud(rng);
    const Vec3 rotated = model.tip_position(th, Vec2(delta, delta));
    REQUIRE(std::abs(std::hypot(rotated.x(), rotated.y()) - std::abs(planar.x())) <= tol);
    REQUIRE(std::abs(rotated.z() - planar.y()) <= tol);
    REQUIRE(std::abs(rotated.x() - std::cos(delta) * planar.x()) <= tol);
    REQUIRE(std::abs(rotated.y() - std::sin(delta) * planar.x()) <= tol);

    // δ2 alone turns segment 2 about segment 1's tip tangent: the chord from
    // segment 1's tip to the robot tip keeps its length |P_2^1|.
    const double delta1 = ud(rng);
    const Vec2 p1_planar = model.disk_position_m(0, n, th);
    const Vec3 p1(std::cos(delta1) * p1_planar.x(), std::sin(delta1) * p1_planar.x(), p1_planar.y());
    const double chord2 = (planar - p1_planar).norm();
    for (const double delta2 : {-2.0, 0.3, 1.7}) {
      const Vec3 t = model.tip_position(th, Vec2(delta1, delta2));
      REQUIRE(std::abs((t - p1).norm() - chord2) <= tol);
    }
  }
  // Continuity of the 3-D form through zero, from both sides.
  for (const double eps : {1e-9, -1e-9, 1e-6, -1e-6}) {
    const Vec3 t = model.tip_position(Vec2(eps, eps), Vec2(0.5, -0.5));
    REQUIRE((t - Vec3(0.0, 0.0, l)).norm() <= kContinuityLipschitz * std::abs(eps) * l);
  }
}

TEST_CASE("the model allocates no heap memory", "[model]") {
  if (!ptsurg::support::alloc_counting_available()) {
    WARN("allocation counting is disabled under AddressSanitizer");
    return;
  }
  RobotParams prm{};
  prm.damping_nms_per_rad = {0.01, 0.01};
  const RobotModel model(prm);
  const Vec2 th(0.4, -0.9), thd(0.3, 0.2), f(0.01, 0.0);
  double sink = 0.0;
  ptsurg::support::AllocScope scope;
  sink += model.inertia(th).sum();
  sink += model.coriolis(th, thd).sum();
  sink += model.potential_force(th).sum();
  sink += model.damping_force(thd).sum();
  sink += model.acceleration(th, thd, f).sum();
  sink += model.kinetic_energy(th, thd) + model.potential_energy(th);
  sink += model.tip_position(th, Vec2(0.1, 0.2)).sum();
  sink += model.inertia_derivative(th)[1].sum();
  sink += model.disk_position_m(1, 3, th).sum();
  const long allocations = scope.stop().total();
  REQUIRE(std::isfinite(sink));
  REQUIRE(allocations == 0);

  // Positive control: the counter does see a heap allocation.
  ptsurg::support::AllocScope control;
  std::vector<double> heap(64, 1.0);
  sink += heap.back();
  REQUIRE(control.stop().total() > 0);
}

TEST_CASE("physical scale of the default robot", "[model]") {
  const RobotParams prm{};
  const RobotModel model(prm);
  const Mat2 m0 = model.inertia(Vec2::Zero());
  REQUIRE(m0(0, 0) > 0.0);
  REQUIRE(m0(1, 1) > 0.0);
  REQUIRE(m0(0, 1) > 0.0);            // bending the base also swings segment 2
  REQUIRE(m0(0, 0) > m0(1, 1));       // joint 1 carries both segments
  // Upper bound: all 2N disks at the full length l from the base.
  const double l = prm.segment_length_m[0] + prm.segment_length_m[1];
  const int disks = 2 * prm.disks_per_segment;
  REQUIRE(m0(0, 0) < disks * (prm.disk_mass_kg * l * l + prm.disk_inertia_kgm2));
  // E I_b / l_i with the Table 1 values: 2.1e11 · 3.97e-12 / 0.15 = 5.558 N·m/rad.
  REQUIRE(model.stiffness_nm_per_rad()[0] == Approx(2.1e11 * 3.97e-12 / 0.15));
  // Natural frequencies of the elastic linearisation at θ = 0 are real and positive.
  const Mat2 k_elastic = model.stiffness_nm_per_rad().asDiagonal();
  const Eigen::GeneralizedSelfAdjointEigenSolver<Mat2> modes(k_elastic, m0);
  REQUIRE(modes.info() == Eigen::Success);
  REQUIRE(modes.eigenvalues().minCoeff() > 0.0);
}

TEST_CASE("validate() rejects each bad value and names the key", "[model][config]") {
  REQUIRE_NOTHROW(RobotParams{}.validate());
  REQUIRE_NOTHROW(RobotModel(RobotParams{}));

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::string key;
    std::function<void(RobotParams&)> corrupt;
  };
  const std::vector<Case> cases = {
      {"robot.segment_length_m", [](RobotParams& p) { p.segment_length_m[0] = 0.0; }},
      {"robot.segment_length_m", [](RobotParams& p) { p.segment_length_m[1] = -0.1; }},
      {"robot.segment_length_m", [nan](RobotParams& p) { p.segment_length_m[1] = nan; }},
      {"robot.segment_length_m", [inf](RobotParams& p) { p.segment_length_m[0] = inf; }},
      {"robot.disks_per_segment", [](RobotParams& p) { p.disks_per_segment = 0; }},
      {"robot.disks_per_segment", [](RobotParams& p) { p.disks_per_segment = 101; }},
      {"robot.disk_mass_kg", [](RobotParams& p) { p.disk_mass_kg = 0.0; }},
      {"robot.disk_mass_kg", [](RobotParams& p) { p.disk_mass_kg = -1.0; }},
      {"robot.disk_mass_kg", [nan](RobotParams& p) { p.disk_mass_kg = nan; }},
      {"robot.disk_inertia_kgm2", [](RobotParams& p) { p.disk_inertia_kgm2 = -1e-9; }},
      {"robot.disk_inertia_kgm2", [nan](RobotParams& p) { p.disk_inertia_kgm2 = nan; }},
      {"robot.youngs_modulus_pa", [](RobotParams& p) { p.youngs_modulus_pa = 0.0; }},
      {"robot.youngs_modulus_pa", [nan](RobotParams& p) { p.youngs_modulus_pa = nan; }},
      {"robot.area_moment_m4", [](RobotParams& p) { p.area_moment_m4 = 0.0; }},
      {"robot.area_moment_m4", [nan](RobotParams& p) { p.area_moment_m4 = nan; }},
      {"robot.gravity_mps2", [](RobotParams& p) { p.gravity_mps2 = -9.81; }},
      {"robot.gravity_mps2", [nan](RobotParams& p) { p.gravity_mps2 = nan; }},
      {"robot.gravity_direction", [](RobotParams& p) { p.gravity_direction = {0.0, 0.0}; }},
      {"robot.gravity_direction", [nan](RobotParams& p) { p.gravity_direction = {nan, 1.0}; }},
      {"robot.gravity_direction", [inf](RobotParams& p) { p.gravity_direction = {0.0, -inf}; }},
      {"robot.damping_nms_per_rad", [](RobotParams& p) { p.damping_nms_per_rad[0] = -0.1; }},
      {"robot.damping_nms_per_rad", [nan](RobotParams& p) { p.damping_nms_per_rad[1] = nan; }},
  };
  for (const Case& c : cases) {
    RobotParams p{};
    c.corrupt(p);
    INFO("expected key " << c.key);
    bool thrown = false;
    try {
      p.validate();
    } catch (const ConfigError& e) {
      thrown = true;
      REQUIRE(e.key() == c.key);
      REQUIRE(std::string(e.what()).find(c.key) != std::string::npos);
    }
    REQUIRE(thrown);
    REQUIRE_THROWS_AS(RobotModel(p), ConfigError);
  }

  // The prefix is the caller's: a nominal model under another section.
  RobotParams p{};
  p.disk_mass_kg = 0.0;
  try {
    p.validate("nominal.robot");
    FAIL("no ConfigError");
  } catch (const ConfigError& e) {
    REQUIRE(e.key() == "nominal.robot.disk_mass_kg");
  }
  // Boundary values that are allowed.
  RobotParams ok{};
  ok.disk_inertia_kgm2 = 0.0;
  ok.gravity_mps2 = 0.0;
  ok.disks_per_segment = 1;
  REQUIRE_NOTHROW(RobotModel(ok));
  ok.disks_per_segment = 100;
  REQUIRE_NOTHROW(RobotModel(ok));
}
