// Scenario file reader: one generic YAML reader over the describe() tables of
// scenario_schema.hpp, used for the file and for each --set override.

#include "config/scenario_loader.hpp"

#include "config/scenario_schema.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <span>
#include <sstream>

namespace ptsurg::config {

ScenarioError::ScenarioError(std::string source, std::string key, std::string reason)
    : std::runtime_error(source + ": " + (key.empty() ? std::string() : key + ": ") + reason),
      source_(std::move(source)),
      key_(std::move(key)),
      reason_(std::move(reason)) {}

std::vector<std::string> controller_names() {
  std::vector<std::string> names;
  for (const auto& entry : EnumNames<core::controller::ControllerKind>::values)
    names.emplace_back(entry.second);
  return names;
}

namespace {

// ---------------------------------------------------------------------------
// Where a value came from: the file, or one --set override of it.

struct Source {
  std::string file;
  std::string assignment;  ///< "key=value" of the --set being applied, empty for the file

  [[noreturn]] void fail(const std::string& key, std::string reason,
                         const YAML::Node* at = nullptr) const {
    if (!assignment.empty()) {
      reason += fmt::format(" (from --set {})", assignment);
    } else if (at != nullptr && at->Mark().line >= 0) {
      reason += fmt::format(" (line {})", at->Mark().line + 1);
    }
    throw ScenarioError(file, key, std::move(reason));
  }
};

std::string dotted(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

/// "got …" part of a type error.
std::string describe_node(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "got nothing (null)";
    case YAML::NodeType::Scalar: {
      std::string s = n.Scalar();
      if (s.size() > 40) s = s.substr(0, 37) + "...";
      return fmt::format("got {}\"{}\"", n.Tag() == "!" ? "the quoted string " : "", s);
    }
    case YAML::NodeType::Sequence:
      return fmt::format("got a list of {}", n.size());
    case YAML::NodeType::Map:
      return "got a mapping";
    default:
      return "got an undefined value";
  }
}

bool plain_scalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

// ---- scalar parsing (YAML 1.2 core schema, decimal only) ----

std::optional<double> parse_double(std::string s) {
  if (s == ".inf" || s == ".Inf" || s == ".INF" || s == "+.inf" || s == "+.Inf" || s == "+.INF")
    return std::numeric_limits<double>::infinity();
  if (s == "-.inf" || s == "-.Inf" || s == "-.INF") return -std::numeric_limits<double>::infinity();
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  if (!s.empty() && s[0] == '+') s.erase(0, 1);
  const std::size_t first = (!s.empty() && s[0] == '-') ? 1 : 0;
  // from_chars would also take "inf"/"nan": require a digit or '.' first.
  if (first >= s.size() || !(std::isdigit(static_cast<unsigned char>(s[first])) || s[first] == '.'))
    return std::nullopt;
  double v = 0.0;
  const auto* end = s.data() + s.size();
  const auto res = std::from_chars(s.data(), end, v, std::chars_format::general);
  if (res.ec != std::errc() || res.ptr != end) return std::nullopt;
  return v;
}

template <class Int>
std::optional<Int> parse_integer(std::string s) {
  if (!s.empty() && s[0] == '+') s.erase(0, 1);
  if (s.empty()) return std::nullopt;
  Int v{};
  const auto* end = s.data() + s.size();
  const auto res = std::from_chars(s.data(), end, v, 10);
  if (res.ec != std::errc() || res.ptr != end) return std::nullopt;
  return v;
}

std::string format_number(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return fmt::format("{}", v);
}

// ---------------------------------------------------------------------------
// Reading a value into a member of any schema type.

template <class T>
void read_value(const YAML::Node& n, T& out, const std::string& key, FieldOpts opts,
                const Source& src);

/// Reads the keys of one YAML mapping level into the fields a describe() table
/// names; finish() rejects the keys no field claimed.
class MapReader {
 public:
  MapReader(const YAML::Node& map, std::string prefix, const Source& src)
      : map_(map), prefix_(std::move(prefix)), src_(src) {
    if (!map_.IsMap())
      src_.fail(prefix_, "expected a mapping of keys, " + describe_node(map_), &map_);
  }

  template <class T>
  void field(const char* key, T& member, FieldOpts opts = {}) {
    allowed_.emplace_back(key);
    if (auto child = lookup(key)) read_value(*child, member, dotted(prefix_, key), opts, src_);
  }

  template <class F>
  void group(const char* key, F&& fn) {
    allowed_.emplace_back(key);
    if (auto child = lookup(key)) {
      MapReader sub(*child, dotted(prefix_, key), src_);
      fn(sub);
      sub.finish();
    }
  }

