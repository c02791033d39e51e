// Two-segment planar PCC continuum robot: kinematics (eqs. 1–3) and
// Euler–Lagrange dynamics (eqs. 5–7). Derivation: docs/model.md.
//
// Disk j ∈ [1, N] of segment i sits at normalised arc length σ_j = j / N.
// With g(a) = (f1(a), f2(a)), f1(a) = (1 − cos a)/a, f2(a) = sin a / a and
// R(φ) = Rot_y(φ) restricted to the (x, z) plane, R(φ) = [[cos φ, sin φ], [−sin φ, cos φ]]:
//
//   segment 1:  p = l1 σ g(θ1 σ)
//   segment 2:  p = l1 g(θ1) + R(θ1) q,   q = l2 σ g(θ2 σ)
//
// J = ∂p/∂θ and H_kl = ∂²p/∂θ_k∂θ_l are analytic; g, g', g'' switch to their
// Taylor series for |a| < kSeriesThreshold so that θ → 0 is exact.
//
//   M    = Σ m JᵀJ + Σ I (∂φ/∂θ)(∂φ/∂θ)ᵀ
//   ∂M_ij/∂θ_k = Σ m (H_ki · J_j + J_i · H_kj)
//   C_ij = Σ_k ½ (∂M_ij/∂θ_k + ∂M_ik/∂θ_j − ∂M_jk/∂θ_i) θ̇_k
//   K    = −Σ m Jᵀ g_vec + diag(E I_b / l_i) θ

#include "core/model/robot_model.hpp"

#include <array>
#include <cassert>
#include <cmath>
#include <string>

