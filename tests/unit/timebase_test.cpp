// Time-base generator (eqs. 29–30): cross-checks of ρ₁ against quadrature of ρ,
// the blow-up at t0 + T_p, clipping, hold/release and validation.

#include "core/timebase/time_base.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

using ptsurg::core::ConfigError;
using ptsurg::core::timebase::AfterWindow;
using ptsurg::core::timebase::TimeBaseConfig;
using ptsurg::core::timebase::TimeBaseGenerator;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Composite Simpson with 20000 panels on a smooth integrand far from the pole.
constexpr double kQuadratureRelTol = 1e-9;
/// log1p/exp form of (29) against the direct pow() form.
constexpr double kFormRelTol = 1e-12;

double simpson(const TimeBaseGenerator& g, double a, double b, int panels) {
  const double h = (b - a) / panels;
  double sum = g.rho_unclipped(a) + g.rho_unclipped(b);
  for (int i = 1; i < panels; ++i) sum += (i % 2 ? 4.0 : 2.0) * g.rho_unclipped(a + i * h);
  return sum * h / 3.0;
}

std::string rejected_key(const TimeBaseConfig& c) {
  try {
    c.validate("observer.timebase");
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "<accepted>";
}

TimeBaseConfig config(double tp, double k, double exponent, double rho_max, AfterWindow after) {
  TimeBaseConfig c;
  c.tp_s = tp;
  c.k_rho = k;
  c.exponent = exponent;
  c.rho_max = rho_max;
  c.after_window = after;
  return c;
}

}  // namespace

TEST_CASE("rho stays within [k_rho, rho_max] and finite everywhere", "[timebase]") {
  for (AfterWindow after : {AfterWindow::kHold, AfterWindow::kRelease}) {
    for (double k : {1.0e-10, 0.5, 1.0}) {
      TimeBaseGenerator g(config(1.5, k, 3.0, 50.0, after));
      g.restart(2.0);
      for (int i = 0; i <= 6000; ++i) {
        const double t = -1.0 + i * 1.0e-3;  // before, in and after the window [2, 3.5)
        const double r = g.rho(t);
        INFO("t = " << t << ", k = " << k);
        REQUIRE(std::isfinite(r));
        REQUIRE(r >= k);
        REQUIRE(r <= 50.0);
        REQUIRE(g.rho_unclipped(t) >= k);  // ≥ k_ρ on [t0, t0 + T_p) and k_ρ before
        REQUIRE_FALSE(std::isnan(g.rho1(t)));
      }
      // Just below the window end: huge but no NaN.
      const double t_last = std::nextafter(3.5, -kInf);
      REQUIRE(g.rho(t_last) == 50.0);
      REQUIRE_FALSE(std::isnan(g.rho_unclipped(t_last)));
      REQUIRE_FALSE(std::isnan(g.rho1(t_last)));
    }
  }
}

TEST_CASE("rho_unclipped is eq. 29", "[timebase]") {
  for (double exponent : {2.0, 2.5, 3.0, 5.0}) {
    const double tp = 2.0, k = 0.7, t0 = 1.0;
    TimeBaseGenerator g(config(tp, k, exponent, 1.0e3, AfterWindow::kHold));
    g.restart(t0);
    for (double t : {1.0, 1.3, 2.0, 2.7, 2.99}) {
      const double direct = k * std::pow(tp / (tp + t0 - t), exponent);
      REQUIRE(g.rho_unclipped(t) == Approx(direct).epsilon(kFormRelTol));
    }
    REQUIRE(g.rho_unclipped(t0) == k);
    REQUIRE(g.rho_unclipped(t0 + tp) == kInf);
    REQUIRE(g.rho_unclipped(t0 + tp + 1.0) == kInf);
  }
}

