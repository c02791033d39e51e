#pragma once
// A small streaming JSON writer (no JSON library is a project dependency).
// Objects are written one member per line; arrays opened with compact = true
// on one line. Numbers use the shortest form that round-trips; NaN and ±inf,
// which JSON cannot represent, are written as null.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ptsurg::cli {

class JsonWriter {
 public:
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array(bool compact = false);
  JsonWriter& end_array();
  /// The name of the next member of the enclosing object.
  JsonWriter& key(std::string_view name);

  JsonWriter& value(double v);
  JsonWriter& value(long long v);
  JsonWriter& value(int v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(long v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(std::uint64_t v);
  JsonWriter& value(bool v);
  JsonWriter& value(std::string_view v);
  JsonWriter& value(const char* v) { return value(std::string_view(v)); }
  JsonWriter& null();

  /// key(name).value(v)
  template <class T>
  JsonWriter& member(std::string_view name, const T& v) {
    key(name);
    return value(v);
  }

  /// The document; every container must be closed.
  const std::string& str() const;

  static std::string quote(std::string_view s);   ///< JSON string literal
  static std::string number(double v);           ///< JSON number or null

 private:
  struct Level {
    bool array;
    bool compact;
    int count;
  };
  void before_value();
  void newline();

  std::string out_;
  std::vector<Level> stack_;
  bool after_key_ = false;
};

}  // namespace ptsurg::cli