namespace ptsurg::core::model {
namespace {

constexpr int kMaxDisksPerSegment = 100;

/// Below this |a| the closed forms of f1, f2 and their derivatives lose digits
/// to cancellation (f1'' ~ a/4 is computed from O(1/a) terms); the series with
/// kSeriesTerms terms is exact to round-off there (first omitted term < 1e-20).
constexpr double kSeriesThreshold = 0.5;
constexpr int kSeriesTerms = 10;

/// g(a) = (f1, f2) and its first two derivatives with respect to a.
struct ArcFunctions {
  Vec2 g;    ///< (f1(a), f2(a))
  Vec2 dg;   ///< (f1'(a), f2'(a))
  Vec2 ddg;  ///< (f1''(a), f2''(a))
};

ArcFunctions arc_functions(double a) {
  ArcFunctions out{};
  if (std::abs(a) < kSeriesThreshold) {
    // With c_n = (−1)^n / (2n)! and d_n = (−1)^n / (2n+1)!:
    //   f1 = −Σ_{n≥1} c_n a^{2n−1},   f2 = Σ_{n≥0} d_n a^{2n},
    // differentiated termwise. Powers come from a table, never by division.
    std::array<double, 2 * kSeriesTerms + 1> pw{};
    pw[0] = 1.0;
    for (std::size_t m = 1; m < pw.size(); ++m) pw[m] = pw[m - 1] * a;
    // c_n and d_n, computed once (no division in the hot path).
    struct Coefficients {
      std::array<double, kSeriesTerms> c{}, d{};
    };
    static constexpr Coefficients kCoef = [] {
      Coefficients k{};
      double c = 1.0;
      for (int n = 0; n < kSeriesTerms; ++n) {
        const double two_n = 2.0 * n;
        k.c[static_cast<std::size_t>(n)] = c;
        k.d[static_cast<std::size_t>(n)] = c / (two_n + 1.0);
        c = -c / ((two_n + 1.0) * (two_n + 2.0));
      }
      return k;
    }();
    double f1 = 0.0, df1 = 0.0, ddf1 = 0.0;
    double f2 = 0.0, df2 = 0.0, ddf2 = 0.0;
    for (int n = 0; n < kSeriesTerms; ++n) {
      const double two_n = 2.0 * n;
      const double c = kCoef.c[static_cast<std::size_t>(n)];
      const double d = kCoef.d[static_cast<std::size_t>(n)];
      const std::size_t e = static_cast<std::size_t>(2 * n);
      f2 += d * pw[e];
      if (n >= 1) {
        df2 += d * two_n * pw[e - 1];
        ddf2 += d * two_n * (two_n - 1.0) * pw[e - 2];
        f1 -= c * pw[e - 1];
        df1 -= c * (two_n - 1.0) * pw[e - 2];
        if (n >= 2) ddf1 -= c * (two_n - 1.0) * (two_n - 2.0) * pw[e - 3];
      }
    }
    out.g = {f1, f2};
    out.dg = {df1, df2};
    out.ddg = {ddf1, ddf2};
    return out;
  }
  const double s = std::sin(a);
  const double co = std::cos(a);
  const double half = std::sin(0.5 * a);
  const double one_minus_cos = 2.0 * half * half;
  const double inv = 1.0 / a;
  const double inv2 = inv * inv;
  const double inv3 = inv2 * inv;
  out.g = {one_minus_cos * inv, s * inv};
  out.dg = {s * inv - one_minus_cos * inv2, co * inv - s * inv2};
  out.ddg = {co * inv - 2.0 * s * inv2 + 2.0 * one_minus_cos * inv3,
             -s * inv - 2.0 * co * inv2 + 2.0 * s * inv3};
  return out;
}

/// Planar Rot_y(φ) acting on (x, z), and its derivative with respect to φ.
Mat2 rot_xz(double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  Mat2 r;
  r << c, s, -s, c;
  return r;
}
Mat2 rot_xz_derivative(double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  Mat2 r;
  r << -s, c, -c, -s;
  return r;
}

/// Position, Jacobian and Hessian of one disk.
struct DiskKinematics {
  Vec2 p;                  ///< (x, z), m
  Mat2 jac;                ///< column k = ∂p/∂θ_k
  std::array<Mat2, 2> hess;  ///< hess[k].col(l) = ∂²p/∂θ_k∂θ_l
};

/// Quantities of segment 1's tip frame shared by all segment-2 disks.
struct Segment2Base {
  ArcFunctions tip1;  ///< arc functions at a = θ1
  Mat2 rot;           ///< R(θ1)
  Mat2 drot;          ///< R'(θ1)
};

Segment2Base segment2_base(const Vec2& theta) {
  return {arc_functions(theta[0]), rot_xz(theta[0]), rot_xz_derivative(theta[0])};
}

template <bool kWithHessian>
DiskKinematics disk_kinematics(const RobotParams& prm, const Segment2Base& base, int segment,
                               double sigma, const Vec2& theta) {
  DiskKinematics k{};
  const double l1 = prm.segment_length_m[0];
  if (segment == 0) {
    const ArcFunctions f = arc_functions(theta[0] * sigma);
    k.p = l1 * sigma * f.g;
    k.jac.col(0) = l1 * sigma * sigma * f.dg;
    k.jac.col(1).setZero();
    if constexpr (kWithHessian) {
      k.hess[0].setZero();
      k.hess[1].setZero();
      k.hess[0].col(0) = l1 * sigma * sigma * sigma * f.ddg;
    }
    return k;
  }
  const double l2 = prm.segment_length_m[1];
  const ArcFunctions f = arc_functions(theta[1] * sigma);
  const Vec2 q = l2 * sigma * f.g;
  const Vec2 dq = l2 * sigma * sigma * f.dg;
  k.p = l1 * base.tip1.g + base.rot * q;
  k.jac.col(0) = l1 * base.tip1.dg + base.drot * q;
  k.jac.col(1) = base.rot * dq;
  if constexpr (kWithHessian) {
    const Vec2 ddq = l2 * sigma * sigma * sigma * f.ddg;
    const Vec2 h01 = base.drot * dq;
    k.hess[0].col(0) = l1 * base.tip1.ddg - base.rot * q;  // R'' = −R
    k.hess[0].col(1) = h01;
    k.hess[1].col(0) = h01;
    k.hess[1].col(1) = base.rot * ddq;
  }
  return k;
}

/// Calls fn(const DiskKinematics&) for every disk of both segments.
template <bool kWithHessian, class Fn>
void for_each_disk(const RobotParams& prm, const Vec2& theta, Fn&& fn) {
  const Segment2Base base = segment2_base(theta);
  const int n = prm.disks_per_segment;
  for (int segment = 0; segment < 2; ++segment) {
    for (int j = 1; j <= n; ++j) {
      const double sigma = static_cast<double>(j) / static_cast<double>(n);
      fn(disk_kinematics<kWithHessian>(prm, base, segment, sigma, theta));
    }
  }
}

/// Σ m JᵀJ (translational part of M).
Mat2 translational_inertia(const RobotParams& prm, const Vec2& theta) {
  Mat2 m = Mat2::Zero();
  for_each_disk<false>(prm, theta, [&](const DiskKinematics& k) { m.noalias() += k.jac.transpose() * k.jac; });
  return prm.disk_mass_kg * m;
}

std::array<Mat2, 2> inertia_derivative_impl(const RobotParams& prm, const Vec2& theta) {
  std::array<Mat2, 2> dm{Mat2::Zero(), Mat2::Zero()};
  for_each_disk<true>(prm, theta, [&](const DiskKinematics& k) {
    for (int d = 0; d < 2; ++d) {
      const Mat2 hj = k.hess[d].transpose() * k.jac;  // (i, j) = H_di · J_j
      dm[d] += hj + hj.transpose();
    }
  });
  dm[0] *= prm.disk_mass_kg;
  dm[1] *= prm.disk_mass_kg;
  return dm;
}

/// Christoffel form of C from ∂M/∂θ.
Mat2 christoffel(const std::array<Mat2, 2>& dm, const Vec2& theta_dot) {
  Mat2 c = Mat2::Zero();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        c(i, j) += 0.5 * (dm[k](i, j) + dm[j](i, k) - dm[i](j, k)) * theta_dot[k];
  return c;
}

/// One segment's P_i^{i-1} (eq. 1) and R_i^{i-1} (eq. 2), series-safe.
void segment_transform(double length, double theta, double delta, Vec3& p, Eigen::Matrix3d& r) {
  const ArcFunctions f = arc_functions(theta);
  const double cd = std::cos(delta), sd = std::sin(delta);
  const double ct = std::cos(theta), st = std::sin(theta);
  p << length * f.g[0] * cd, length * f.g[0] * sd, length * f.g[1];
  r << cd * cd * ct + sd * sd, cd * sd * (ct - 1.0), cd * st,
       cd * sd * (ct - 1.0), sd * sd * ct + cd * cd, sd * st,
       -cd * st, -sd * st, ct;
}

void check_array_positive(const std::string& key, const std::array<double, 2>& v) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string idx = "[" + std::to_string(i) + "]";
    if (!std::isfinite(v[i])) throw ConfigError(key, "element " + idx + " must be a finite number");
    if (!(v[i] > 0.0))
      throw ConfigError(key, "element " + idx + " must be > 0 (got " + std::to_string(v[i]) + ")");
  }
}

