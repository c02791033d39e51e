// Scenario → YAML, walking the describe() tables of scenario_schema.hpp.

#include "config/scenario_writer.hpp"

#include "config/scenario_schema.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

namespace ptsurg::config {
namespace {

std::string number(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return fmt::format("{}", v);  // shortest representation that round-trips
}

class Writer {
 public:
  explicit Writer(YAML::Emitter& out) : out_(out) {}

  template <class T>
  void field(const char* key, T& member, FieldOpts = {}) {
    out_ << YAML::Key << key << YAML::Value;
    emit(member);
  }

  template <class F>
  void group(const char* key, F&& fn) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    fn(*this);
    out_ << YAML::EndMap;
  }

  template <class T>
  void emit(T& v) {
    if constexpr (std::is_same_v<T, double>) {
      out_ << number(v);
    } else if constexpr (std::is_same_v<T, bool>) {
      out_ << YAML::TrueFalseBool << YAML::LowerCase << v;
    } else if constexpr (std::is_integral_v<T>) {
      out_ << fmt::format("{}", v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      out_ << YAML::DoubleQuoted << v;
    } else if constexpr (EnumWithNames<T>) {
      out_ << std::string(enum_name(v));
    } else if constexpr (FixedMatrix<T>) {
      if constexpr (T::ColsAtCompileTime == 1) {
        out_ << YAML::Flow << YAML::BeginSeq;
        for (Eigen::Index i = 0; i < v.rows(); ++i) out_ << number(v(i));
        out_ << YAML::EndSeq;
      } else {
        out_ << YAML::BeginSeq;
        for (Eigen::Index i = 0; i < v.rows(); ++i) {
          out_ << YAML::Flow << YAML::BeginSeq;
          for (Eigen::Index j = 0; j < v.cols(); ++j) out_ << number(v(i, j));
          out_ << YAML::EndSeq;
        }
        out_ << YAML::EndSeq;
      }
    } else if constexpr (IsStdArray<T>::value || IsStdVector<T>::value) {
      // Lists of scalars on one line; lists of structs one flow mapping per entry.
      constexpr bool of_structs = Described<typename T::value_type>;
      if constexpr (!of_structs) out_ << YAML::Flow;
      out_ << YAML::BeginSeq;
      for (auto& e : v) {
        if constexpr (of_structs) out_ << YAML::Flow;
        emit(e);
      }
      out_ << YAML::EndSeq;
    } else {
      static_assert(Described<T>, "scenario_schema.hpp has no describe() for this type");
      out_ << YAML::BeginMap;
      describe(*this, v);
      out_ << YAML::EndMap;
    }
  }

 private:
  YAML::Emitter& out_;
};

}  // namespace

std::string dump_scenario(const core::sim::Scenario& scenario) {
  core::sim::Scenario copy = scenario;  // the tables take mutable references
  YAML::Emitter out;
  Writer writer(out);
  writer.emit(copy);
  return std::string(out.c_str()) + "\n";
}

}  // namespace ptsurg::config
