#pragma once
// `ptsurg tune`: one automatic gain-tuning procedure for the baselines, the same
// for every controller and every scenario (docs/control-design.md §6).
//
// Objective (lower is better), of one closed-loop run of the scenario as given —
// its own faults, delays, saturation, disturbance and model error:
//
//   J = ∫₀ᵀ ‖θ(t) − r(t)‖² dt  +  w_u ∫₀ᵀ ‖u_s(t)‖² dt        (true tracking error, ISE)
//   J = P · (2 − t_div / T)     if the run diverged (Metrics::diverged) at t_div,
//   J = 2 P                     if the loop went non-finite (SimulationDiverged),
//
// so every diverged run is worse than every run that stayed in range (P ≫ any J of
// a stable run), and a later divergence is less bad than an earlier one.
//
// Search: coordinate search in log-gain space inside fixed bounds (TuneParam),
// from the scenario's gains (clamped into the bounds): for each gain in turn try
// ×e^{±s}; take the first improvement; after a pass without one, halve s; stop
// after `budget` simulations (the start counts as one) or when s < min_log_step.
// Deterministic: the same scenario and options give the same gains.

#include "core/sim/metrics.hpp"
#include "core/sim/scenario.hpp"

#include <string>
#include <vector>

namespace ptsurg::core::sim {

struct TuneOptions {
  controller::ControllerKind kind = controller::ControllerKind::kPid;  ///< smc or pid
  int budget = 40;                       ///< simulations, the start included; >= 2
  double effort_weight = 1.0e-5;         ///< w_u, rad² per (N·m)²
  double divergence_penalty = 1.0e3;     ///< P, rad²·s
  double initial_log_step = 0.6931471805599453;  ///< s at the start: factor 2
  double min_log_step = 0.01;            ///< stop when s falls below (factor 1.01)
  void validate() const;                 ///< throws ConfigError naming the option
};

/// One tuned gain: the scenario key it sets and its bounds (both > 0).
struct TuneParam {
  std::string key;  ///< "controller.pid.kp", …
  double lo, hi;
};

/// The gains tuned for `kind` and their bounds: pid → kp, ki, kd; smc → lambda, eta, phi.
/// Throws ConfigError for ptftc (not tuned by this procedure).
std::vector<TuneParam> tune_parameters(controller::ControllerKind kind);

/// Reads / writes gain `i` of tune_parameters(kind) in a scenario.
double get_gain(const Scenario& s, controller::ControllerKind kind, std::size_t i);
void set_gain(Scenario& s, controller::ControllerKind kind, std::size_t i, double value);

struct Objective {
  double j = 0.0;            ///< the objective above
  double ise = 0.0;          ///< ∫‖θ − r‖² dt (NaN if diverged)
  double integral_u2 = 0.0;  ///< ∫‖u_s‖² dt (NaN if diverged)
  bool diverged = false;
  std::string diverged_reason;
};

/// J of a finished run's metrics (the same formula; `ptsurg compare` prints it for
/// every controller, ptftc included, so the tuned baselines are scored as ptftc is).
double objective_of(const Metrics& metrics, const TuneOptions& options);

/// Runs `scenario` with options.kind and scores it.
Objective evaluate_objective(const Scenario& scenario, const TuneOptions& options);

struct TuneResult {
  std::vector<TuneParam> params;
  std::vector<double> start, best;  ///< gains, in params order
  Objective start_objective, best_objective;
  int evaluations = 0;
};

TuneResult tune(const Scenario& scenario, const TuneOptions& options);

}  // namespace ptsurg::core::sim
