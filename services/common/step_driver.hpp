#pragma once
// Runs a service's steps in the thread that delivers the sample completing them
// (a DDS listener callback), so that a loop hop costs no hand-off to another
// thread: one wake-up less per hop (docs/performance.md, "The DDS loop"). The
// service's run() thread starts the driver and then only watches: the run's end,
// a stall (no step for a timeout), a failure of a step (rethrown there), a stop.
//
//   listener:  mailbox.put(k, sample); driver_.poke();
//   run():     driver_.start([this] { advance(); });   // advance(): every step whose inputs are in
//              if (!driver_.watch(...)) throw RunError("no measurement for step ...");
//
// advance() runs under the driver's mutex, so steps never overlap whichever
// listener thread pokes; samples that arrive before start() wait in their
// mailboxes and are stepped by start(). A step that throws stops the driver; the
// exception is rethrown by watch() in the run thread.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace ptsurg::services {

class StepDriver {
 public:
  /// Enables stepping and runs `advance` once for the samples already in.
  void start(std::function<void()> advance) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      advance_ = std::move(advance);
      started_ = true;
    }
    poke();
  }

  /// Runs advance() if started and not failed (any thread).
  void poke() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!started_ || failure_) return;
    try {
      advance_();
    } catch (...) {
      failure_ = std::current_exception();
      failed_.store(true);
    }
  }

  /// Runs `f` under the driver's mutex (run thread: a step advance() cannot take,
  /// e.g. on a stall); exceptions propagate to the caller.
  template <class F>
  void locked(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    f();
  }

  /// Disables stepping (run thread, once watch() returned): no advance() runs after it.
  void halt() {
    std::lock_guard<std::mutex> lock(mutex_);
    started_ = false;
  }

  /// Counts a step done (call from advance()).
  void stepped() { steps_.fetch_add(1, std::memory_order_relaxed); }
  std::uint64_t steps() const { return steps_.load(std::memory_order_relaxed); }

  /// Run thread: returns true when `done()` holds or `stop` is set; false when no
  /// step was done for `first_timeout` (before the first step) or `step_timeout`
  /// (after it). Rethrows the exception of a failed step. Calls `tick()` at every
  /// poll (5 ms), under the driver's mutex (e.g. to flush a loop tap on time).
  template <class Done, class Tick>
  bool watch(Done done, std::chrono::duration<double> first_timeout, std::chrono::duration<double> step_timeout,
             const std::atomic<bool>& stop, Tick tick) {
    using clock = std::chrono::steady_clock;
    std::uint64_t seen = steps();
    auto since = clock::now();
    for (;;) {
      if (failed_.load()) {
        std::lock_guard<std::mutex> lock(mutex_);
        std::rethrow_exception(failure_);
      }
      if (stop.load() || done()) return true;
      const std::uint64_t now_steps = steps();
      const auto now = clock::now();
      if (now_steps != seen) {
        seen = now_steps;
        since = now;
      } else if (now - since >= (seen == 0 ? first_timeout : step_timeout)) {
        return false;
      }
      locked(tick);
      // Polled, not notified: a notification per step would wake this thread
      // every period, the very hand-off the driver removes.
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  template <class Done>
  bool watch(Done done, std::chrono::duration<double> first_timeout, std::chrono::duration<double> step_timeout,
             const std::atomic<bool>& stop) {
    return watch(done, first_timeout, step_timeout, stop, [] {});
  }

 private:
  std::mutex mutex_;
  std::function<void()> advance_;
  bool started_ = false;
  std::exception_ptr failure_;
  std::atomic<bool> failed_{false};
  std::atomic<std::uint64_t> steps_{0};
};

}  // namespace ptsurg::services
