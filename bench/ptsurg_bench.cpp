// ptsurg_bench: per-step cost of the control blocks and of a whole simulated run,
// and the heap allocations made inside a step (target: none).
//
//   build/bench/ptsurg_bench [Google Benchmark flags]   timings (docs/performance.md)
//   build/bench/ptsurg_bench --alloc-check[=N]          allocations in N steps per block
//                                                       (exit 0 if none, 1 otherwise)
//
// Set-up, common to every benchmark: deploy/scenarios/step.yaml is loaded with
// config::load_scenario and the closed loop of core/sim/simulator.cpp (sensor
// channel → observer → PTFTC controller → actuator channel → plant) is run by hand
// until the loop is in its faulted steady state (warmup_steps(): at least
// kMinWarmup_s, and kAfterOnset_s past the latest onset of a non-zero fault, delay
// or disturbance profile), then kRecordSteps more steps are recorded: what each block
// was fed (y, u_s, r, ξ̂, …) and the plant state before each advance. A step
// benchmark copies the warmed-up block and replays the recording cyclically with
// the time still advancing by dt, so the inputs are realistic, differ from one
// iteration to the next, and the block stays in its steady state.

#include "config/scenario_loader.hpp"
#include "tests/support/alloc_counter.hpp"
#include "core/channels/channels.hpp"
#include "core/controller/baseline_controllers.hpp"
#include "core/controller/ptftc_controller.hpp"
#include "core/observer/pt_observer.hpp"
#include "core/sim/plant.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/simulator.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef PTSURG_SOURCE_DIR
#error "PTSURG_SOURCE_DIR (the repository root) must be defined by the build"
#endif

namespace ptsurg::bench {

namespace {

using core::Vec2;
using core::Vec4;
namespace ch = core::channels;
namespace ctl = core::controller;
namespace obs = core::observer;
namespace sim = core::sim;

constexpr const char* kScenarioPath = PTSURG_SOURCE_DIR "/deploy/scenarios/step.yaml";
constexpr double kMinWarmup_s = 3.0;         // past the first T_p = 1 s window of ρ and ρ_o
constexpr double kAfterOnset_s = 1.0;        // … and this long after the last channel onset
constexpr std::size_t kRecordSteps = 1024;  // power of two: index = i & (kRecordSteps − 1)
constexpr std::size_t kRecordMask = kRecordSteps - 1;

// ---------------------------------------------------------------------------
// Allocation counting.

using support::AllocCounts;
using AllocScope = support::AllocScope;

void set_alloc_counters(benchmark::State& state, const AllocCounts& c) {
  state.counters["allocs"] = benchmark::Counter(static_cast<double>(c.total()));
  state.counters["allocs_per_step"] =
      benchmark::Counter(static_cast<double>(c.total()), benchmark::Counter::kAvgIterations);
}

// ---------------------------------------------------------------------------
// The closed loop, warmed up and recorded.

const sim::Scenario& scenario() {
  static const sim::Scenario s = config::load_scenario(kScenarioPath);
  return s;
}

/// What every block saw in one closed-loop step.
struct Sample {
  obs::ObserverInput obs_in;
  ctl::ControlInput ctrl_in;  ///< with the observer's ξ̂, ξ̂_fs, f̂_a, e_y filled in
  Vec2 theta_rad = Vec2::Zero();          ///< plant state before the advance
  Vec2 theta_dot_rad_s = Vec2::Zero();
  Vec2 u_nm = Vec2::Zero();               ///< command pushed into the actuator channel
};

/// The loop of core/sim/simulator.cpp (steps 1–4), without the trace row. The
/// observer is driven with u_s,k−1, the controller's saturated command (the
/// "commanded" observer input of step.yaml).
struct Loop {
  explicit Loop(const sim::Scenario& sc)
      : s(&sc),
        dt_s(sc.sim.dt_s),
        plant(sc.plant_params(), sc.sim.plant_substeps),
        actuator(sc.channels, sc.sim.dt_s),
        sensor(sc.channels, sc.sim.dt_s, sc.initial_theta_rad),
        observer(sc.observer, sc.robot),
        controller(sc.ptftc, sc.robot, sc.channels.u_max_nm),
        events(sc.reference.event_times()) {
    plant.reset(sc.initial_theta_rad, sc.initial_theta_dot_rad_s);
  }

  double time_s() const { return static_cast<double>(k) * dt_s; }

