// StepDriver (services/common/step_driver.hpp) with a StepMailbox<int>, as the
// services use them: samples put before start() are stepped by start(); poke()
// steps in the poking thread, under the driver's mutex (shared with locked());
// watch() returns on done() or stop, times out (first_timeout before the first
// step, step_timeout after one) and rethrows the failure of a step; halt() stops
// stepping. Catch2 assertions run in the test's thread only: the other threads
// record what they saw and are joined first. Timing bounds are tight below,
// loose above (loaded machines).

#include "services/common/step_driver.hpp"
#include "services/common/step_mailbox.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <thread>
#include <vector>

using ptsurg::services::StepDriver;
using ptsurg::services::StepMailbox;

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// A service's loop in miniature: advance() takes every step whose sample is in,
/// in order, and counts it. Its members are written only inside advance(), under
/// the driver's mutex, and read by the test after the poking threads are joined.
struct Loop {
  StepMailbox<int> mailbox{64};
  StepDriver driver;
  std::uint64_t next = 0;                  // next step to take
  std::vector<int> values;                 // samples stepped, in order
  std::vector<std::thread::id> step_ids;   // thread of each step
  std::vector<std::thread::id> call_ids;   // thread of each advance() call
  std::atomic<int> calls{0};               // advance() calls

  void advance() {
    call_ids.push_back(std::this_thread::get_id());
    calls.fetch_add(1);
    int v = 0;
    while (mailbox.try_take(next, v)) {
      values.push_back(v);
      step_ids.push_back(std::this_thread::get_id());
      ++next;
      driver.stepped();
    }
  }

  void start() {
    driver.start([this] { advance(); });
  }

  /// What a listener does: store sample k, then poke.
  void deliver(std::uint64_t k, int value) {
    mailbox.put(k, value);
    driver.poke();
  }
};

}  // namespace

TEST_CASE("samples put before start() are stepped by start() itself, in order, in the calling thread",
          "[services][step_driver]") {
  Loop loop;
  loop.mailbox.put(0, 10);
  loop.mailbox.put(1, 11);
  loop.mailbox.put(2, 12);

  // Not started: poke() runs nothing (and, with no advance set, fails nothing).
  loop.driver.poke();
  loop.driver.poke();
  CHECK(loop.calls.load() == 0);
  CHECK(loop.driver.steps() == 0);
  CHECK(loop.mailbox.has(0));

  loop.start();
  CHECK(loop.calls.load() == 1);
  REQUIRE(loop.values == std::vector<int>{10, 11, 12});
  REQUIRE(loop.step_ids.size() == 3);
  for (const auto& id : loop.step_ids) CHECK(id == std::this_thread::get_id());
  CHECK(loop.driver.steps() == 3);
  CHECK_FALSE(loop.mailbox.has(0));
  CHECK_FALSE(loop.mailbox.has(2));

  // Not failed: watch() with stop set returns true rather than rethrowing.
  std::atomic<bool> stop{true};
  CHECK(loop.driver.watch([] { return false; }, milliseconds(1000), milliseconds(1000), stop));
}

TEST_CASE("after start(), poke() from another thread runs advance() in that thread and steps() counts the steps",
          "[services][step_driver]") {
  Loop loop;
  loop.start();  // nothing in yet: one call, no step
  REQUIRE(loop.calls.load() == 1);
  REQUIRE(loop.call_ids.at(0) == std::this_thread::get_id());
  REQUIRE(loop.driver.steps() == 0);

  std::thread::id listener_id;
  {
    std::jthread listener([&] {
      listener_id = std::this_thread::get_id();
      loop.deliver(0, 100);
      loop.deliver(1, 101);
      loop.driver.poke();  // nothing new: a call, no step
      loop.deliver(2, 102);
    });
  }
  REQUIRE(listener_id != std::this_thread::get_id());
  CHECK(loop.calls.load() == 5);
  REQUIRE(loop.call_ids.size() == 5);
  for (std::size_t i = 1; i < loop.call_ids.size(); ++i) CHECK(loop.call_ids[i] == listener_id);
  REQUIRE(loop.values == std::vector<int>{100, 101, 102});
  for (const auto& id : loop.step_ids) CHECK(id == listener_id);
  CHECK(loop.driver.steps() == 3);

  // stepped() alone counts, wherever it is called from.
  loop.driver.stepped();
  CHECK(loop.driver.steps() == 4);
}

