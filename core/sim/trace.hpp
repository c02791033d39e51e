#pragma once
// The per-step record of a run: one row per control step, named columns in SI
// units and radians. Storage is reserved for the whole run before it starts.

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

}  // namespace ptsurg::core::sim
