#pragma once
// Wall clocks of the services (core/ reads no clock; the adapters do).

#include <chrono>
#include <cstdint>
#include <ctime>

namespace ptsurg::services {

/// CLOCK_MONOTONIC, ns: the wall_ns of StepStamp.
inline std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

/// Sleeps until the absolute CLOCK_MONOTONIC time `t_ns` (no drift accumulates).
inline void sleep_until_ns(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000LL);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

}  // namespace ptsurg::services