TEST_CASE("steps poked from several threads never overlap", "[services][step_driver]") {
  StepDriver driver;
  std::atomic<int> inside{0};
  std::atomic<bool> overlapped{false};
  int counter = 0;  // not atomic: only advance() touches it
  driver.start([&] {
    if (inside.fetch_add(1) != 0) overlapped.store(true);
    const int c = counter;
    std::this_thread::yield();
    counter = c + 1;
    driver.stepped();
    inside.fetch_sub(1);
  });
  constexpr int kPokes = 300;
  {
    std::jthread a([&] { for (int i = 0; i < kPokes; ++i) driver.poke(); });
    std::jthread b([&] { for (int i = 0; i < kPokes; ++i) driver.poke(); });
  }
  CHECK_FALSE(overlapped.load());
  CHECK(counter == 1 + 2 * kPokes);
  CHECK(driver.steps() == 1 + 2 * kPokes);
}

TEST_CASE("watch() returns true when done() holds, with the steps driven from another thread",
          "[services][step_driver]") {
  Loop loop;
  loop.start();
  std::atomic<bool> stop{false};
  const auto t0 = Clock::now();
  bool ok = false;
  {
    std::jthread listener([&] {
      for (int k = 0; k < 5; ++k) {
        std::this_thread::sleep_for(milliseconds(5));
        loop.deliver(static_cast<std::uint64_t>(k), 200 + k);
      }
    });
    ok = loop.driver.watch([&] { return loop.driver.steps() >= 5; }, milliseconds(3000), milliseconds(3000), stop);
  }
  CHECK(ok);
  CHECK(ms_since(t0) < 2500.0);  // far below the 3 s timeouts: done() ended it
  CHECK(loop.driver.steps() == 5);
  CHECK(loop.values == std::vector<int>{200, 201, 202, 203, 204});
}

TEST_CASE("watch() returns true when the stop flag is set", "[services][step_driver]") {
  Loop loop;
  loop.start();
  std::atomic<bool> stop{false};
  const auto never = [] { return false; };

  SECTION("set before: at once") {
    stop.store(true);
    const auto t0 = Clock::now();
    CHECK(loop.driver.watch(never, milliseconds(10000), milliseconds(10000), stop));
    CHECK(ms_since(t0) < 5000.0);
  }
  SECTION("set by another thread while watching") {
    const auto t0 = Clock::now();
    bool ok = false;
    {
      std::jthread stopper([&] {
        std::this_thread::sleep_for(milliseconds(40));
        stop.store(true);
      });
      ok = loop.driver.watch(never, milliseconds(10000), milliseconds(10000), stop);
    }
    CHECK(ok);
    const double elapsed = ms_since(t0);
    CHECK(elapsed >= 40.0);
    CHECK(elapsed < 5000.0);
  }
  CHECK(loop.driver.steps() == 0);
}

TEST_CASE("watch() returns false after first_timeout when no step was ever made", "[services][step_driver]") {
  Loop loop;
  loop.start();
  std::atomic<bool> stop{false};
  const auto never = [] { return false; };

  SECTION("equal timeouts") {
    const auto t0 = Clock::now();
    CHECK_FALSE(loop.driver.watch(never, milliseconds(50), milliseconds(50), stop));
    const double elapsed = ms_since(t0);
    CHECK(elapsed >= 50.0);
    CHECK(elapsed < 5000.0);
  }
  SECTION("first_timeout applies, not step_timeout") {
    const auto t0 = Clock::now();
    CHECK_FALSE(loop.driver.watch(never, milliseconds(30), milliseconds(10000), stop));
    const double elapsed = ms_since(t0);
    CHECK(elapsed >= 30.0);
    CHECK(elapsed < 5000.0);  // step_timeout (10 s) would be far above
  }
  CHECK(loop.driver.steps() == 0);
}