  /// One control step; `out` (if given) receives what each block was fed.
  void step(Sample* out = nullptr) {
    const double t = time_s();
    sensor.push_truth(t, plant.theta_rad());
    const Vec2 y = sensor.measure(t);
    if (k == 0) {
      observer.reset(t, y);
      controller.reset(t, y);
    }
    while (next_event < events.size() && events[next_event] <= t + 0.5 * dt_s) {
      controller.on_event(t);
      ++next_event;
    }
    const obs::ObserverInput oin{t, y, u_s_prev};
    const obs::ObserverOutput& o = observer.step(oin, k == 0 ? 0.0 : dt_s);
    ctl::ControlInput in;
    in.t_s = t;
    in.r_rad = s->reference.value(t);
    in.r_dot_rad_s = s->reference.velocity(t);
    in.r_ddot_rad_s2 = s->reference.acceleration(t);
    in.y_rad = y;
    in.xi_hat = o.xi_hat;
    in.fs_hat = o.fs_hat;
    in.fa_hat = o.fa_hat;
    in.e_y = o.e_y;
    const ctl::ControlOutput& c = controller.step(in, dt_s);
    actuator.push_command(t, c.u_nm);
    if (out != nullptr) *out = Sample{oin, in, plant.theta_rad(), plant.theta_dot_rad_s(), c.u_nm};
    plant.advance(actuator, t, dt_s);
    u_s_prev = c.u_s_nm;
    ++k;
  }

  const sim::Scenario* s;
  double dt_s;
  long k = 0;
  sim::Plant plant;
  ch::ActuatorChannel actuator;
  ch::SensorChannel sensor;
  obs::PtObserver observer;
  ctl::PtftcController controller;
  std::vector<double> events;
  std::size_t next_event = 0;
  Vec2 u_s_prev = Vec2::Zero();
};

/// Steps to run before recording: see the file comment.
long warmup_steps(const sim::Scenario& sc) {
  double t_s = kMinWarmup_s;
  const ch::ChannelsConfig& c = sc.channels;
  for (const ch::Profile2* p2 : {&c.actuator_fault_nm, &c.sensor_fault_rad, &c.input_delay_s,
                                 &c.output_delay_s, &c.disturbance_nm})
    for (const ch::Profile& p : *p2)
      if (!p.is_zero()) t_s = std::max(t_s, p.onset_s + kAfterOnset_s);
  const double record_s = static_cast<double>(kRecordSteps) * sc.sim.dt_s;
  t_s = std::min(t_s, sc.sim.duration_s - record_s);  // stay within the scenario
  return std::max(0L, std::lround(t_s / sc.sim.dt_s));
}

struct Warm {
  Loop loop;                    ///< state after kWarmupSteps + kRecordSteps steps
  ctl::SmcController smc;       ///< fed the recorded y and r
  std::vector<Sample> samples;  ///< kRecordSteps recorded steps
  double t_next_s = 0.0;        ///< time of the next step after the recording
  long warmup_steps = 0;        ///< closed-loop steps before the recording
};

Warm make_warm() {
  const sim::Scenario& sc = scenario();
  Warm w{Loop(sc), ctl::SmcController(sc.smc, sc.robot, sc.channels.u_max_nm), {}, 0.0,
         warmup_steps(sc)};
  for (long i = 0; i < w.warmup_steps; ++i) w.loop.step();
  w.samples.resize(kRecordSteps);
  for (Sample& smp : w.samples) w.loop.step(&smp);
  w.smc.reset(w.samples.front().ctrl_in.t_s, w.samples.front().ctrl_in.y_rad);
  for (const Sample& smp : w.samples) w.smc.step(smp.ctrl_in, w.loop.dt_s);
  w.t_next_s = w.loop.time_s();
  if (!w.loop.plant.theta_rad().allFinite())
    throw std::runtime_error("warm-up diverged: the plant state is not finite");
  return w;
}

const Warm& warm() {
  static const Warm w = make_warm();
  return w;
}

// ---------------------------------------------------------------------------
// The step of each block, as benchmarked and as allocation-checked. `i` counts
// steps after the recording: sample i mod kRecordSteps, time t_next + i·dt.

struct Blocks {
  Blocks() : w(warm()), loop(w.loop), smc(w.smc), dt_s(w.loop.dt_s), t0_s(w.t_next_s) {}

