#include "services/launcher/launcher.hpp"

#include "core/controller/controller_config.hpp"
#include "core/sim/simulator.hpp"
#include "services/common/dds_types.hpp"
#include "services/launcher/child_process.hpp"
#include "services/launcher/recorder.hpp"
#include "services/launcher/shm_cleanup.hpp"
#include "safety_journal/alarm_journal.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#ifndef PTSURG_SERVICE_BIN_DIR
#define PTSURG_SERVICE_BIN_DIR ""
#endif

namespace ptsurg::services::launcher {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using core::Vec2;

const std::vector<std::string>& service_names() {
  static const std::vector<std::string> names{"plant", "estimator", "controller", "supervisor"};
  return names;
}

fs::path find_service_dir() {
  auto has_services = [](const fs::path& d) {
    std::error_code ec;
    return !d.empty() && fs::is_regular_file(d / "ptsurg-plant", ec);
  };
  if (const char* env = std::getenv("PTSURG_SERVICE_DIR"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& d : {exe.parent_path(), exe.parent_path() / "services" / "bin",
                              exe.parent_path().parent_path() / "services" / "bin"})
      if (has_services(d)) return d;
  }
  return PTSURG_SERVICE_BIN_DIR;
}

namespace {

bool ready_state(idl::ServiceState s) {
  return s == idl::SERVICE_STATE_READY || s == idl::SERVICE_STATE_RUNNING;
}

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

/// Sends SIGTERM to every process still running, waits `grace`, SIGKILLs the rest.
void stop_all(std::vector<ChildProcess>& children, std::chrono::milliseconds grace) {
  for (auto& c : children)
    if (!c.poll()) ::kill(c.pid(), SIGTERM);
  const auto until = Clock::now() + grace;
  for (auto& c : children) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
    c.wait_for(std::max(left, std::chrono::milliseconds(0)));
  }
  for (auto& c : children) c.stop(std::chrono::milliseconds(0));
}

/// Everything a failed or finished run must undo, in order: the services, the
/// recorder's participant, the shared-memory files killed processes left.
struct RunGuard {
  std::vector<ChildProcess>& children;
  std::unique_ptr<Recorder>& recorder;
  std::chrono::milliseconds grace;
  int domain_id = 0;
  std::size_t shm_removed = 0;
  bool done = false;

  void finish() {
    if (done) return;
    done = true;
    stop_all(children, grace);
    if (recorder) recorder->stop();
    // Lock files of just-killed processes are young: do not wait for the age guard.
    shm_removed = clean_zombie_shm("/dev/shm", std::chrono::seconds(0)).removed.size();
    // Every participant of the run's domain is gone now: ports nobody listens on are orphans.
    shm_removed += clean_orphan_ports(domain_id).size();
  }
  ~RunGuard() {
    try {
      finish();
    } catch (...) {
    }
  }
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, i == 0 ? 0 : i - 1)];
}

RealtimeStats realtime_stats(const Recorder& rec) {
  const StepRecord<idl::GroundTruth>& truths = rec.truths();
  RealtimeStats st;
  std::vector<double> jitter, latency, leg_e, leg_c, leg_p;
  for (std::size_t k = 0; k < truths.samples.size(); ++k) {
    if (!truths.present[k]) continue;
    const auto& g = truths.samples[k];
    ++st.steps;
    if (g.period_missed()) ++st.periods_missed;
    if (g.loop_latency_ns() < 0) {
      ++st.commands_missed;
    } else {
      latency.push_back(1e-3 * static_cast<double>(g.loop_latency_ns()));
      const auto& M = rec.measurements();
      const auto& E = rec.estimates();
      const auto& C = rec.commands();
      if (M.present[k] && E.present[k] && C.present[k] && C.samples[k].stamp().wall_ns() > 0) {
        const double m = static_cast<double>(M.samples[k].stamp().wall_ns());
        const double e = static_cast<double>(E.samples[k].stamp().wall_ns());
        const double c = static_cast<double>(C.samples[k].stamp().wall_ns());
        leg_e.push_back(1e-3 * (e - m));
        leg_c.push_back(1e-3 * (c - e));
        leg_p.push_back(1e-3 * (m + static_cast<double>(g.loop_latency_ns()) - c));
      }
    }
    jitter.push_back(1e-3 * static_cast<double>(g.release_jitter_ns()));
  }
  if (!jitter.empty()) {
    double sum = 0;
    for (double j : jitter) sum += j;
    st.jitter_mean_us = sum / static_cast<double>(jitter.size());
    st.jitter_p99_us = percentile(jitter, 0.99);
    st.jitter_max_us = *std::max_element(jitter.begin(), jitter.end());
  }
  if (!latency.empty()) {
    st.latency_p50_us = percentile(latency, 0.50);
    st.latency_p99_us = percentile(latency, 0.99);
    st.latency_max_us = *std::max_element(latency.begin(), latency.end());
  }
  st.leg_estimator_p50_us = percentile(leg_e, 0.50);
  st.leg_controller_p50_us = percentile(leg_c, 0.50);
  st.leg_plant_p50_us = percentile(leg_p, 0.50);
  return st;
}