  void finish() const {
    std::set<std::string> seen;
    for (const auto& kv : map_) {
      const YAML::Node& k = kv.first;
      if (!k.IsScalar())
        src_.fail(prefix_, "keys must be plain names, " + describe_node(k), &k);
      const std::string& name = k.Scalar();
      if (std::find(allowed_.begin(), allowed_.end(), name) == allowed_.end())
        src_.fail(dotted(prefix_, name),
                  fmt::format("unknown key (allowed{}: {})",
                              prefix_.empty() ? " at top level" : " in " + prefix_, join(allowed_)),
                  &k);
      if (!seen.insert(name).second) src_.fail(dotted(prefix_, name), "duplicate key", &k);
    }
  }

 private:
  std::optional<YAML::Node> lookup(const char* key) const {
    for (const auto& kv : map_)
      if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.second;
    return std::nullopt;
  }

  YAML::Node map_;
  std::string prefix_;
  const Source& src_;
  std::vector<std::string> allowed_;
};

template <class T>
void read_value(const YAML::Node& n, T& out, const std::string& key, FieldOpts opts,
                const Source& src) {
  if constexpr (std::is_same_v<T, double>) {
    std::optional<double> v;
    if (plain_scalar(n)) v = parse_double(n.Scalar());
    if (!v) src.fail(key, "expected a number, " + describe_node(n), &n);
    if (std::isnan(*v) || (std::isinf(*v) && !(opts.allow_pos_inf && *v > 0)))
      src.fail(key,
               fmt::format("must be a finite number{} (got {})",
                           opts.allow_pos_inf ? " or .inf" : "", format_number(*v)),
               &n);
    out = *v;
  } else if constexpr (std::is_same_v<T, bool>) {
    const std::string s = plain_scalar(n) ? n.Scalar() : std::string();
    if (s == "true" || s == "True" || s == "TRUE")
      out = true;
    else if (s == "false" || s == "False" || s == "FALSE")
      out = false;
    else
      src.fail(key, "expected true or false, " + describe_node(n), &n);
  } else if constexpr (std::is_integral_v<T>) {
    std::optional<T> v;
    if (plain_scalar(n)) v = parse_integer<T>(n.Scalar());
    if (!v)
      src.fail(key,
               fmt::format("expected {}integer, {}",
                           std::is_unsigned_v<T> ? "a non-negative " : "an ", describe_node(n)),
               &n);
    out = *v;
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (n.IsNull())
      out.clear();
    else if (n.IsScalar())
      out = n.Scalar();
    else
      src.fail(key, "expected a string, " + describe_node(n), &n);
  } else if constexpr (EnumWithNames<T>) {
    std::vector<std::string> names;
    for (const auto& [value, name] : EnumNames<T>::values) {
      if (n.IsScalar() && n.Scalar() == name) {
        out = value;
        return;
      }
      names.emplace_back(name);
    }
    src.fail(key, fmt::format("expected one of: {}; {}", join(names), describe_node(n)), &n);
  } else if constexpr (FixedMatrix<T>) {
    constexpr int rows = T::RowsAtCompileTime, cols = T::ColsAtCompileTime;
    if constexpr (cols == 1) {
      if (!n.IsSequence() || n.size() != static_cast<std::size_t>(rows))
        src.fail(key, fmt::format("expected a list of {} numbers, {}", rows, describe_node(n)), &n);
      T v;
      for (int i = 0; i < rows; ++i)
        read_value(n[static_cast<std::size_t>(i)], v(i), fmt::format("{}[{}]", key, i), opts, src);
      out = v;
    } else {
      const std::string shape = fmt::format("expected a {}x{} matrix as a list of {} rows of {} numbers",
                                            rows, cols, rows, cols);
      if (!n.IsSequence() || n.size() != static_cast<std::size_t>(rows))
        src.fail(key, shape + ", " + describe_node(n), &n);
      T v;
      for (int i = 0; i < rows; ++i) {
        const YAML::Node row = n[static_cast<std::size_t>(i)];
        const std::string row_key = fmt::format("{}[{}]", key, i);
        if (!row.IsSequence() || row.size() != static_cast<std::size_t>(cols))
          src.fail(row_key, fmt::format("{}; row {} {}", shape, i, describe_node(row)), &row);
        for (int j = 0; j < cols; ++j)
          read_value(row[static_cast<std::size_t>(j)], v(i, j), fmt::format("{}[{}]", row_key, j),
                     opts, src);
      }
      out = v;
    }
  } else if constexpr (IsStdArray<T>::value) {
    constexpr std::size_t size = std::tuple_size_v<T>;
    using Elem = typename T::value_type;
    if (!n.IsSequence() || n.size() != size)
      src.fail(key,
               fmt::format("expected a list of {} {}, {}", size,
                           Described<Elem>              ? "mappings"
                           : std::is_arithmetic_v<Elem> ? "numbers"
                                                        : "values",
                           describe_node(n)),
               &n);
    T v{};  // a list replaces the whole value: elements start from their defaults
    for (std::size_t i = 0; i < size; ++i)
      read_value(n[i], v[i], fmt::format("{}[{}]", key, i), opts, src);
    out = v;
  } else if constexpr (IsStdVector<T>::value) {
    if (!n.IsSequence()) src.fail(key, "expected a list, " + describe_node(n), &n);
    T v(n.size());
    for (std::size_t i = 0; i < n.size(); ++i) {
      typename T::value_type elem{};
      read_value(n[i], elem, fmt::format("{}[{}]", key, i), opts, src);
      v[i] = elem;
    }
    out = std::move(v);
  } else {
    static_assert(Described<T>, "scenario_schema.hpp has no describe() for this type");
    MapReader sub(n, key, src);
    describe(sub, out);
    sub.finish();
  }
}

// ---------------------------------------------------------------------------
// --set: walk the table along the key path, then read the value at the leaf.

class PathSetter {
 public:
  PathSetter(std::span<const std::string> path, std::string prefix, const YAML::Node& value,
             const Source& src)
      : path_(path), prefix_(std::move(prefix)), value_(value), src_(src) {}