void check_array_non_negative(const std::string& key, const std::array<double, 2>& v) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string idx = "[" + std::to_string(i) + "]";
    if (!std::isfinite(v[i])) throw ConfigError(key, "element " + idx + " must be a finite number");
    if (!(v[i] >= 0.0))
      throw ConfigError(key, "element " + idx + " must be >= 0 (got " + std::to_string(v[i]) + ")");
  }
}

}  // namespace

void RobotParams::validate(const std::string& prefix) const {
  const std::string p = prefix.empty() ? std::string{} : prefix + ".";
  check_array_positive(p + "segment_length_m", segment_length_m);
  if (disks_per_segment < 1 || disks_per_segment > kMaxDisksPerSegment)
    throw ConfigError(p + "disks_per_segment",
                      "must be in [1, " + std::to_string(kMaxDisksPerSegment) + "] (got " +
                          std::to_string(disks_per_segment) + ")");
  check::positive(p + "disk_mass_kg", disk_mass_kg);
  check::non_negative(p + "disk_inertia_kgm2", disk_inertia_kgm2);
  check::positive(p + "youngs_modulus_pa", youngs_modulus_pa);
  check::positive(p + "area_moment_m4", area_moment_m4);
  check::non_negative(p + "gravity_mps2", gravity_mps2);
  const std::string gkey = p + "gravity_direction";
  if (!std::isfinite(gravity_direction[0]) || !std::isfinite(gravity_direction[1]))
    throw ConfigError(gkey, "must contain only finite numbers");
  if (!(std::hypot(gravity_direction[0], gravity_direction[1]) > 0.0))
    throw ConfigError(gkey, "must be a non-zero (x, z) vector (got [0, 0])");
  check_array_non_negative(p + "damping_nms_per_rad", damping_nms_per_rad);
}

RobotModel::RobotModel(const RobotParams& params) : params_(params) {
  params_.validate();
  const double ei = params_.youngs_modulus_pa * params_.area_moment_m4;
  stiffness_nm_per_rad_ = {ei / params_.segment_length_m[0], ei / params_.segment_length_m[1]};
  gravity_dir_ = Vec2(params_.gravity_direction[0], params_.gravity_direction[1]).normalized();
  gravity_mps2_ = params_.gravity_mps2 * gravity_dir_;

  // Disk orientation φ = θ1 σ (segment 1) or θ1 + θ2 σ (segment 2):
  // ½ I φ̇² contributes I (∂φ/∂θ)(∂φ/∂θ)ᵀ, independent of θ.
  Mat2 rot = Mat2::Zero();
  const int n = params_.disks_per_segment;
  for (int j = 1; j <= n; ++j) {
    const double sigma = static_cast<double>(j) / static_cast<double>(n);
    const Vec2 dphi1(sigma, 0.0);
    const Vec2 dphi2(1.0, sigma);
    rot += dphi1 * dphi1.transpose() + dphi2 * dphi2.transpose();
  }
  rotational_inertia_kgm2_ = params_.disk_inertia_kgm2 * rot;

  double u0 = 0.0;
  for_each_disk<false>(params_, Vec2::Zero(), [&](const DiskKinematics& k) { u0 -= gravity_mps2_.dot(k.p); });
  gravity_potential_zero_j_ = params_.disk_mass_kg * u0;
}

