// The plant guard (core/loop/plant_guard.hpp): the controller's command while
// running; the last valid command for a step without one; the command deadline
// holds a running plant (and only a running one); the hold law's command while held,
// engaged at the posture measured when the hold began; a supervisor HOLD takes a
// deadline hold over and is not downgraded; RESUME restarts the deadline; after a
// hold the fallback is the hold command; bad configuration names its key.

#include "core/loop/plant_guard.hpp"

#include <catch2/catch.hpp>

#include <limits>

using namespace ptsurg::core;
using loop::PlantGuard;
using loop::PlantGuardConfig;
using loop::PlantMode;

namespace {

PlantGuardConfig config(double deadline_s = 0.05) {
  PlantGuardConfig c;
  c.u_max_nm = Vec2(10.0, 10.0);
  c.command_deadline_s = deadline_s;
  return c;
}

/// The hold law's command at y, computed independently of the guard.
Vec2 hold_command(const Vec2& y) {
  safety::HoldLaw law(model::RobotParams{}, Vec2(10.0, 10.0));
  law.engage(y);
  return law.command();
}

}  // namespace

TEST_CASE("plant guard: running, the step's command is applied and becomes the fallback", "[loop][plant_guard]") {
  PlantGuard g(config());
  g.reset(0.0);
  const Vec2 u(1.0, -2.0), u_s(0.9, -1.9);
  const auto a = g.apply(&u, &u_s, 0.001);
  CHECK_FALSE(a.held);
  CHECK(a.u == u);
  CHECK(a.u_s == u_s);
  CHECK(g.state().last_valid_u == u);
  CHECK(g.state().commands_held == 0);

  // No command for the next step: the last valid one, counted as held.
  const auto b = g.apply(nullptr, nullptr, 0.002);
  CHECK(b.held);
  CHECK(b.u == u);
  CHECK(b.u_s == u_s);
  CHECK(g.state().commands_held == 1);
  CHECK(g.mode() == PlantMode::kRun);
}

TEST_CASE("plant guard: the command deadline holds a running plant after the last valid command", "[loop][plant_guard]") {
  PlantGuard g(config(0.05));
  g.reset(1.0);  // the deadline runs from the reset
  CHECK_FALSE(g.deadline_expired(1.049));
  CHECK(g.deadline_expired(1.051));
  const Vec2 u(1.0, 1.0);
  g.apply(&u, &u, 1.04);  // a command at 1.04 restarts it
  CHECK_FALSE(g.deadline_expired(1.089));
  CHECK(g.deadline_expired(1.091));
  // A step without a command does not restart it.
  g.apply(nullptr, nullptr, 1.2);
  CHECK(g.deadline_expired(1.2));

  const Vec2 y(0.3, -0.2);
  REQUIRE(g.hold(PlantMode::kHoldCommandDeadline, y));
  CHECK(g.mode() == PlantMode::kHoldCommandDeadline);
  CHECK_FALSE(g.deadline_expired(5.0));  // held: nothing more to expire
  CHECK(g.state().holds_entered == 1);
}

TEST_CASE("plant guard: held, the hold law's command at the posture of the hold's start, the controller ignored",
          "[loop][plant_guard]") {
  PlantGuard g(config());
  g.reset(0.0);
  const Vec2 u(3.0, 3.0);
  g.apply(&u, &u, 0.0);
  const Vec2 y(0.4, -0.25);
  REQUIRE(g.hold(PlantMode::kHoldSupervisor, y));
  const Vec2 expected = hold_command(y);
  REQUIRE_FALSE(expected.isApprox(u));
  CHECK(g.hold_law().posture_rad() == y);

  const auto a = g.apply(&u, &u, 0.001);  // the controller's command while held
  CHECK(a.held);
  CHECK(a.u == expected);
  CHECK(a.u_s == expected);
  const auto b = g.apply(nullptr, nullptr, 0.002);
  CHECK(b.u == expected);
  CHECK(g.state().commands_held == 2);

  // A later hold request does not move the held posture.
  CHECK_FALSE(g.hold(PlantMode::kHoldSupervisor, Vec2(1.0, 1.0)));
  CHECK(g.apply(nullptr, nullptr, 0.003).u == expected);
  CHECK(g.state().holds_entered == 1);
}