TEST_CASE("watch() returns false after step_timeout once a step was made", "[services][step_driver]") {
  Loop loop;
  std::atomic<bool> stop{false};
  const auto never = [] { return false; };

  SECTION("a step before watch(): step_timeout, not first_timeout") {
    loop.mailbox.put(0, 1);
    loop.start();
    REQUIRE(loop.driver.steps() == 1);
    const auto t0 = Clock::now();
    CHECK_FALSE(loop.driver.watch(never, milliseconds(30), milliseconds(400), stop));
    const double elapsed = ms_since(t0);
    CHECK(elapsed >= 400.0);  // first_timeout (30 ms) would be far below
    CHECK(elapsed < 5000.0);
  }
  SECTION("steps during watch() restart the timeout; it runs from the last step") {
    loop.start();
    constexpr int kSteps = 8;
    constexpr double kStepTimeoutMs = 250.0;
    Clock::time_point before_last{};
    const auto t0 = Clock::now();
    bool ok = true;
    Clock::time_point returned_at{};
    {
      std::jthread listener([&] {
        for (int k = 0; k < kSteps; ++k) {
          std::this_thread::sleep_for(milliseconds(10));
          if (k == kSteps - 1) before_last = Clock::now();
          loop.deliver(static_cast<std::uint64_t>(k), k);
        }
      });
      ok = loop.driver.watch(never, milliseconds(250), milliseconds(250), stop);
      returned_at = Clock::now();
    }
    const double elapsed = std::chrono::duration<double, std::milli>(returned_at - t0).count();
    CHECK_FALSE(ok);
    CHECK(loop.driver.steps() == kSteps);  // it did not time out while the steps came
    // From the last step (seen up to a poll later) to the return: the whole step_timeout.
    const double after_last =
        std::chrono::duration<double, std::milli>(returned_at - before_last).count();
    CHECK(after_last >= kStepTimeoutMs - 1.0);
    CHECK(elapsed >= kSteps * 10.0 + kStepTimeoutMs - 1.0);
    CHECK(elapsed < 5000.0);
  }
}

TEST_CASE("an exception thrown by advance() in a poke is kept from the poking thread and rethrown by watch()",
          "[services][step_driver]") {
  StepMailbox<int> mailbox{16};
  StepDriver driver;
  std::atomic<int> calls{0};
  std::uint64_t next = 0;
  driver.start([&] {
    calls.fetch_add(1);
    int v = 0;
    while (mailbox.try_take(next, v)) {
      if (v == 2) throw std::runtime_error("step 2 failed");
      ++next;
      driver.stepped();
    }
  });
  REQUIRE(calls.load() == 1);

  std::atomic<bool> escaped{false};
  std::atomic<int> calls_after_throw{-1};
  std::atomic<bool> stop{false};
  const auto never = [] { return false; };
  {
    std::jthread listener([&] {
      try {
        std::this_thread::sleep_for(milliseconds(20));
        mailbox.put(0, 0);
        driver.poke();
        mailbox.put(1, 2);
        driver.poke();  // throws inside
        calls_after_throw.store(calls.load());
        mailbox.put(2, 3);
        driver.poke();  // failed: no advance()
        driver.poke();
      } catch (...) {
        escaped.store(true);
      }
    });
    // The run thread is already watching when the step fails.
    REQUIRE_THROWS_WITH(driver.watch(never, milliseconds(3000), milliseconds(3000), stop), "step 2 failed");
  }
  CHECK_FALSE(escaped.load());
  CHECK(calls_after_throw.load() == 3);  // start, step 0, the failing call
  CHECK(calls.load() == 3);              // no call after the failure
  CHECK(driver.steps() == 1);
  CHECK(mailbox.has(2));  // never taken

  // The failure stays: watch() rethrows it again, the same std::runtime_error.
  REQUIRE_THROWS_AS(driver.watch(never, milliseconds(3000), milliseconds(3000), stop), std::runtime_error);
  REQUIRE_THROWS_WITH(driver.watch(never, milliseconds(3000), milliseconds(3000), stop), "step 2 failed");
  driver.poke();
  CHECK(calls.load() == 3);
}

