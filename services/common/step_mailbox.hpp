#pragma once
// The buffer between listener callbacks and a service's loop (style.md 9): the
// callback validates a sample and put()s it under its step index k; the loop
// waits for the step it needs (lockstep) or takes the newest one (realtime) —
// or, driven from the listener itself (step_driver.hpp), takes it without waiting.
// Fixed capacity, preallocated: no allocation after construction.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <vector>

namespace ptsurg::services {

template <class T>
class StepMailbox {
 public:
  explicit StepMailbox(std::size_t capacity = 256) : slots_(capacity) {}

  /// Stores `sample` as step k (a later put of the same k replaces it) and wakes the loop.
  void put(std::uint64_t k, const T& sample) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      Slot& s = slots_[k % slots_.size()];
      s.full = true;
      s.k = k;
      s.value = sample;
      if (!newest_ || k > *newest_) newest_ = k;
    }
    cv_.notify_all();
  }

  /// Takes step k if it is there (no wait).
  bool try_take(std::uint64_t k, T& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    Slot& s = slots_[k % slots_.size()];
    if (!s.full || s.k != k) return false;
    out = s.value;
    s.full = false;
    return true;
  }

  /// Takes the newest step if it is newer than `after` (any step if empty); no wait.
  bool try_take_newest(std::optional<std::uint64_t> after, T& out, std::uint64_t& k) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!newest_ || (after && *newest_ <= *after)) return false;
    Slot& s = slots_[*newest_ % slots_.size()];
    if (!s.full || s.k != *newest_) return false;
    out = s.value;
    k = s.k;
    s.full = false;
    return true;
  }

  /// True if step k is there (not taken).
  bool has(std::uint64_t k) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const Slot& s = slots_[k % slots_.size()];
    return s.full && s.k == k;
  }

  /// Waits until step k is there, `timeout` has passed, or `stop` is set. Takes it.
  template <class Rep, class Period>
  bool wait_take(std::uint64_t k, T& out, std::chrono::duration<Rep, Period> timeout,
                 const std::atomic<bool>& stop) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      Slot& s = slots_[k % slots_.size()];
      if (s.full && s.k == k) {
        out = s.value;
        s.full = false;
        return true;
      }
      if (stop.load() || std::chrono::steady_clock::now() >= until) return false;
      cv_.wait_for(lock, std::chrono::milliseconds(5));
    }
  }

  /// Waits until a step newer than `after` (any step if empty) is there, then takes
  /// the newest one; false on timeout or stop.
  template <class Rep, class Period>
  bool wait_newest(std::optional<std::uint64_t> after, T& out, std::uint64_t& k,
                   std::chrono::duration<Rep, Period> timeout, const std::atomic<bool>& stop) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      if (newest_ && (!after || *newest_ > *after)) {
        Slot& s = slots_[*newest_ % slots_.size()];
        if (s.full && s.k == *newest_) {
          out = s.value;
          k = s.k;
          s.full = false;
          return true;
        }
      }
      if (stop.load() || std::chrono::steady_clock::now() >= until) return false;
      cv_.wait_for(lock, std::chrono::microseconds(500));
    }
  }

 private:
  struct Slot {
    bool full = false;
    std::uint64_t k = 0;
    T value{};
  };
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Slot> slots_;
  std::optional<std::uint64_t> newest_;
};

}  // namespace ptsurg::services
