#pragma once
// A string of at most N − 1 bytes stored inline. Alarm messages and channel names
// are written on the supervisor's per-sample path, which must not allocate, and an
// alarm is copied into every transition it makes. Text that does not fit is cut at
// a UTF-8 character boundary (messages contain "—", "θ", "‖").

#include <algorithm>
#include <array>
#include <cstdarg>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <string_view>

namespace ptsurg::core::safety {

/// Length of the longest prefix of s[0, n) that ends on a UTF-8 character boundary.
inline std::size_t utf8_prefix(const char* s, std::size_t n) {
  if (n == 0) return 0;
  std::size_t lead = n;
  int continuation = 0;
  while (lead > 0 && continuation < 4 &&
         (static_cast<unsigned char>(s[lead - 1]) & 0xC0u) == 0x80u) {
    --lead;
    ++continuation;
  }
  if (lead == 0) return 0;  // only continuation bytes: not UTF-8, keep nothing
  const auto b = static_cast<unsigned char>(s[lead - 1]);
  const std::size_t need = b < 0x80u ? 1 : (b >> 5) == 0x6u ? 2 : (b >> 4) == 0xEu ? 3 : 4;
  return (lead - 1) + need <= n ? n : lead - 1;
}

template <std::size_t N>
class FixedString {
  static_assert(N >= 2);

 public:
  FixedString() = default;
  FixedString(std::string_view s) { assign(s); }  // NOLINT: implicit, like std::string

  void assign(std::string_view s) {
    const std::size_t n = utf8_prefix(s.data(), std::min(s.size(), N - 1));
    std::memcpy(data_.data(), s.data(), n);
    size_ = n;
    data_[size_] = '\0';
  }

  /// printf-style formatting, cut to capacity at a UTF-8 boundary. No allocation.
  [[gnu::format(printf, 2, 3)]] void format(const char* fmt, ...) {
    va_list args;
    va_start(args, fmt);
    const int written = std::vsnprintf(data_.data(), N, fmt, args);
    va_end(args);
    if (written < 0) {
      size_ = 0;
    } else {
      const auto n = std::min(static_cast<std::size_t>(written), N - 1);
      size_ = utf8_prefix(data_.data(), n);
    }
    data_[size_] = '\0';
  }

  std::string_view view() const { return {data_.data(), size_}; }
  const char* c_str() const { return data_.data(); }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  static constexpr std::size_t capacity() { return N - 1; }

  friend bool operator==(const FixedString& a, const FixedString& b) { return a.view() == b.view(); }
  friend bool operator==(const FixedString& a, std::string_view b) { return a.view() == b; }

 private:
  std::array<char, N> data_{};
  std::size_t size_ = 0;
};

}  // namespace ptsurg::core::safety