  double t(long i) const { return t0_s + static_cast<double>(i) * dt_s; }
  const Sample& sample(long i) const { return w.samples[static_cast<std::size_t>(i) & kRecordMask]; }

  void observer_step(long i) {
    obs::ObserverInput in = sample(i).obs_in;
    in.t_s = t(i);
    const obs::ObserverOutput& o = loop.observer.step(in, dt_s);
    benchmark::DoNotOptimize(o.xi_hat);
    benchmark::DoNotOptimize(o.e_y);
  }
  void controller_step(long i) {
    ctl::ControlInput in = sample(i).ctrl_in;
    in.t_s = t(i);
    const ctl::ControlOutput& c = loop.controller.step(in, dt_s);
    benchmark::DoNotOptimize(c.u_s_nm);
  }
  void observer_controller_step(long i) {
    const Sample& smp = sample(i);
    obs::ObserverInput oin = smp.obs_in;
    oin.t_s = t(i);
    const obs::ObserverOutput& o = loop.observer.step(oin, dt_s);
    ctl::ControlInput in = smp.ctrl_in;
    in.t_s = oin.t_s;
    in.xi_hat = o.xi_hat;
    in.fs_hat = o.fs_hat;
    in.fa_hat = o.fa_hat;
    in.e_y = o.e_y;
    const ctl::ControlOutput& c = loop.controller.step(in, dt_s);
    benchmark::DoNotOptimize(c.u_s_nm);
  }
  /// The plant is put back on the recorded trajectory each step, so its state
  /// stays realistic while it is driven by the replayed commands.
  void plant_step(long i) {
    const Sample& smp = sample(i);
    const double ti = t(i);
    loop.plant.reset(smp.theta_rad, smp.theta_dot_rad_s);
    loop.actuator.push_command(ti, smp.u_nm);
    loop.plant.advance(loop.actuator, ti, dt_s);
    benchmark::DoNotOptimize(loop.plant.theta_rad());
    benchmark::DoNotOptimize(loop.plant.theta_dot_rad_s());
  }
  void smc_step(long i) {
    ctl::ControlInput in = sample(i).ctrl_in;
    in.t_s = t(i);
    const ctl::ControlOutput& c = smc.step(in, dt_s);
    benchmark::DoNotOptimize(c.u_s_nm);
  }
  /// Sensor channel, observer, controller, actuator channel and plant, closed loop
  /// (continues the warmed-up run; reference events at 10 s and 20 s included).
  void closed_loop_step(long /*i*/) {
    loop.step();
    benchmark::DoNotOptimize(loop.plant.theta_rad());
  }