/// The trace sample of step k from its four loop samples (core::sim::TraceRowBuilder
/// computes the row from it, as in `ptsurg sim`).
core::sim::TraceSample trace_sample(double t_s, const idl::JointMeasurement& m, const idl::StateEstimate& e,
                                    const idl::ActuatorCommand& c, const idl::GroundTruth& g) {
  core::sim::TraceSample s;
  s.t_s = t_s;
  s.y_rad = to_vec(m.y_rad());
  s.plant_mode = static_cast<int>(m.mode());
  s.observer_active = e.observer_active();
  s.xi_hat = to_vec(e.xi_hat());
  s.fs_hat_rad = to_vec(e.fs_hat_rad());
  s.fa_hat_nm = to_vec(e.fa_hat_nm());
  s.e_y_rad = to_vec(e.e_y_rad());
  s.rho_o = e.rho_o();
  s.r_rad = to_vec(c.r_rad());
  s.u_nm = to_vec(c.u_nm());
  s.u_s_nm = to_vec(c.u_s_nm());
  s.theta_hat_rad = to_vec(c.theta_hat_rad());
  s.theta_dot_hat_rad_s = to_vec(c.theta_dot_hat_rad_s());
  s.delta = to_vec(c.delta());
  s.dnn_output_norm = c.dnn_output_norm();
  s.dnn_weight_norm = c.dnn_weight_norm();
  s.rho = c.rho();
  s.theta_rad = to_vec(g.theta_rad());
  s.theta_dot_rad_s = to_vec(g.theta_dot_rad_s());
  s.f_s_rad = to_vec(g.f_s_rad());
  s.f_a_nm = to_vec(g.f_a_nm());
  s.tau_s = to_vec(g.tau_s());
  s.h_s = to_vec(g.h_s());
  s.force_nm = to_vec(g.force_nm());
  s.tip_m = to_vec(g.tip_m());
  s.command_held = g.command_held();
  return s;
}

core::sim::Trace build_trace(const Recorder& rec, ClockMode clock, std::size_t steps, double dt_s,
                             std::size_t& filled) {
  core::sim::Trace trace(core::sim::trace_columns());
  trace.reserve_rows(steps);
  const core::sim::TraceRowBuilder row_builder(trace.columns());
  std::vector<double> row(trace.cols());
  const auto& M = rec.measurements();
  const auto& E = rec.estimates();
  const auto& C = rec.commands();
  const auto& G = rec.truths();
  const idl::StateEstimate* last_e = nullptr;
  const idl::ActuatorCommand* last_c = nullptr;
  filled = 0;
  const idl::JointMeasurement* last_m = nullptr;
  const idl::GroundTruth* last_g = nullptr;
  for (std::size_t k = 0; k < steps; ++k) {
    if (M.present[k]) last_m = &M.samples[k];
    if (E.present[k]) last_e = &E.samples[k];
    if (C.present[k]) last_c = &C.samples[k];
    if (G.present[k]) last_g = &G.samples[k];
    const bool complete = M.present[k] && E.present[k] && C.present[k] && G.present[k];
    if (!complete) {
      // Lockstep has every step of every topic; realtime may skip one (the estimator
      // or controller took a newer sample), and then the previous one is held.
      const char* missing = !M.present[k] ? "JointMeasurement" : !E.present[k] ? "StateEstimate"
                            : !C.present[k] ? "ActuatorCommand" : "GroundTruth";
      const char* from = !M.present[k] || (!G.present[k] && E.present[k] && C.present[k]) ? "plant"
                         : !E.present[k] ? "estimator" : "controller";
      if (clock == ClockMode::kLockstep || !last_m || !last_e || !last_c || !last_g)
        throw LaunchError(from, fmt::format("step {}: the recorder has no {} (from the {})", k, missing, from));
      ++filled;
    }
    const idl::JointMeasurement& m = *last_m;
    const idl::GroundTruth& g = *last_g;
    row_builder.fill(trace_sample(static_cast<double>(k) * dt_s, m, *last_e, *last_c, g), row);  // t_k as the simulator
    trace.append(row.begin(), row.end());
  }
  return trace;
}

