#include "core/sim/trace.hpp"

#include <stdexcept>
#include <utility>

namespace ptsurg::core::sim {

std::size_t Trace::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return i;
  throw std::out_of_range("trace has no column '" + name + "'");
}

std::vector<double> Trace::series(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> s(rows());
  for (std::size_t r = 0; r < s.size(); ++r) s[r] = at(r, c);
  return s;
}

namespace {

using Getter = double (*)(const TraceSample&);

/// Every trace column and how it is computed from the step's samples.
const std::pair<const char*, Getter> kColumns[] = {
    {"t_s", [](const TraceSample& s) { return s.t_s; }},
    {"r_1", [](const TraceSample& s) { return (s.r_rad)(0); }},
    {"r_2", [](const TraceSample& s) { return (s.r_rad)(1); }},
    {"theta_1", [](const TraceSample& s) { return (s.theta_rad)(0); }},
    {"theta_2", [](const TraceSample& s) { return (s.theta_rad)(1); }},
    {"theta_dot_1", [](const TraceSample& s) { return (s.theta_dot_rad_s)(0); }},
    {"theta_dot_2", [](const TraceSample& s) { return (s.theta_dot_rad_s)(1); }},
    {"y_1", [](const TraceSample& s) { return (s.y_rad)(0); }},
    {"y_2", [](const TraceSample& s) { return (s.y_rad)(1); }},
    {"theta_hat_1", [](const TraceSample& s) { return s.observer_active ? s.xi_hat(0) : s.theta_hat_rad(0); }},
    {"theta_hat_2", [](const TraceSample& s) { return s.observer_active ? s.xi_hat(1) : s.theta_hat_rad(1); }},
    {"theta_dot_hat_1", [](const TraceSample& s) { return s.observer_active ? s.xi_hat(2) : s.theta_dot_hat_rad_s(0); }},
    {"theta_dot_hat_2", [](const TraceSample& s) { return s.observer_active ? s.xi_hat(3) : s.theta_dot_hat_rad_s(1); }},
    {"fs_hat_1", [](const TraceSample& s) { return s.observer_active ? s.fs_hat_rad(0) : 0.0; }},
    {"fs_hat_2", [](const TraceSample& s) { return s.observer_active ? s.fs_hat_rad(1) : 0.0; }},
    {"fs_true_1", [](const TraceSample& s) { return s.y_rad(0) - s.theta_rad(0); }},
    {"fs_true_2", [](const TraceSample& s) { return s.y_rad(1) - s.theta_rad(1); }},
    {"f_s_1", [](const TraceSample& s) { return (s.f_s_rad)(0); }},
    {"f_s_2", [](const TraceSample& s) { return (s.f_s_rad)(1); }},
    {"f_a_1", [](const TraceSample& s) { return (s.f_a_nm)(0); }},
    {"f_a_2", [](const TraceSample& s) { return (s.f_a_nm)(1); }},
    {"fa_hat_1", [](const TraceSample& s) { return s.observer_active ? s.fa_hat_nm(0) : 0.0; }},
    {"fa_hat_2", [](const TraceSample& s) { return s.observer_active ? s.fa_hat_nm(1) : 0.0; }},
    {"tau_1", [](const TraceSample& s) { return (s.tau_s)(0); }},
    {"tau_2", [](const TraceSample& s) { return (s.tau_s)(1); }},
    {"h_1", [](const TraceSample& s) { return (s.h_s)(0); }},
    {"h_2", [](const TraceSample& s) { return (s.h_s)(1); }},
    {"u_1", [](const TraceSample& s) { return (s.u_nm)(0); }},
    {"u_2", [](const TraceSample& s) { return (s.u_nm)(1); }},
    {"u_s_1", [](const TraceSample& s) { return (s.u_s_nm)(0); }},
    {"u_s_2", [](const TraceSample& s) { return (s.u_s_nm)(1); }},
    {"force_1", [](const TraceSample& s) { return (s.force_nm)(0); }},
    {"force_2", [](const TraceSample& s) { return (s.force_nm)(1); }},
    {"e_1", [](const TraceSample& s) { return s.theta_rad(0) - s.r_rad(0); }},
    {"e_2", [](const TraceSample& s) { return s.theta_rad(1) - s.r_rad(1); }},
    {"e_y_norm", [](const TraceSample& s) { return s.observer_active ? s.e_y_rad.norm() : 0.0; }},
    {"rho_o", [](const TraceSample& s) { return s.observer_active ? s.rho_o : 0.0; }},
    {"rho_c", [](const TraceSample& s) { return s.rho; }},
    {"delta_1", [](const TraceSample& s) { return (s.delta)(0); }},
    {"delta_2", [](const TraceSample& s) { return (s.delta)(1); }},
    {"tip_x", [](const TraceSample& s) { return s.tip_m(0); }},
    {"tip_z", [](const TraceSample& s) { return s.tip_m(2); }},
    {"plant_mode", [](const TraceSample& s) { return static_cast<double>(s.plant_mode); }},
    {"command_held", [](const TraceSample& s) { return s.command_held ? 1.0 : 0.0; }},
    {"dnn_out_norm", [](const TraceSample& s) { return s.dnn_output_norm; }},
    {"dnn_weight_norm", [](const TraceSample& s) { return s.dnn_weight_norm; }},
};

}  // namespace

TraceRowBuilder::TraceRowBuilder(const std::vector<std::string>& columns) {
  getters_.reserve(columns.size());
  for (const std::string& name : columns) {
    Getter g = nullptr;
    for (const auto& [n, get] : kColumns)
      if (name == n) g = get;
    if (g == nullptr) throw std::invalid_argument("no rule for trace column '" + name + "'");
    getters_.push_back(g);
  }
}

void TraceRowBuilder::fill(const TraceSample& s, std::span<double> row) const {
  for (std::size_t i = 0; i < getters_.size(); ++i) row[i] = getters_[i](s);
}

}  // namespace ptsurg::core::sim