  template <class T>
  void field(const char* key, T& member, FieldOpts opts = {}) {
    allowed_.emplace_back(key);
    if (found_ || path_.front() != key) return;
    found_ = true;
    assign(member, path_.subspan(1), dotted(prefix_, key), opts);
  }

  template <class F>
  void group(const char* key, F&& fn) {
    allowed_.emplace_back(key);
    if (found_ || path_.front() != key) return;
    found_ = true;
    if (path_.size() == 1) {
      MapReader sub(value_, dotted(prefix_, key), src_);
      fn(sub);
      sub.finish();
    } else {
      PathSetter sub(path_.subspan(1), dotted(prefix_, key), value_, src_);
      fn(sub);
      sub.finish();
    }
  }

  void finish() const {
    if (!found_)
      src_.fail(dotted(prefix_, path_.front()),
                fmt::format("unknown key (allowed{}: {})",
                            prefix_.empty() ? " at top level" : " in " + prefix_, join(allowed_)));
  }

 private:
  template <class T>
  void assign(T& member, std::span<const std::string> rest, const std::string& key,
              FieldOpts opts) {
    if (rest.empty()) {
      read_value(value_, member, key, opts, src_);
    } else if constexpr (Described<T>) {
      PathSetter sub(rest, key, value_, src_);
      describe(sub, member);
      sub.finish();
    } else if constexpr (IsStdArray<T>::value || IsStdVector<T>::value ||
                         FixedVector<T>) {
      const std::size_t size = static_cast<std::size_t>(member.size());
      const auto index = parse_integer<std::size_t>(rest.front());
      if (!index || *index >= size)
        src_.fail(index ? fmt::format("{}[{}]", key, *index) : dotted(key, rest.front()),
                  fmt::format("unknown key: {} is a list of {}; address an entry as {}[i], "
                              "i in [0, {}]",
                              key, size, key, size == 0 ? 0 : size - 1));
      const std::string elem_key = fmt::format("{}[{}]", key, *index);
      if constexpr (FixedVector<T>)
        assign(member(static_cast<Eigen::Index>(*index)), rest.subspan(1), elem_key, opts);
      else
        assign(member[*index], rest.subspan(1), elem_key, opts);
    } else {
      src_.fail(dotted(key, rest.front()),
                fmt::format("unknown key: {} is a single value; set it as a whole", key));
    }
  }

