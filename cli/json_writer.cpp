#include "cli/json_writer.hpp"

#include <fmt/format.h>

#include <cassert>
#include <cmath>
#include <stdexcept>

namespace ptsurg::cli {

std::string JsonWriter::quote(std::string_view s) {
  std::string q;
  q.reserve(s.size() + 2);
  q += '"';
  for (const char c : s) {
    switch (c) {
      case '"': q += "\\\""; break;
      case '\\': q += "\\\\"; break;
      case '\n': q += "\\n"; break;
      case '\r': q += "\\r"; break;
      case '\t': q += "\\t"; break;
      case '\b': q += "\\b"; break;
      case '\f': q += "\\f"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20)
          q += fmt::format("\\u{:04x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
        else
          q += c;
    }
  }
  q += '"';
  return q;
}

std::string JsonWriter::number(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{}", v);  // shortest round-trip form, always a valid JSON number
}

void JsonWriter::newline() {
  out_ += '\n';
  out_.append(2 * stack_.size(), ' ');
}

void JsonWriter::before_value() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (stack_.empty()) {
    if (!out_.empty()) throw std::logic_error("JsonWriter: more than one top-level value");
    return;
  }
  Level& top = stack_.back();
  if (!top.array) throw std::logic_error("JsonWriter: value in an object without a key");
  if (top.count++ > 0) out_ += top.compact ? ", " : ",";
  if (!top.compact) newline();
}

JsonWriter& JsonWriter::key(std::string_view name) {
  if (stack_.empty() || stack_.back().array || after_key_)
    throw std::logic_error("JsonWriter: key outside an object");
  Level& top = stack_.back();
  if (top.count++ > 0) out_ += top.compact ? ", " : ",";
  if (!top.compact) newline();
  out_ += quote(name);
  out_ += ": ";
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::begin_object() {
  before_value();
  const bool compact = !stack_.empty() && stack_.back().compact;
  out_ += '{';
  stack_.push_back({false, compact, 0});
  return *this;
}

JsonWriter& JsonWriter::begin_array(bool compact) {
  before_value();
  compact = compact || (!stack_.empty() && stack_.back().compact);
  out_ += '[';
  stack_.push_back({true, compact, 0});
  return *this;
}

JsonWriter& JsonWriter::end_object() {
  if (stack_.empty() || stack_.back().array || after_key_)
    throw std::logic_error("JsonWriter: unbalanced end_object");
  const Level top = stack_.back();
  stack_.pop_back();
  if (top.count > 0 && !top.compact) newline();
  out_ += '}';
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  if (stack_.empty() || !stack_.back().array) throw std::logic_error("JsonWriter: unbalanced end_array");
  const Level top = stack_.back();
  stack_.pop_back();
  if (top.count > 0 && !top.compact) newline();
  out_ += ']';
  return *this;
}

JsonWriter& JsonWriter::value(double v) {
  before_value();
  out_ += number(v);
  return *this;
}

JsonWriter& JsonWriter::value(long long v) {
  before_value();
  out_ += fmt::format("{}", v);
  return *this;
}

JsonWriter& JsonWriter::value(std::uint64_t v) {
  before_value();
  out_ += fmt::format("{}", v);
  return *this;
}

JsonWriter& JsonWriter::value(bool v) {
  before_value();
  out_ += v ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::value(std::string_view v) {
  before_value();
  out_ += quote(v);
  return *this;
}

JsonWriter& JsonWriter::null() {
  before_value();
  out_ += "null";
  return *this;
}

const std::string& JsonWriter::str() const {
  if (!stack_.empty() || after_key_) throw std::logic_error("JsonWriter: unclosed container");
  return out_;
}

}  // namespace ptsurg::cli