/// The alarms the supervisor service raised in this run, from its journal: rows
/// after `after_seq` (a journal kept across runs holds earlier ones), raises only.
/// They give metrics.json its alarms and each fault's detection latency.
std::vector<core::sim::AlarmRecord> journal_alarms(const fs::path& journal_file, std::int64_t after_seq) {
  std::vector<core::sim::AlarmRecord> alarms;
  std::error_code ec;
  if (!fs::is_regular_file(journal_file, ec)) return alarms;
  journal::AlarmJournal j(journal_file.string());
  for (const auto& r : j.history()) {
    if (r.table != "alarm_transitions" || r.seq <= after_seq || r.event != "raised") continue;
    alarms.push_back({r.t_s, r.onset_s, r.alarm_id, r.code_name, r.channel, r.priority, r.kind, r.message});
  }
  return alarms;
}

/// The last sequence number of an existing journal (0: none).
std::int64_t journal_last_seq(const fs::path& journal_file) {
  std::error_code ec;
  if (!fs::is_regular_file(journal_file, ec)) return 0;
  journal::AlarmJournal j(journal_file.string());
  std::int64_t last = 0;
  for (const auto& r : j.history())
    if (r.table == "alarm_transitions") last = std::max(last, r.seq);
  return last;
}

std::string num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "null"; }

}  // namespace