Mat2 RobotModel::inertia(const Vec2& theta_rad) const {
  return translational_inertia(params_, theta_rad) + rotational_inertia_kgm2_;
}

std::array<Mat2, 2> RobotModel::inertia_derivative(const Vec2& theta_rad) const {
  return inertia_derivative_impl(params_, theta_rad);
}

Mat2 RobotModel::coriolis(const Vec2& theta_rad, const Vec2& theta_dot_rad_s) const {
  return christoffel(inertia_derivative_impl(params_, theta_rad), theta_dot_rad_s);
}

Vec2 RobotModel::potential_force(const Vec2& theta_rad) const {
  Vec2 gravity = Vec2::Zero();
  for_each_disk<false>(params_, theta_rad,
                       [&](const DiskKinematics& k) { gravity.noalias() -= k.jac.transpose() * gravity_mps2_; });
  return params_.disk_mass_kg * gravity +
         Vec2(stiffness_nm_per_rad_[0] * theta_rad[0], stiffness_nm_per_rad_[1] * theta_rad[1]);
}

Vec2 RobotModel::damping_force(const Vec2& theta_dot_rad_s) const {
  return {params_.damping_nms_per_rad[0] * theta_dot_rad_s[0],
          params_.damping_nms_per_rad[1] * theta_dot_rad_s[1]};
}

Vec2 RobotModel::acceleration(const Vec2& theta_rad, const Vec2& theta_dot_rad_s, const Vec2& force) const {
  // One pass over the disks for M, ∂M/∂θ and the gravity force.
  Mat2 m = Mat2::Zero();
  std::array<Mat2, 2> dm{Mat2::Zero(), Mat2::Zero()};
  Vec2 gravity = Vec2::Zero();
  for_each_disk<true>(params_, theta_rad, [&](const DiskKinematics& k) {
    m.noalias() += k.jac.transpose() * k.jac;
    for (int d = 0; d < 2; ++d) {
      const Mat2 hj = k.hess[d].transpose() * k.jac;
      dm[d] += hj + hj.transpose();
    }
    gravity.noalias() -= k.jac.transpose() * gravity_mps2_;
  });
  const double mass = params_.disk_mass_kg;
  m = mass * m + rotational_inertia_kgm2_;
  dm[0] *= mass;
  dm[1] *= mass;
  const Vec2 k_force = mass * gravity + Vec2(stiffness_nm_per_rad_[0] * theta_rad[0],
                                             stiffness_nm_per_rad_[1] * theta_rad[1]);
  const Vec2 rhs = force - christoffel(dm, theta_dot_rad_s) * theta_dot_rad_s - k_force -
                   damping_force(theta_dot_rad_s);
  return m.ldlt().solve(rhs);
}

double RobotModel::kinetic_energy(const Vec2& theta_rad, const Vec2& theta_dot_rad_s) const {
  return 0.5 * theta_dot_rad_s.dot(inertia(theta_rad) * theta_dot_rad_s);
}

double RobotModel::potential_energy(const Vec2& theta_rad) const {
  double gravity = 0.0;
  for_each_disk<false>(params_, theta_rad, [&](const DiskKinematics& k) { gravity -= gravity_mps2_.dot(k.p); });
  const double elastic = 0.5 * (stiffness_nm_per_rad_[0] * theta_rad[0] * theta_rad[0] +
                                stiffness_nm_per_rad_[1] * theta_rad[1] * theta_rad[1]);
  return params_.disk_mass_kg * gravity - gravity_potential_zero_j_ + elastic;
}

Vec3 RobotModel::tip_position(const Vec2& theta_rad, const Vec2& delta_rad) const {
  Vec3 p1, p2;
  Eigen::Matrix3d r1, r2;
  segment_transform(params_.segment_length_m[0], theta_rad[0], delta_rad[0], p1, r1);
  segment_transform(params_.segment_length_m[1], theta_rad[1], delta_rad[1], p2, r2);
  return p1 + r1 * p2;  // (3)
}

Vec2 RobotModel::disk_position_m(int segment, int disk, const Vec2& theta_rad) const {
  assert(segment == 0 || segment == 1);
  assert(disk >= 1 && disk <= params_.disks_per_segment);
  const double sigma = static_cast<double>(disk) / static_cast<double>(params_.disks_per_segment);
  return disk_kinematics<false>(params_, segment2_base(theta_rad), segment, sigma, theta_rad).p;
}

}  // namespace ptsurg::core::model