  std::span<const std::string> path_;
  std::string prefix_;
  YAML::Node value_;
  const Source& src_;
  std::vector<std::string> allowed_;
  bool found_ = false;
};

/// "reference.steps[1].t_s" → {"reference", "steps", "1", "t_s"}; empty if malformed.
std::vector<std::string> split_key(const std::string& key) {
  std::string normal;
  for (char c : key) {
    if (c == '[')
      normal += '.';
    else if (c != ']')
      normal += c;
  }
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(normal);
  while (std::getline(in, part, '.')) {
    if (part.empty()) return {};
    parts.push_back(part);
  }
  if (!normal.empty() && normal.back() == '.') return {};
  return parts;
}

/// The canonical spelling of a key: names joined by '.', indices as [i].
std::string normalize_key(const std::string& key) {
  std::string out;
  for (const auto& p : split_key(key)) {
    if (std::all_of(p.begin(), p.end(), [](char c) { return c >= '0' && c <= '9'; }))
      out += "[" + p + "]";
    else
      out += (out.empty() ? "" : ".") + p;
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

struct AppliedOverride {
  std::string key;  ///< normalized dotted key
  std::string assignment;
};

AppliedOverride apply_override(core::sim::Scenario& scenario, const std::string& file,
                               const std::string& assignment) {
  const Source src{file, assignment};
  const auto eq = assignment.find('=');
  if (eq == std::string::npos)
    src.fail("", "an override must have the form path.to.key=value");
  const std::string key = trim(assignment.substr(0, eq));
  const std::string text = assignment.substr(eq + 1);
  const auto path = split_key(key);
  if (path.empty())
    src.fail(key, "malformed key: expected dotted names like observer.timebase.tp_s");
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    src.fail(key, fmt::format("cannot parse the value \"{}\" as YAML: {}", text, e.msg));
  }
  PathSetter setter(path, "", value, src);
  describe(setter, scenario);
  setter.finish();
  return {normalize_key(key), assignment};
}

bool key_affected(const std::string& error_key, const std::string& override_key) {
  const auto starts = [](const std::string& s, const std::string& p) {
    return s.size() > p.size() && s.compare(0, p.size(), p) == 0 &&
           (s[p.size()] == '.' || s[p.size()] == '[');
  };
  return error_key == override_key || starts(error_key, override_key) ||
         starts(override_key, error_key);
}

core::sim::Scenario build(const YAML::Node& root, const std::string& file,
                          const std::vector<std::string>& overrides) {
  const Source file_src{file, ""};
  if (root.IsNull())
    file_src.fail("", "the file must be a mapping of scenario keys (got an empty document)");
  if (!root.IsMap())
    file_src.fail("", "the file must be a mapping of scenario keys, " + describe_node(root), &root);

  core::sim::Scenario scenario;
  MapReader reader(root, "", file_src);
  describe(reader, scenario);
  reader.finish();

  std::vector<AppliedOverride> applied;
  for (const auto& o : overrides) applied.push_back(apply_override(scenario, file, o));

  try {
    scenario.validate();
  } catch (const core::ConfigError& e) {
    const std::string key = e.key();
    std::string reason = e.what();
    if (reason.compare(0, key.size() + 2, key + ": ") == 0) reason.erase(0, key.size() + 2);
    const std::string nkey = normalize_key(key);
    for (auto it = applied.rbegin(); it != applied.rend(); ++it) {
      if (key_affected(nkey, it->key)) {
        reason += fmt::format(" (from --set {})", it->assignment);
        break;
      }
    }
    throw ScenarioError(file, nkey.empty() ? key : nkey, reason);
  } catch (const std::exception& e) {
    throw ScenarioError(file, "", std::string("invalid scenario: ") + e.what());
  }
  return scenario;
}

std::vector<YAML::Node> parse_documents(const std::string& text, const std::string& file) {
  try {
    return YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(file, "",
                        fmt::format("malformed YAML at line {}, column {}: {}", e.mark.line + 1,
                                    e.mark.column + 1, e.msg));
  } catch (const YAML::Exception& e) {
    throw ScenarioError(file, "", fmt::format("malformed YAML: {}", e.msg));
  }
}

}  // namespace

core::sim::Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                                   const std::vector<std::string>& overrides) {
  const auto docs = parse_documents(yaml_text, source);
  if (docs.size() > 1)
    throw ScenarioError(source, "",
                        fmt::format("the file holds {} YAML documents; expected one", docs.size()));
  try {
    return build(docs.empty() ? YAML::Node() : docs.front(), source, overrides);
  } catch (const YAML::Exception& e) {  // not expected: the reader never calls as<>()
    throw ScenarioError(source, "", fmt::format("cannot read the scenario: {}", e.msg));
  }
}

core::sim::Scenario load_scenario(const std::string& path,
                                  const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ScenarioError(path, "", "cannot read the scenario file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path, "", fmt::format("cannot open the scenario file: {}", std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path, "", "cannot read the scenario file");
  return parse_scenario(text.str(), path, overrides);
}

}  // namespace ptsurg::config
