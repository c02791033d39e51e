#pragma once
// Shared fixed-size types and the validation error every Config throws.

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

namespace ptsurg::core {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat2 = Eigen::Matrix2d;
using Mat4 = Eigen::Matrix4d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat62 = Eigen::Matrix<double, 6, 2>;
using Mat26 = Eigen::Matrix<double, 2, 6>;

/// Number of bending joints p (two segments, planar, δ1 = δ2 = 0).
inline constexpr int kJoints = 2;

/// A configuration value outside its allowed range. `key` is the dotted path of
/// the offending key as written in a scenario file ("observer.tp_s"), so the
/// loader can name file, key and range in one line.
class ConfigError : public std::invalid_argument {
 public:
  ConfigError(std::string key, const std::string& what)
      : std::invalid_argument(key + ": " + what), key_(std::move(key)) {}
  const std::string& key() const noexcept { return key_; }

 private:
  std::string key_;
};

namespace check {
inline void finite(const std::string& key, double v) {
  if (!std::isfinite(v)) throw ConfigError(key, "must be a finite number");
}
inline void positive(const std::string& key, double v) {
  finite(key, v);
  if (!(v > 0.0)) throw ConfigError(key, "must be > 0 (got " + std::to_string(v) + ")");
}
inline void non_negative(const std::string& key, double v) {
  finite(key, v);
  if (!(v >= 0.0)) throw ConfigError(key, "must be >= 0 (got " + std::to_string(v) + ")");
}
inline void at_least(const std::string& key, double v, double lo) {
  finite(key, v);
  if (!(v >= lo))
    throw ConfigError(key, "must be >= " + std::to_string(lo) + " (got " + std::to_string(v) + ")");
}
inline void in_range(const std::string& key, double v, double lo, double hi) {
  finite(key, v);
  if (!(v >= lo && v <= hi))
    throw ConfigError(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                               "] (got " + std::to_string(v) + ")");
}
template <class M>
void all_finite(const std::string& key, const M& m) {
  if (!m.allFinite()) throw ConfigError(key, "must contain only finite numbers");
}
}  // namespace check

}  // namespace ptsurg::core