  const Warm& w;
  Loop loop;
  ctl::SmcController smc;
  double dt_s;
  double t0_s;
};

using StepFn = void (Blocks::*)(long);

void run_step_benchmark(benchmark::State& state, StepFn fn) {
  Blocks b;
  long i = 0;
  AllocScope scope;
  for (auto _ : state) {
    (b.*fn)(i);
    ++i;
    benchmark::ClobberMemory();
  }
  const AllocCounts counts = scope.stop();
  set_alloc_counters(state, counts);
}

void BM_ObserverStep(benchmark::State& state) { run_step_benchmark(state, &Blocks::observer_step); }
void BM_PtftcControllerStep(benchmark::State& state) {
  run_step_benchmark(state, &Blocks::controller_step);
}
void BM_ObserverPlusControllerStep(benchmark::State& state) {
  run_step_benchmark(state, &Blocks::observer_controller_step);
}
void BM_PlantAdvance(benchmark::State& state) { run_step_benchmark(state, &Blocks::plant_step); }
void BM_SmcStep(benchmark::State& state) { run_step_benchmark(state, &Blocks::smc_step); }
void BM_ClosedLoopStep(benchmark::State& state) {
  run_step_benchmark(state, &Blocks::closed_loop_step);
}

/// One whole simulate() of step.yaml (30 s at 1 kHz, trace and metrics included).
void BM_Simulate(benchmark::State& state) {
  const sim::Scenario& sc = scenario();
  const double steps = static_cast<double>(std::lround(sc.sim.duration_s / sc.sim.dt_s));
  for (auto _ : state) {
    sim::SimResult r = sim::simulate(sc);
    benchmark::DoNotOptimize(r);
    benchmark::ClobberMemory();
  }
  const double n = static_cast<double>(state.iterations());
  // Rates are per wall second (UseRealTime): steps/s, simulated s per wall s, wall s per step.
  state.counters["steps_per_s"] = benchmark::Counter(steps * n, benchmark::Counter::kIsRate);
  state.counters["real_time_factor"] =
      benchmark::Counter(sc.sim.duration_s * n, benchmark::Counter::kIsRate);
  state.counters["s_per_step"] = benchmark::Counter(
      steps * n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_ObserverStep);
BENCHMARK(BM_PtftcControllerStep);
BENCHMARK(BM_ObserverPlusControllerStep);
BENCHMARK(BM_PlantAdvance);
BENCHMARK(BM_SmcStep);
BENCHMARK(BM_ClosedLoopStep);
BENCHMARK(BM_Simulate)->Unit(benchmark::kMillisecond)->UseRealTime();

// ---------------------------------------------------------------------------
// --alloc-check[=N]

int run_alloc_check(long n) {
  struct Check {
    const char* name;
    StepFn fn;
  };
  const Check checks[] = {
      {"PtObserver::step", &Blocks::observer_step},
      {"PtftcController::step", &Blocks::controller_step},
      {"observer + controller step", &Blocks::observer_controller_step},
      {"ActuatorChannel::push_command + Plant::advance", &Blocks::plant_step},
      {"SmcController::step", &Blocks::smc_step},
      {"closed-loop step (sensor, observer, ctrl, actuator, plant)", &Blocks::closed_loop_step},
  };
  {  // the counter itself: one operator new and one malloc must be seen as such
    AllocScope scope;
    int* p = new int(1);
    benchmark::DoNotOptimize(p);
    delete p;
    void* m = std::malloc(8);
    benchmark::DoNotOptimize(m);
    std::free(m);
    const AllocCounts c = scope.stop();
    if (c.news != 1 || c.mallocs != 1) {
      std::printf("allocation counter self-test failed: %ld new, %ld malloc (expected 1, 1)\n",
                  c.news, c.mallocs);
      return 1;
    }
    std::printf("allocation counter self-test: 1 new, 1 malloc seen (ok)\n");
  }
  const Warm& w = warm();
  std::printf("allocation check: %s, warm-up %ld steps + %zu recorded, then %ld steps per block\n",
              kScenarioPath, w.warmup_steps, kRecordSteps, n);
  std::printf("  (t = %.3f s at the start of each check)\n", w.t_next_s);
  std::printf("%-60s %12s %12s\n", "block", "operator new", "malloc");
  long total = 0;
  for (const Check& c : checks) {
    Blocks b;  // copies allocate: outside the counted scope
    AllocScope scope;
    for (long i = 0; i < n; ++i) (b.*c.fn)(i);
    const AllocCounts counts = scope.stop();
    std::printf("%-60s %12ld %12ld\n", c.name, counts.news, counts.mallocs);
    total += counts.total();
  }
  std::printf("%s: %ld allocation(s) in the steps (target 0)\n", total == 0 ? "PASS" : "FAIL", total);
  if (total != 0)
    std::printf("to locate: gdb --args <this program> --alloc-check=1, then "
                "break ptsurg_alloc_hit, ignore 1 2 (the self-test), run, bt\n");
  return total == 0 ? 0 : 1;
}

}  // namespace
}  // namespace ptsurg::bench

int main(int argc, char** argv) {
  try {
    for (int a = 1; a < argc; ++a) {
      const std::string arg = argv[a];
      if (arg == "--alloc-check") return ptsurg::bench::run_alloc_check(10000);
      if (arg.rfind("--alloc-check=", 0) == 0) {
        const long n = std::strtol(arg.c_str() + 14, nullptr, 10);
        if (n <= 0) {
          std::fprintf(stderr, "--alloc-check=N: N must be a positive integer (got '%s')\n",
                       arg.c_str() + 14);
          return 2;
        }
        return ptsurg::bench::run_alloc_check(n);
      }
    }
    // Load and warm up before any timing, so a bad scenario fails here, once.
    const ptsurg::bench::Warm& w = ptsurg::bench::warm();
    benchmark::AddCustomContext("scenario", ptsurg::bench::kScenarioPath);
    benchmark::AddCustomContext("warmup_steps", std::to_string(w.warmup_steps));
    benchmark::AddCustomContext("replay_from_t_s", std::to_string(w.t_next_s));
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ptsurg_bench: %s\n", e.what());
    return 2;
  }
}
