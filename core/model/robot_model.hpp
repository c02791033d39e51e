#pragma once
// Two-segment planar continuum robot under the piecewise-constant-curvature
// (PCC) assumption with δ1 = δ2 = 0: kinematics (eqs. 1–3) and Euler–Lagrange
// dynamics (eqs. 5–7)
//
//   M(θ) θ̈ + C(θ, θ̇) θ̇ + K(θ) + D θ̇ = F                              (5)/(6)
//
// Disks are point masses on the PCC arc (plus their rotational inertia about
// the bending axis), gravity acts in the bending plane, the backbone stores
// elastic energy ½ (E I_b / l_i) θ_i². Derivation and assumptions: docs/model.md.
// Every expression is exact at θ → 0 (series branches, no 0/0).
//
// Inputs:  theta_rad (dim 2), theta_dot_rad_s (dim 2), force (generalised, N·m, dim 2)
// Outputs: M (2×2, kg·m²), C (2×2), K (2, N·m), θ̈ (2, rad/s²), energies (J), tip (m)

#include "core/common.hpp"

#include <array>

namespace ptsurg::core::model {

struct RobotParams {
  std::array<double, 2> segment_length_m{0.15, 0.15};
  int disks_per_segment = 5;
  double disk_mass_kg = 0.01;
  double disk_inertia_kgm2 = 3.06e-7;  ///< rotational inertia of one disk about the bending axis
  double youngs_modulus_pa = 2.1e11;
  double area_moment_m4 = 3.97e-12;    ///< backbone second moment of area I_b
  double gravity_mps2 = 9.81;
  /// Gravity direction in the bending plane, in the base frame (x, z); z is the
  /// backbone axis at the base. Normalised at construction.
  std::array<double, 2> gravity_direction{-1.0, 0.0};
  std::array<double, 2> damping_nms_per_rad{0.0, 0.0};  ///< viscous D = diag(d1, d2)

  /// Throws ConfigError naming `prefix` + key on any out-of-range value.
  void validate(const std::string& prefix = "robot") const;
};

class RobotModel {
 public:
  explicit RobotModel(const RobotParams& params);  // validates

  const RobotParams& params() const { return params_; }

  Mat2 inertia(const Vec2& theta_rad) const;                                   ///< M(θ)
  Mat2 coriolis(const Vec2& theta_rad, const Vec2& theta_dot_rad_s) const;     ///< C(θ, θ̇), Christoffel form
  Vec2 potential_force(const Vec2& theta_rad) const;                           ///< K(θ) = ∂U/∂θ
  Vec2 damping_force(const Vec2& theta_dot_rad_s) const;                       ///< D θ̇
  /// θ̈ = M⁻¹ (F − C θ̇ − K − D θ̇)
  Vec2 acceleration(const Vec2& theta_rad, const Vec2& theta_dot_rad_s, const Vec2& force) const;

  double kinetic_energy(const Vec2& theta_rad, const Vec2& theta_dot_rad_s) const;
  double potential_energy(const Vec2& theta_rad) const;  ///< gravity + elastic, zero at θ = 0

  /// Tip position in the base frame for bending angles θ and plane angles δ (eqs. 1–3), m.
  Vec3 tip_position(const Vec2& theta_rad, const Vec2& delta_rad = Vec2::Zero()) const;

  /// ∂M/∂θ_k for k = 0, 1 (analytic; kg·m²/rad). C is built from these.
  std::array<Mat2, 2> inertia_derivative(const Vec2& theta_rad) const;

  /// Planar position (x, z) in the base frame of disk `disk` ∈ [1, N] of
  /// segment `segment` ∈ {0, 1}, at arc length disk·l_i/N of that segment, m.
  /// Disk N of segment 1 (the distal one) is the tip. Indices are checked by assertion only.
  Vec2 disk_position_m(int segment, int disk, const Vec2& theta_rad) const;

  /// Elastic stiffness E·I_b / l_i of each joint, N·m/rad.
  Vec2 stiffness_nm_per_rad() const { return {stiffness_nm_per_rad_[0], stiffness_nm_per_rad_[1]}; }

 private:
  RobotParams params_;
  // implementation-defined precomputed constants (disk arc positions, stiffness, ...)
  std::array<double, 2> stiffness_nm_per_rad_{};
  Eigen::Vector2d gravity_dir_{};
  Eigen::Vector2d gravity_mps2_{};      ///< gravity vector g·ĝ in the base (x, z) frame
  Mat2 rotational_inertia_kgm2_{};      ///< constant disk-rotation part of M
  double gravity_potential_zero_j_ = 0.0;  ///< −Σ m g·p_j at θ = 0, subtracted from U
};

}  // namespace ptsurg::core::model