TEST_CASE("an exception thrown by advance() within start() is kept for watch()", "[services][step_driver]") {
  StepDriver driver;
  std::atomic<int> calls{0};
  REQUIRE_NOTHROW(driver.start([&] {
    calls.fetch_add(1);
    throw std::runtime_error("first step failed");
  }));
  CHECK(calls.load() == 1);
  {
    std::jthread listener([&] { driver.poke(); });
  }
  CHECK(calls.load() == 1);
  std::atomic<bool> stop{false};
  REQUIRE_THROWS_WITH(driver.watch([] { return false; }, milliseconds(3000), milliseconds(3000), stop),
                      "first step failed");
}

TEST_CASE("after halt(), poke() no longer calls advance()", "[services][step_driver]") {
  Loop loop;
  loop.start();
  {
    std::jthread listener([&] { loop.deliver(0, 7); });
  }
  REQUIRE(loop.calls.load() == 2);
  REQUIRE(loop.driver.steps() == 1);

  loop.driver.halt();
  {
    std::jthread listener([&] {
      loop.deliver(1, 8);
      loop.driver.poke();
    });
  }
  loop.driver.poke();
  CHECK(loop.calls.load() == 2);
  CHECK(loop.driver.steps() == 1);
  CHECK(loop.values == std::vector<int>{7});
  CHECK(loop.mailbox.has(1));  // left in its mailbox
}

TEST_CASE("locked(f) runs f under the mutex of advance(): a poke waits until f returns", "[services][step_driver]") {
  StepDriver driver;
  std::atomic<int> seq{0};
  std::atomic<int> calls{0};
  std::atomic<int> seq_advance{-1};
  Clock::time_point advance_at{};
  driver.start([&] {
    if (calls.fetch_add(1) == 1) {  // the poke's call (the first is start()'s)
      seq_advance.store(seq.fetch_add(1));
      advance_at = Clock::now();
    }
  });
  REQUIRE(calls.load() == 1);

  std::atomic<bool> holding{false};
  std::atomic<int> seq_poke{-1};
  int seq_enter = -1;
  int seq_leave = -1;
  int calls_in_f = -1;
  Clock::time_point left_at{};
  std::thread::id f_thread;
  {
    std::jthread poker([&] {
      while (!holding.load()) std::this_thread::yield();
      seq_poke.store(seq.fetch_add(1));
      driver.poke();  // blocks until locked() returns
    });
    driver.locked([&] {
      f_thread = std::this_thread::get_id();
      seq_enter = seq.fetch_add(1);
      holding.store(true);
      while (seq_poke.load() < 0) std::this_thread::yield();
      std::this_thread::sleep_for(milliseconds(50));  // the poker is at the mutex by now
      calls_in_f = calls.load();
      seq_leave = seq.fetch_add(1);
      left_at = Clock::now();
    });
  }
  CHECK(f_thread == std::this_thread::get_id());
  CHECK(calls_in_f == 1);  // the poke did not run advance() while f held the lock
  CHECK(calls.load() == 2);
  CHECK(seq_enter < seq_poke.load());
  CHECK(seq_poke.load() < seq_leave);
  CHECK(seq_leave < seq_advance.load());
  CHECK(advance_at >= left_at);

  SECTION("an exception from f reaches the caller and releases the mutex") {
    REQUIRE_THROWS_WITH(driver.locked([] { throw std::runtime_error("in locked"); }), "in locked");
    {
      std::jthread listener([&] { driver.poke(); });
    }
    CHECK(calls.load() == 3);
  }
}
