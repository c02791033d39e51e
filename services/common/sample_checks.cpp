#include "services/common/sample_checks.hpp"

#include <fmt/format.h>

#include <cmath>

namespace ptsurg::services {

namespace {

template <std::size_t N>
std::string finite(const char* field, const std::array<double, N>& a) {
  for (std::size_t i = 0; i < N; ++i)
    if (!std::isfinite(a[i])) return fmt::format("{}[{}] is not finite", field, i);
  return {};
}

template <std::size_t N>
std::string angles(const char* field, const std::array<double, N>& a) {
  if (auto r = finite(field, a); !r.empty()) return r;
  for (std::size_t i = 0; i < N; ++i)
    if (std::abs(a[i]) > kMaxAngleRad)
      return fmt::format("{}[{}] = {} rad is outside [-4 pi, 4 pi]", field, i, a[i]);
  return {};
}

}  // namespace

std::string check_stamp(const idl::StepStamp& s, double dt_s) {
  if (!std::isfinite(s.t_s()) || s.t_s() < 0.0) return fmt::format("source time {} s is not a time", s.t_s());
  const double expected = static_cast<double>(s.k()) * dt_s;
  if (std::abs(s.t_s() - expected) > 1e-6 * dt_s)
    return fmt::format("source time {} s does not belong to step {} (k dt = {} s)", s.t_s(), s.k(), expected);
  return {};
}

std::string check_measurement(const idl::JointMeasurement& m, double dt_s) {
  if (auto r = check_stamp(m.stamp(), dt_s); !r.empty()) return r;
  if (auto r = finite("u_applied_nm", m.u_applied_nm()); !r.empty()) return r;
  if (auto r = finite("u_s_nm", m.u_s_nm()); !r.empty()) return r;
  return angles("y_rad", m.y_rad());
}

std::string check_estimate(const idl::StateEstimate& e, double dt_s) {
  if (auto r = check_stamp(e.stamp(), dt_s); !r.empty()) return r;
  if (auto r = angles("y_rad", e.y_rad()); !r.empty()) return r;
  for (const auto& [name, ok] : {std::pair{"xi_hat", all_finite(e.xi_hat())}, std::pair{"fs_hat_rad", all_finite(e.fs_hat_rad())},
                                 std::pair{"fa_hat_nm", all_finite(e.fa_hat_nm())}, std::pair{"e_y_rad", all_finite(e.e_y_rad())},
                                 std::pair{"bounds", all_finite(e.bounds())}})
    if (!ok) return fmt::format("{} is not finite", name);
  if (!std::isfinite(e.rho_o()) || e.rho_o() < 0.0) return fmt::format("rho_o = {} is not >= 0", e.rho_o());
  return {};
}

std::string check_command(const idl::ActuatorCommand& c, double dt_s, const core::Vec2& u_max_nm) {
  if (auto r = check_stamp(c.stamp(), dt_s); !r.empty()) return r;
  for (const auto& [name, ok] :
       {std::pair{"u_nm", all_finite(c.u_nm())}, std::pair{"u_s_nm", all_finite(c.u_s_nm())},
        std::pair{"delta", all_finite(c.delta())}, std::pair{"r_rad", all_finite(c.r_rad())},
        std::pair{"theta_hat_rad", all_finite(c.theta_hat_rad())},
        std::pair{"theta_dot_hat_rad_s", all_finite(c.theta_dot_hat_rad_s())}})
    if (!ok) return fmt::format("{} is not finite", name);
  if (!std::isfinite(c.rho())) return "rho is not finite";
  if (!std::isfinite(c.dnn_output_norm()) || !std::isfinite(c.dnn_weight_norm()))
    return "dnn_output_norm or dnn_weight_norm is not finite";
  for (int i = 0; i < 2; ++i) {
    const auto j = static_cast<std::size_t>(i);
    if (std::abs(c.u_nm()[j]) > kMaxCommandFactor * u_max_nm(i))
      return fmt::format("u_nm[{}] = {} is beyond {:g} x u_max", i, c.u_nm()[j], kMaxCommandFactor);
    if (std::abs(c.u_s_nm()[j]) > u_max_nm(i) * (1.0 + 1e-12))
      return fmt::format("u_s_nm[{}] = {} exceeds the saturation level {}", i, c.u_s_nm()[j], u_max_nm(i));
  }
  return {};
}

std::string check_reference(const idl::ReferenceCommand& r, double dt_s) {
  if (auto e = check_stamp(r.stamp(), dt_s); !e.empty()) return e;
  if (auto e = angles("r_rad", r.r_rad()); !e.empty()) return e;
  if (std::abs(r.r_rad()[0]) > M_PI || std::abs(r.r_rad()[1]) > M_PI) return "r_rad outside [-pi, pi]";
  if (!all_finite(r.r_dot_rad_s()) || !all_finite(r.r_ddot_rad_s2())) return "a reference derivative is not finite";
  return {};
}

}  // namespace ptsurg::services