TEST_CASE("rho1 equals the quadrature of rho_unclipped (eq. 30 vs definition)", "[timebase]") {
  for (double exponent : {2.0, 2.5, 3.0, 5.0}) {
    const double tp = 1.2, k = 0.8, t0 = 0.4;
    TimeBaseGenerator g(config(tp, k, exponent, 1.0e3, AfterWindow::kHold));
    g.restart(t0);
    for (double frac : {0.05, 0.3, 0.6, 0.9}) {
      const double t = t0 + frac * tp;
      INFO("exponent = " << exponent << ", (t - t0)/Tp = " << frac);
      REQUIRE(g.rho1(t) == Approx(simpson(g, t0, t, 20000)).epsilon(kQuadratureRelTol));
    }
    REQUIRE(g.rho1(t0) == 0.0);
  }
}

TEST_CASE("rho1 is accurate near t0 (no cancellation)", "[timebase]") {
  // ρ₁(t0 + ε) = k_ρ ε (1 + ϑ ε / (2 T_p) + …): relative error of k_ρ ε is O(ε).
  TimeBaseGenerator g(config(1.0, 2.0, 3.0, 1.0e3, AfterWindow::kHold));
  g.restart(10.0);
  const double eps = 1.0e-9;
  const double t = 10.0 + eps;
  const double elapsed = t - 10.0;  // the representable ε
  REQUIRE(g.rho1(t) == Approx(2.0 * elapsed).epsilon(1e-8));
}

TEST_CASE("rho1 grows monotonically past any bound as t -> t0 + Tp", "[timebase]") {
  const double tp = 1.0, t0 = 0.5;
  TimeBaseGenerator g(config(tp, 1.0, 2.0, 1.0e3, AfterWindow::kHold));
  g.restart(t0);
  double prev = g.rho1(t0);
  for (int i = 1; i <= 2000; ++i) {  // uniform grid across the window
    const double t = t0 + tp * i / 2001.0;
    const double r1 = g.rho1(t);
    REQUIRE(r1 > prev);
    prev = r1;
  }
  for (int digits = 4; digits <= 14; ++digits) {  // then geometrically to the end
    const double t = t0 + tp * (1.0 - std::pow(10.0, -digits));
    const double r1 = g.rho1(t);
    REQUIRE(r1 > prev);
    prev = r1;
  }
  REQUIRE(prev > 1.0e12);  // ϑ = 2: ρ₁ ≈ k T_p² / (T_p + t0 − t)
  REQUIRE(g.rho1(t0 + tp) == kInf);
  REQUIRE(g.rho1(t0 + tp + 3.0) == kInf);
}

TEST_CASE("rho is clipped at rho_max inside the window", "[timebase]") {
  TimeBaseGenerator g(config(1.0, 1.0, 3.0, 20.0, AfterWindow::kRelease));
  g.restart(0.0);
  // ρ_unclipped = 20 at (1/(1 − t))³ = 20, t* = 1 − 20^(−1/3).
  const double t_star = 1.0 - std::pow(20.0, -1.0 / 3.0);
  REQUIRE(g.rho(t_star - 1e-3) < 20.0);
  REQUIRE(g.rho(t_star - 1e-3) == g.rho_unclipped(t_star - 1e-3));
  REQUIRE(g.rho(t_star + 1e-3) == 20.0);
  REQUIRE(g.rho_unclipped(t_star + 1e-3) > 20.0);
  REQUIRE(g.rho(0.999999) == 20.0);
}

TEST_CASE("hold vs release after the window, k_rho before it", "[timebase]") {
  TimeBaseGenerator hold(config(1.0, 0.5, 3.0, 40.0, AfterWindow::kHold));
  TimeBaseGenerator release(config(1.0, 0.5, 3.0, 40.0, AfterWindow::kRelease));
  for (auto* g : {&hold, &release}) {
    g->restart(3.0);
    REQUIRE(g->rho(2.999) == 0.5);
    REQUIRE(g->rho(-100.0) == 0.5);
    REQUIRE(g->rho1(2.0) == 0.0);
    REQUIRE(g->rho(3.0) == 0.5);
    REQUIRE_FALSE(g->in_window(2.999));
    REQUIRE(g->in_window(3.0));
    REQUIRE_FALSE(g->in_window(4.0));
  }
  for (double t : {4.0, 4.5, 100.0}) {
    REQUIRE(hold.rho(t) == 40.0);
    REQUIRE(release.rho(t) == 0.5);
  }
}

