#pragma once
// The per-step record of a run: one row per control step, named columns in SI
// units and radians. Storage is reserved for the whole run before it starts.

#include "core/common.hpp"

#include <span>
#include <string>
#include <vector>

namespace ptsurg::core::sim {

class Trace {
 public:
  explicit Trace(std::vector<std::string> columns) : columns_(std::move(columns)) {}
  void reserve_rows(std::size_t rows) { data_.reserve(rows * columns_.size()); }

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return columns_.empty() ? 0 : data_.size() / columns_.size(); }
  std::size_t cols() const { return columns_.size(); }
  double at(std::size_t row, std::size_t col) const { return data_[row * columns_.size() + col]; }
  /// Index of a named column; throws std::out_of_range if absent.
  std::size_t column(const std::string& name) const;
  std::vector<double> series(const std::string& name) const;

  /// Append one row; `values` must have cols() entries.
  template <class It>
  void append(It first, It last) { data_.insert(data_.end(), first, last); }

 private:
  std::vector<std::string> columns_;
  std::vector<double> data_;
};

/// One step's samples as the loop's topics carry them (idl/*.idl, same names and
/// units): what a trace row is computed from, in `ptsurg sim` and in the recorder
/// of `ptsurg run` alike.
struct TraceSample {
  double t_s = 0.0;  ///< t_k = k·dt
  // JointMeasurement k
  Vec2 y_rad = Vec2::Zero();
  int plant_mode = 0;  ///< core::loop::PlantMode / idl::PlantMode
  // StateEstimate k
  bool observer_active = false;
  Vec4 xi_hat = Vec4::Zero();
  Vec2 fs_hat_rad = Vec2::Zero(), fa_hat_nm = Vec2::Zero(), e_y_rad = Vec2::Zero();
  double rho_o = 0.0;
  // ActuatorCommand k
  Vec2 r_rad = Vec2::Zero(), u_nm = Vec2::Zero(), u_s_nm = Vec2::Zero();
  Vec2 theta_hat_rad = Vec2::Zero(), theta_dot_hat_rad_s = Vec2::Zero(), delta = Vec2::Zero();
  double rho = 0.0;
  double dnn_output_norm = 0.0, dnn_weight_norm = 0.0;
  // GroundTruth k
  Vec2 theta_rad = Vec2::Zero(), theta_dot_rad_s = Vec2::Zero();
  Vec2 f_s_rad = Vec2::Zero(), f_a_nm = Vec2::Zero(), tau_s = Vec2::Zero(), h_s = Vec2::Zero();
  Vec2 force_nm = Vec2::Zero();
  Vec3 tip_m = Vec3::Zero();
  bool command_held = false;
};

/// Builds trace rows for the given columns, each looked up by name once (an unknown
/// column throws std::invalid_argument naming it). The one rule of every column:
/// without an observer theta_hat is the controller's estimate and fs_hat, fa_hat,
/// e_y_norm, rho_o are 0; fs_true = y − θ; e = θ − r.
class TraceRowBuilder {
 public:
  explicit TraceRowBuilder(const std::vector<std::string>& columns);
  /// row has one entry per column.
  void fill(const TraceSample& s, std::span<double> row) const;

 private:
  using Getter = double (*)(const TraceSample&);
  std::vector<Getter> getters_;
};

}  // namespace ptsurg::core::sim