TEST_CASE("plant guard: a supervisor HOLD takes a deadline hold over and is not downgraded", "[loop][plant_guard]") {
  PlantGuard g(config());
  g.reset(0.0);
  const Vec2 y(0.2, 0.1);
  REQUIRE(g.hold(PlantMode::kHoldCommandDeadline, y));
  CHECK_FALSE(g.hold(PlantMode::kHoldCommandDeadline, y));  // already in that mode
  REQUIRE(g.hold(PlantMode::kHoldSupervisor, Vec2(0.9, 0.9)));
  CHECK(g.mode() == PlantMode::kHoldSupervisor);
  CHECK(g.hold_law().posture_rad() == y);  // the same hold: not re-engaged
  CHECK(g.state().holds_entered == 1);
  CHECK_FALSE(g.hold(PlantMode::kHoldCommandDeadline, y));
  CHECK(g.mode() == PlantMode::kHoldSupervisor);
  CHECK_FALSE(g.hold(PlantMode::kRun, y));  // kRun is not a hold
  CHECK(g.holding());
}

TEST_CASE("plant guard: RESUME runs on the controller again, restarts the deadline, falls back to the hold command",
          "[loop][plant_guard]") {
  PlantGuard g(config(0.05));
  g.reset(0.0);
  CHECK_FALSE(g.resume(0.0));  // not held: nothing to resume
  const Vec2 before(5.0, 5.0);
  g.apply(&before, &before, 0.0);
  const Vec2 y(0.1, 0.2);
  g.hold(PlantMode::kHoldCommandDeadline, y);
  REQUIRE(g.resume(2.0));
  CHECK(g.mode() == PlantMode::kRun);
  CHECK_FALSE(g.deadline_expired(2.049));
  CHECK(g.deadline_expired(2.051));
  // No command at the first step after RESUME: the hold command, not the pre-hold one.
  const auto a = g.apply(nullptr, nullptr, 2.001);
  CHECK(a.held);
  CHECK(a.u == hold_command(y));
  const Vec2 u(-1.0, 2.0);
  const auto b = g.apply(&u, &u, 2.002);
  CHECK_FALSE(b.held);
  CHECK(b.u == u);
  // A second hold engages at the new posture.
  const Vec2 y2(-0.3, 0.5);
  REQUIRE(g.hold(PlantMode::kHoldSupervisor, y2));
  CHECK(g.apply(nullptr, nullptr, 2.003).u == hold_command(y2));
  CHECK(g.state().holds_entered == 2);
}

TEST_CASE("plant guard: reset runs again with no fallback", "[loop][plant_guard]") {
  PlantGuard g(config());
  g.reset(0.0);
  g.hold(PlantMode::kHoldSupervisor, Vec2(0.5, 0.5));
  g.reset(3.0);
  CHECK(g.mode() == PlantMode::kRun);
  CHECK(g.state().holds_entered == 0);
  CHECK(g.apply(nullptr, nullptr, 3.0).u == Vec2::Zero());
}

TEST_CASE("plant guard: a bad configuration names its key", "[loop][plant_guard]") {
  PlantGuardConfig c = config();
  c.command_deadline_s = 0.0;
  CHECK_THROWS_WITH(PlantGuard(c), Catch::Contains("plant_guard.command_deadline_s"));
  c.command_deadline_s = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(PlantGuard(c), ConfigError);
  c = config();
  c.u_max_nm(1) = -1.0;
  CHECK_THROWS_WITH(PlantGuard(c), Catch::Contains("plant_guard.u_max_nm"));
  c = config(std::numeric_limits<double>::infinity());  // never: allowed
  CHECK_NOTHROW(PlantGuard(c));
}
