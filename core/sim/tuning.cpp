#include "core/sim/tuning.hpp"

#include "core/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ptsurg::core::sim {

using controller::ControllerKind;

void TuneOptions::validate() const {
  if (kind == ControllerKind::kPtftc)
    throw ConfigError("--controller", "only the baselines are tuned: smc or pid (got ptftc)");
  if (budget < 2 || budget > 100000)
    throw ConfigError("--budget", "must be an integer in [2, 100000] (got " + std::to_string(budget) + ")");
  check::non_negative("--effort-weight", effort_weight);
  check::positive("divergence_penalty", divergence_penalty);
  check::positive("initial_log_step", initial_log_step);
  check::positive("min_log_step", min_log_step);
}

std::vector<TuneParam> tune_parameters(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kPid:
      return {{"controller.pid.kp", 1.0, 1.0e5}, {"controller.pid.ki", 0.1, 1.0e5},
              {"controller.pid.kd", 0.1, 1.0e3}};
    case ControllerKind::kSmc:
      return {{"controller.smc.lambda", 0.5, 1.0e3}, {"controller.smc.eta", 0.5, 1.0e4},
              {"controller.smc.phi", 0.01, 100.0}};
    case ControllerKind::kPtftc: break;
  }
  throw ConfigError("--controller", "only the baselines are tuned: smc or pid");
}

namespace {

double& gain_ref(Scenario& s, ControllerKind kind, std::size_t i) {
  if (kind == ControllerKind::kPid) {
    double* g[] = {&s.pid.kp, &s.pid.ki, &s.pid.kd};
    return *g[std::min<std::size_t>(i, 2)];
  }
  double* g[] = {&s.smc.lambda, &s.smc.eta, &s.smc.phi};
  return *g[std::min<std::size_t>(i, 2)];
}

}  // namespace

double get_gain(const Scenario& s, ControllerKind kind, std::size_t i) {
  return gain_ref(const_cast<Scenario&>(s), kind, i);
}

void set_gain(Scenario& s, ControllerKind kind, std::size_t i, double value) {
  gain_ref(s, kind, i) = value;
}

double objective_of(const Metrics& m, const TuneOptions& o) {
  if (m.diverged)
    return std::isnan(m.diverged_at_s) || m.duration_s <= 0.0
               ? 2.0 * o.divergence_penalty
               : o.divergence_penalty * (2.0 - std::clamp(m.diverged_at_s / m.duration_s, 0.0, 1.0));
  const double t = static_cast<double>(m.steps) * m.dt_s;
  return m.tracking_rms_rad.squaredNorm() * t + o.effort_weight * m.integral_u2;
}

Objective evaluate_objective(const Scenario& scenario, const TuneOptions& o) {
  Scenario s = scenario;
  s.controller = o.kind;
  s.safety.enabled = false;  // the supervisor does not act on the loop in sim; skip its cost
  Objective j;
  try {
    const SimResult r = simulate(s);
    const Metrics& m = r.metrics;
    if (m.diverged) {
      j.diverged = true;
      j.diverged_reason = m.diverged_reason;
      j.ise = j.integral_u2 = std::numeric_limits<double>::quiet_NaN();
      j.j = objective_of(m, o);
      return j;
    }
    const double t = static_cast<double>(m.steps) * s.sim.dt_s;
    j.ise = m.tracking_rms_rad.squaredNorm() * t;
    j.integral_u2 = m.integral_u2;
    j.j = objective_of(m, o);
  } catch (const SimulationDiverged& e) {
    j.diverged = true;
    j.diverged_reason = e.what();
    j.ise = j.integral_u2 = std::numeric_limits<double>::quiet_NaN();
    j.j = 2.0 * o.divergence_penalty;
  }
  return j;
}

TuneResult tune(const Scenario& scenario, const TuneOptions& o) {
  o.validate();
  scenario.validate();
  TuneResult res;
  res.params = tune_parameters(o.kind);
  const std::size_t n = res.params.size();
  Scenario s = scenario;
  std::vector<double> x(n);  // log gains
  for (std::size_t i = 0; i < n; ++i) {
    const double g = std::clamp(get_gain(s, o.kind, i), res.params[i].lo, res.params[i].hi);
    set_gain(s, o.kind, i, g);
    res.start.push_back(get_gain(scenario, o.kind, i));
    x[i] = std::log(g);
  }
  res.start_objective = evaluate_objective(scenario, o);
  res.evaluations = 1;
  Objective best = res.start_objective;
  if (s.pid.kp != scenario.pid.kp || s.pid.ki != scenario.pid.ki || s.pid.kd != scenario.pid.kd ||
      s.smc.lambda != scenario.smc.lambda || s.smc.eta != scenario.smc.eta || s.smc.phi != scenario.smc.phi) {
    best = evaluate_objective(s, o);  // the start clamped into the bounds
    ++res.evaluations;
  }

  double step = o.initial_log_step;
  while (res.evaluations < o.budget && step >= o.min_log_step) {
    bool improved = false;
    for (std::size_t i = 0; i < n && res.evaluations < o.budget; ++i) {
      for (const double dir : {+1.0, -1.0}) {
        if (res.evaluations >= o.budget) break;
        const double xi = std::clamp(x[i] + dir * step, std::log(res.params[i].lo), std::log(res.params[i].hi));
        if (xi == x[i]) continue;
        Scenario trial = s;
        set_gain(trial, o.kind, i, std::exp(xi));
        const Objective j = evaluate_objective(trial, o);
        ++res.evaluations;
        if (j.j < best.j) {
          best = j;
          x[i] = xi;
          s = trial;
          improved = true;
          break;
        }
      }
    }
    if (!improved) step *= 0.5;
  }
  for (std::size_t i = 0; i < n; ++i) res.best.push_back(get_gain(s, o.kind, i));
  res.best_objective = best;
  // The start itself may be best (nothing improved): then report it unclamped.
  if (!(best.j < res.start_objective.j)) {
    res.best = res.start;
    res.best_objective = res.start_objective;
  }
  return res;
}

}  // namespace ptsurg::core::sim
