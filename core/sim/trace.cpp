#include "core/sim/trace.hpp"

#include <stdexcept>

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

}  // namespace ptsurg::core::sim