TEST_CASE("restart(t0) moves the window", "[timebase]") {
  constexpr double kShiftTol = 1e-12;  // (t0 + s) − t0 ≠ s in floating point
  const TimeBaseConfig c = config(0.8, 1.0, 3.0, 1.0e3, AfterWindow::kRelease);
  TimeBaseGenerator ref(c);  // t0 = 0
  TimeBaseGenerator g(c);
  g.restart(7.25);
  REQUIRE(g.t0_s() == 7.25);
  for (double s : {0.0, 0.1, 0.4, 0.79}) {
    REQUIRE(g.rho(7.25 + s) == Approx(ref.rho(s)).epsilon(kShiftTol));
    REQUIRE(g.rho1(7.25 + s) == Approx(ref.rho1(s)).margin(kShiftTol).epsilon(kShiftTol));
  }
  // The old window is gone: before the new t0 the generator is idle.
  REQUIRE(g.rho(0.4) == 1.0);
  REQUIRE(g.rho(8.05) == 1.0);  // released after 7.25 + 0.8
  g.restart(20.0);
  REQUIRE(g.rho(20.4) == Approx(ref.rho(0.4)).epsilon(kShiftTol));
}

TEST_CASE("TimeBaseConfig::validate names the offending key", "[timebase][validate]") {
  const TimeBaseConfig ok = config(1.0, 1.0, 3.0, 1.0e3, AfterWindow::kHold);
  REQUIRE(rejected_key(ok) == "<accepted>");
  REQUIRE(rejected_key(config(1.0, 1.0, 2.0, 1.0, AfterWindow::kRelease)) == "<accepted>");

  auto with = [&](auto mutate) {
    TimeBaseConfig c = ok;
    mutate(c);
    return rejected_key(c);
  };
  CHECK(with([](TimeBaseConfig& c) { c.tp_s = 0.0; }) == "observer.timebase.tp_s");
  CHECK(with([](TimeBaseConfig& c) { c.tp_s = -1.0; }) == "observer.timebase.tp_s");
  CHECK(with([](TimeBaseConfig& c) { c.tp_s = kNaN; }) == "observer.timebase.tp_s");
  CHECK(with([](TimeBaseConfig& c) { c.tp_s = kInf; }) == "observer.timebase.tp_s");
  CHECK(with([](TimeBaseConfig& c) { c.k_rho = 0.0; }) == "observer.timebase.k_rho");
  CHECK(with([](TimeBaseConfig& c) { c.k_rho = kNaN; }) == "observer.timebase.k_rho");
  CHECK(with([](TimeBaseConfig& c) { c.exponent = 1.999; }) == "observer.timebase.exponent");
  CHECK(with([](TimeBaseConfig& c) { c.exponent = kNaN; }) == "observer.timebase.exponent");
  CHECK(with([](TimeBaseConfig& c) { c.exponent = kInf; }) == "observer.timebase.exponent");
  CHECK(with([](TimeBaseConfig& c) { c.rho_max = 0.5; }) == "observer.timebase.rho_max");
  CHECK(with([](TimeBaseConfig& c) { c.rho_max = kNaN; }) == "observer.timebase.rho_max");
  CHECK(with([](TimeBaseConfig& c) { c.rho_max = kInf; }) == "observer.timebase.rho_max");

  TimeBaseConfig bad = ok;
  bad.exponent = 1.5;
  REQUIRE_THROWS_AS(TimeBaseGenerator(bad), ConfigError);
}
