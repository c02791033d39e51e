#pragma once
// Test helper: checks that config/scenario_schema.hpp has one key per member of a
// Config struct, so a field added to a struct without a YAML key fails a test.

#include "config/scenario_schema.hpp"

#include <catch2/catch.hpp>

#include <cstddef>
#include <utility>

namespace ptsurg::testing {

// Member count of an aggregate.
struct AnyMember {
  template <class T>
  operator T() const;  // unevaluated only
};

template <class T, std::size_t... I>
constexpr bool brace_initializable(std::index_sequence<I...>) {
  return requires { T{(void(I), AnyMember{})...}; };
}

template <class T, std::size_t N = 0>
constexpr std::size_t member_count() {
  if constexpr (brace_initializable<T>(std::make_index_sequence<N + 1>{}))
    return member_count<T, N + 1>();
  else
    return N;
}

/// Counts the members a describe() table maps (a group's keys count as members).
struct KeyCounter {
  std::size_t n = 0;
  template <class T>
  void field(const char*, T&, ptsurg::config::FieldOpts = {}) {
    ++n;
  }
  template <class F>
  void group(const char*, F&& fn) {
    fn(*this);
  }
};

template <class T>
void check_table_complete(const char* name) {
  T value{};
  KeyCounter counter;
  ptsurg::config::describe(counter, value);
  INFO(name << ": struct members vs keys in config/scenario_schema.hpp");
  CHECK(counter.n == member_count<T>());
}

}  // namespace ptsurg::testing