LaunchResult launch(const core::sim::Scenario& scenario, const LaunchOptions& o) {
  const auto log = make_logger("launcher", "warn");
  auto say = [&](const std::string& line) {
    if (o.on_event) o.on_event(line);
  };
  const std::size_t steps = static_cast<std::size_t>(std::lround(scenario.sim.duration_s / scenario.sim.dt_s));
  if (scenario.sim.command_loss_s(1) > scenario.sim.command_loss_s(0))
    throw LaunchError("", "sim.command_loss_s is a `ptsurg sim` drill; over DDS, lose the commands by stopping "
                          "the controller (docs/safety.md)");
  LaunchResult result;
  result.timing = loop_timing(scenario, o.qos_margin_s);

  const fs::path dir = o.service_dir.empty() ? find_service_dir() : o.service_dir;
  std::map<std::string, fs::path> exes;
  for (const auto& name : o.services) {
    if (std::find(service_names().begin(), service_names().end(), name) == service_names().end())
      throw LaunchError(name, fmt::format("unknown service '{}' (known: {})", name, join(service_names())));
    const fs::path exe = dir / ("ptsurg-" + name);
    if (::access(exe.c_str(), X_OK) != 0)
      throw LaunchError(name, fmt::format("service executable {} not found (set PTSURG_SERVICE_DIR)", exe.string()));
    exes[name] = exe;
  }
  std::error_code ec;
  if (!fs::is_directory(o.log_dir, ec)) throw LaunchError("", "log directory " + o.log_dir.string() + " does not exist");

  const auto security_choice = security::resolve_choice(o.security);
  if (!security_choice) throw LaunchError("", security::no_choice_message());
  TransportOptions recorder_transport = o.transport;
  std::string security_arg = "off";
  if (security_choice->off) {
    say(fmt::format("warning: DDS-Security OFF ({} off): any participant on domain {} can read and command the loop",
                    security_choice->source, o.transport.domain_id));
  } else {
    for (const auto& name : o.services) (void)security::load_credentials(security_choice->dir, name);
    recorder_transport.security = security::load_credentials(security_choice->dir, "launcher");
    security_arg = fs::absolute(security_choice->dir).string();
    say(fmt::format("DDS-Security on: keystore {}", security_arg));
  }
  result.secured = !security_choice->off;

  struct Priority {  // SCHED_FIFO for the recorder while the run lasts, if asked
    bool raised = false;
    ~Priority() {
      sched_param normal{};
      if (raised) sched_setscheduler(0, SCHED_OTHER, &normal);
    }
  } priority;
  if (o.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = o.rt_priority;
    priority.raised = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
    if (!priority.raised)
      say(fmt::format("warning: --rt-priority {}: SCHED_FIFO refused for the recorder", o.rt_priority));
  }

  std::vector<ChildProcess> children;
  const fs::path journal_file = o.journal_file.empty() ? o.log_dir / "alarms.sqlite" : o.journal_file;
  const std::int64_t journal_seq0 = journal_last_seq(journal_file);
  children.reserve(o.services.size());
  std::unique_ptr<Recorder> recorder = std::make_unique<Recorder>(recorder_transport, steps, log);
  RunGuard guard{children, recorder, std::chrono::milliseconds(static_cast<long>(1e3 * o.grace_s)),
                 o.transport.domain_id};

  std::vector<std::string> required;
  for (const auto& name : service_names())
    if (name != "plant") required.push_back(name);
  required.push_back("launcher");

  for (const auto& name : o.services) {
    std::vector<std::string> argv{exes[name].string(), "--config", o.scenario_file};
    for (const auto& s : o.overrides) {
      argv.push_back("--set");
      argv.push_back(s);
    }
    const std::string qos_file = o.transport.qos_file.empty() ? default_qos_file() : o.transport.qos_file;
    for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
             {"--domain", std::to_string(o.transport.domain_id)},
             {"--clock", to_string(o.clock)},
             {"--qos-file", qos_file},
             {"--profile", o.transport.profile},
             {"--qos-margin-s", fmt::format("{}", o.qos_margin_s)},
             {"--startup-timeout-s", fmt::format("{}", o.startup_timeout_s)},
             {"--step-timeout-s", fmt::format("{}", o.step_timeout_s)},
             {"--rt-priority", std::to_string(o.rt_priority)},
             {"--security", security_arg}}) {
      argv.push_back(flag);
      argv.push_back(value);
    }
    for (const auto& peer : o.transport.peers) {
      argv.push_back("--peer");
      argv.push_back(peer);
    }
    if (name == "plant") {
      argv.push_back("--require");
      argv.push_back(join(required, ","));
    }
    if (name == "supervisor") {
      argv.push_back("--report");
      argv.push_back((o.log_dir / "supervisor.json").string());
      argv.push_back("--journal");
      argv.push_back(journal_file.string());
    }
    children.emplace_back(name, argv, o.log_dir / (name + ".log"));
    say(fmt::format("started {} (pid {})", name, children.back().pid()));
  }

  auto check_children = [&](const char* phase, std::uint64_t k) {
    for (auto& c : children) {
      const auto st = c.poll();
      if (!st || st->ok()) continue;
      throw LaunchError(c.name(), fmt::format("{} {} ({}){}; log {}: {}", c.name(),
                                              st->signaled ? "crashed" : "failed", st->describe(),
                                              std::string(phase) == "run" ? fmt::format(" at step {}", k)
                                                                          : " during start-up",
                                              c.log_file().string(), tail_of(c.log_file(), 2)));
    }
  };
  auto check_faults = [&](const std::map<std::string, ServiceSeen>& seen) {
    for (const auto& [name, s] : seen)
      if (s.state == idl::SERVICE_STATE_FAULT && name != "launcher")
        throw LaunchError(name, fmt::format("{} reported a fault: {}", name, s.detail));
  };

  // ---- start-up: every service READY, the recorder matched.
  const auto startup_until = Clock::now() + std::chrono::duration<double>(o.startup_timeout_s);
  for (;;) {
    check_children("start-up", 0);
    const auto seen = recorder->services();
    check_faults(seen);
    std::vector<std::string> absent, not_ready;
    for (const auto& name : service_names()) {
      auto it = seen.find(name);
      if (it == seen.end())
        absent.push_back(name);
      else if (!ready_state(it->second.state))
        not_ready.push_back(fmt::format("{} ({})", name, to_string(it->second.state)));
    }
    const auto unmatched = recorder->unmatched();
    if (absent.empty() && not_ready.empty() && unmatched.empty()) break;
    recorder->tick();
    if (stop_flag().load()) throw LaunchError("", "interrupted during start-up");
    if (Clock::now() >= startup_until) {
      if (!absent.empty())
        throw LaunchError(absent.front(), fmt::format("{} did not appear within {:g} s (domain {})", join(absent),
                                                      o.startup_timeout_s, o.transport.domain_id));
      if (!not_ready.empty())
        throw LaunchError(not_ready.front().substr(0, not_ready.front().find(' ')),
                          fmt::format("not ready within {:g} s: {}", o.startup_timeout_s, join(not_ready)));
      throw LaunchError("", fmt::format("the recorder matched no writer within {:g} s on: {}", o.startup_timeout_s,
                                        join(unmatched)));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  say(fmt::format("all services ready on domain {} ({} clock, {} steps)", o.transport.domain_id, to_string(o.clock),
                  steps));
  recorder->announce(idl::SERVICE_STATE_READY);

  // ---- run: record until the plant has done every step.
  const auto t_start = Clock::now();
  auto last_change = Clock::now();
  RecordProgress last{};
  std::optional<Clock::time_point> plant_done_at;
  const auto stall_limit = std::chrono::duration<double>(o.step_timeout_s + 1.0);
  for (;;) {
    const RecordProgress p = recorder->progress();
    recorder->tick();
    check_children("run", p.truths);
    check_faults(recorder->services());
    if (p.measurements != last.measurements || p.estimates != last.estimates || p.commands != last.commands ||
        p.truths != last.truths) {
      last = p;
      last_change = Clock::now();
    }
    if (p.truths >= steps && !plant_done_at) {
      plant_done_at = Clock::now();
      result.wall_s = std::chrono::duration<double>(*plant_done_at - t_start).count();
    }
    if (p.min() >= steps) break;
    // The services are done (they end after their last step): whatever is missing
    // was skipped (realtime) or lost by the recorder; build_trace decides.
    const auto seen = recorder->services();
    bool all_finished = true;
    for (const auto& name : service_names()) {
      auto it = seen.find(name);
      all_finished = all_finished && it != seen.end() && it->second.state == idl::SERVICE_STATE_FINISHED;
    }
    if (all_finished && Clock::now() - last_change > std::chrono::milliseconds(500)) {
      if (!plant_done_at) result.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
      break;
    }
    if (stop_flag().load()) throw LaunchError("", fmt::format("interrupted at step {}", p.truths));
    if (Clock::now() - last_change > stall_limit) {
      std::string stage = "plant", what = "JointMeasurement";
      if (p.estimates < p.measurements) {
        stage = "estimator";
        what = "StateEstimate";
      } else if (p.commands < p.estimates) {
        stage = "controller";
        what = "ActuatorCommand";
      } else if (p.truths < p.commands) {
        what = "GroundTruth";
      }
      throw LaunchError(stage, fmt::format("the loop stalled at step {}: no {} from the {} for {:g} s", p.truths,
                                           what, stage, o.step_timeout_s + 1.0));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  recorder->announce(idl::SERVICE_STATE_FINISHED);
  say(fmt::format("recorded {} steps in {:.3g} s", steps, result.wall_s));

  // ---- stop: the services end by themselves after the last step; then SIGTERM/SIGKILL.
  const auto until = Clock::now() + std::chrono::duration<double>(o.grace_s);
  for (auto& c : children) {
    while (!c.poll() && Clock::now() < until) {
      recorder->tick();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  recorder->stop();
  guard.finish();
  result.shm_files_removed = guard.shm_removed;
  for (auto& c : children) {
    const ExitStatus st = *c.poll();
    result.services.push_back({c.name(), c.pid(), st.describe(), st.ok(), c.was_killed()});
    if (!st.ok() && !c.was_killed())
      throw LaunchError(c.name(), fmt::format("{} ended with {} after the run; log {}: {}", c.name(), st.describe(),
                                              c.log_file().string(), tail_of(c.log_file(), 2)));
  }

  // ---- outputs
  result.trace = build_trace(*recorder, o.clock, steps, scenario.sim.dt_s, result.rows_filled);
  const auto& G = recorder->truths();
  for (std::size_t k = 0; k < steps; ++k) {
    if (G.samples[k].command_held()) ++result.commands_held;
    result.commands_rejected = std::max<std::size_t>(result.commands_rejected, G.samples[k].commands_rejected());
  }
  if (o.clock == ClockMode::kRealtime) result.realtime = realtime_stats(*recorder);
  result.metrics = core::sim::compute_metrics(scenario, result.trace, journal_alarms(journal_file, journal_seq0));
  result.metrics.holds = core::sim::hold_records(result.trace);
  result.metrics.wall_s = result.wall_s;
  result.metrics.us_per_step = steps > 0 ? 1e6 * result.wall_s / static_cast<double>(steps) : 0.0;
  if (result.metrics.controller.empty()) result.metrics.controller = core::controller::to_string(scenario.controller);
  if (result.metrics.scenario.empty()) result.metrics.scenario = scenario.name;
  std::ifstream report(o.log_dir / "supervisor.json");
  if (report) {
    std::stringstream ss;
    ss << report.rdbuf();
    result.supervisor_report = ss.str();
  }
  return result;
}

std::string dds_json(const LaunchResult& r, const LaunchOptions& o) {
  std::string out = "{\n";
  out += fmt::format("  \"clock\": \"{}\",\n  \"domain\": {},\n  \"profile\": \"{}\",\n  \"security\": {},\n",
                     to_string(o.clock), o.transport.domain_id, o.transport.profile, r.secured ? "true" : "false");
  out += "  \"qos\": [";
  for (std::size_t i = 0; i < r.timing.size(); ++i) {
    const auto& t = r.timing[i];
    out += fmt::format(
        "{}\n    {{\"topic\": \"{}\", \"period_s\": {}, \"delay_min_s\": {}, \"delay_max_s\": {}, \"margin_s\": {}, "
        "\"deadline_s\": {}, \"lifespan_s\": {}, \"applied\": {}}}",
        i == 0 ? "" : ",", t.topic, num(t.period_s), num(t.delay.min_s), num(t.delay.max_s), num(t.margin_s),
        num(t.deadline_s), num(t.lifespan_s), o.clock == ClockMode::kRealtime ? "true" : "false");
  }
  out += "\n  ],\n  \"services\": [";
  for (std::size_t i = 0; i < r.services.size(); ++i) {
    const auto& s = r.services[i];
    out += fmt::format("{}\n    {{\"name\": \"{}\", \"pid\": {}, \"exit\": \"{}\", \"sigkill\": {}}}", i == 0 ? "" : ",",
                       s.name, s.pid, s.exit, s.killed ? "true" : "false");
  }
  out += "\n  ],\n";
  out += fmt::format("  \"plant\": {{\"commands_held\": {}, \"commands_rejected\": {}}},\n", r.commands_held,
                     r.commands_rejected);
  out += fmt::format("  \"rows_filled\": {},\n", r.rows_filled);
  const auto& rt = r.realtime;
  if (o.clock == ClockMode::kRealtime)
    out += fmt::format(
        "  \"realtime\": {{\"rate_hz\": {}, \"steps\": {}, \"missed_periods\": {}, \"missed_commands\": {}, "
        "\"jitter_us\": {{\"mean\": {}, \"p99\": {}, \"max\": {}}}, "
        "\"loop_latency_us\": {{\"p50\": {}, \"p99\": {}, \"max\": {}}}, "
        "\"loop_legs_p50_us\": {{\"estimator\": {}, \"controller\": {}, \"plant\": {}}}}},\n",
        num(r.timing.empty() ? 0.0 : 1.0 / r.timing.front().period_s), rt.steps, rt.periods_missed,
        rt.commands_missed, num(rt.jitter_mean_us), num(rt.jitter_p99_us), num(rt.jitter_max_us),
        num(rt.latency_p50_us), num(rt.latency_p99_us), num(rt.latency_max_us), num(rt.leg_estimator_p50_us),
        num(rt.leg_controller_p50_us), num(rt.leg_plant_p50_us));
  else
    out += "  \"realtime\": null,\n";
  out += fmt::format("  \"shm_files_removed\": {},\n", r.shm_files_removed);
  std::string sup = r.supervisor_report;
  while (!sup.empty() && (sup.back() == '\n' || sup.back() == ' ')) sup.pop_back();
  if (sup.empty()) sup = "null";
  // indent the supervisor's document by two spaces
  std::string indented;
  for (char ch : sup) {
    indented += ch;
    if (ch == '\n') indented += "  ";
  }
  out += "  \"supervisor\": " + indented + "\n}";
  return out;
}

}  // namespace ptsurg::services::launcher
