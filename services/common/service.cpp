#include "services/common/service.hpp"

#include "config/scenario_loader.hpp"
#include "services/common/clock.hpp"

#include <fmt/format.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>

namespace ptsurg::services {

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true); }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

ClockMode parse_clock(const std::string& s) {
  if (s == "lockstep") return ClockMode::kLockstep;
  if (s == "realtime") return ClockMode::kRealtime;
  throw CLI::ValidationError("--clock", "must be lockstep or realtime (got '" + s + "')");
}

}  // namespace

static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag is set from a signal handler");

const std::atomic<bool>& stop_flag() { return g_stop; }
void request_stop() { g_stop.store(true); }

const char* to_string(ClockMode c) { return c == ClockMode::kLockstep ? "lockstep" : "realtime"; }

std::shared_ptr<spdlog::logger> make_logger(const std::string& name, const std::string& level) {
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  auto log = std::make_shared<spdlog::logger>(name, sink);
  log->set_pattern("%Y-%m-%d %H:%M:%S.%e [%n] %l: %v");
  log->set_level(spdlog::level::from_str(level));
  log->flush_on(spdlog::level::info);
  return log;
}

Service::Service(std::string name) : name_(std::move(name)), log_(make_logger(name_)) {}

Service::~Service() {
  heartbeat_stop_.store(true);
  if (heartbeat_thread_.joinable()) heartbeat_thread_.join();
}

TimingPolicy Service::timing_policy() const {
  if (options_.clock == ClockMode::kRealtime) return {true, true};
  return {false, false};
}

void Service::set_state(idl::ServiceState state, const std::string& detail) {
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    state_ = state;
    detail_ = detail;
  }
  log_->info("state {}{}", to_string(state), detail.empty() ? "" : ": " + detail);
  publish_heartbeat();
}

void Service::publish_heartbeat() {
  if (heartbeat_writer_ == nullptr) return;
  std::lock_guard<std::mutex> lock(state_mutex_);
  idl::Heartbeat hb;
  hb.service(name_);
  hb.stamp().k(last_k_.load());
  hb.stamp().t_s(last_t_s_.load());
  hb.stamp().wall_ns(monotonic_ns());
  hb.state(state_);
  hb.beat(++beat_);
  hb.pid(static_cast<std::uint32_t>(getpid()));
  hb.detail(detail_.substr(0, 255));
  heartbeat_writer_->write(&hb);
}

void Service::heartbeat_loop() {
  while (!heartbeat_stop_.load()) {
    for (int i = 0; i < 20 && !heartbeat_stop_.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    publish_heartbeat();
  }
}

void Service::wait_ready() {
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration<double>(options_.startup_timeout_s);
  std::vector<std::string> missing = unmatched();
  while (!missing.empty()) {
    if (stop_requested()) return;
    if (std::chrono::steady_clock::now() >= until) {
      std::string list;
      for (const auto& t : missing) list += (list.empty() ? "" : ", ") + t;
      throw RunError(fmt::format("no peer matched within {:g} s on: {}", options_.startup_timeout_s, list));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    missing = unmatched();
  }
}

namespace {

/// SCHED_FIFO for the process, before the DDS threads are created (they inherit it).
void apply_rt_priority(int priority, spdlog::logger& log) {
  if (priority <= 0) return;
  sched_param p{};
  p.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
    log.warn("--rt-priority {}: SCHED_FIFO refused ({}); running with normal scheduling", priority,
             std::strerror(errno));
    return;
  }
  // MCL_CURRENT only: with MCL_FUTURE every later allocation beyond RLIMIT_MEMLOCK would fail.
  if (mlockall(MCL_CURRENT) != 0)
    log.warn("--rt-priority: memory not locked ({})", std::strerror(errno));
  log.info("SCHED_FIFO priority {}", priority);
}

}  // namespace

int Service::lifecycle() {
  configure();
  apply_rt_priority(options_.rt_priority, *log_);
  participant_ = std::make_unique<Participant>("ptsurg_" + name_, options_.transport, log_);
  heartbeat_writer_ = participant_->writer<idl::Heartbeat>();
  set_state(idl::SERVICE_STATE_CONFIGURED,
            fmt::format("scenario '{}', {} steps of {:g} ms, clock {}", scenario_.name, steps_,
                        1e3 * scenario_.sim.dt_s, to_string(options_.clock)));
  heartbeat_thread_ = std::thread([this] { heartbeat_loop(); });
  activate();
  set_state(idl::SERVICE_STATE_ACTIVE);
  wait_ready();
  if (!stop_requested()) {
    set_state(idl::SERVICE_STATE_READY);
    try {
      run();
    } catch (...) {
      flush_taps_quietly();  // what was published before the failure still reaches the monitors
      throw;
    }
  }
  flush_taps_quietly();  // before FINISHED: the monitors end on the plant's FINISHED
  const bool stopped = stop_requested();
  set_state(stopped ? idl::SERVICE_STATE_STOPPED : idl::SERVICE_STATE_FINISHED,
            stopped ? "stopped by signal" : "");
  deactivate();
  shutdown();
  log_->info("{}", stopped ? "stopped" : "done");
  return kExitOk;
}

void Service::drive(StepDriver& driver, std::function<void()> advance, std::function<bool()> done,
                    std::function<void()> tick, const std::function<std::string(double)>& stalled) {
  driver.start(std::move(advance));
  const bool finished = driver.watch(done, std::chrono::duration<double>(options_.startup_timeout_s),
                                     std::chrono::duration<double>(options_.step_timeout_s), stop_flag(), tick);
  driver.halt();
  if (finished || stop_requested()) return;
  throw RunError(stalled(driver.steps() == 0 ? options_.startup_timeout_s : options_.step_timeout_s));
}

void Service::flush_taps_quietly() {
  try {
    flush_taps();
  } catch (const std::exception& e) {
    log_->error("flushing the loop taps: {}", e.what());
  }
}

void Service::shutdown() {
  heartbeat_stop_.store(true);
  if (heartbeat_thread_.joinable()) heartbeat_thread_.join();
  if (!participant_) return;
  participant_->flush(std::chrono::seconds(2));
  heartbeat_writer_ = nullptr;
  participant_.reset();  // while the derived service's listeners still exist
}

int Service::main(int argc, char** argv) {
  CLI::App app{fmt::format("ptsurg {} service (design.md \"The loop\")", name_), "ptsurg-" + name_};
  std::string clock = "lockstep";
  app.add_option("--config,-c", options_.scenario_file, "Scenario file (YAML), as for `ptsurg sim`")
      ->required()
      ->type_name("FILE");
  app.add_option("--set", options_.overrides, "Override one scenario key, path.to.key=VALUE (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  app.add_option("--domain", options_.transport.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--clock", clock, "lockstep (deterministic, as fast as possible) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--qos-file", options_.transport.qos_file,
                 "Fast DDS XML profiles (default: $PTSURG_QOS_FILE or deploy/qos/ptsurg_qos.xml)")
      ->type_name("FILE");
  app.add_option("--profile", options_.transport.profile,
                 "Participant profile: ptsurg_shm (one host), ptsurg_udp (several hosts), ptsurg_test");
  app.add_option("--peer", options_.transport.peers, "IPv4 address of another host to discover (repeatable)")
      ->allow_extra_args(false);
  app.add_option("--qos-margin-s", options_.qos_margin_s, "Margin added to the computed deadline and lifespan")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--startup-timeout-s", options_.startup_timeout_s, "Longest wait for the peers to appear")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--step-timeout-s", options_.step_timeout_s, "Lockstep: longest wait for one step's sample")
      ->check(CLI::Range(0.01, 3600.0));
  app.add_option("--rt-priority", options_.rt_priority,
                 "Run with SCHED_FIFO at this priority (1-99; needs the privilege; 0: normal scheduling)")
      ->check(CLI::Range(0, 99));
  app.add_option("--log-level", options_.log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  std::string security_flag;
  app.add_option("--security", security_flag,
                 "DDS-Security keystore made by `ptsurg security init` (this service loads its own identity), "
                 "or off (default: $PTSURG_SECURITY; one is required)")
      ->type_name("DIR|off");
  add_options(app);
  try {
    app.parse(argc, argv);
    options_.clock = parse_clock(clock);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    log_->error("{} (see --help)", e.what());
    return kExitBadInput;
  }
  log_->set_level(spdlog::level::from_str(options_.log_level));
  install_signal_handlers();

  // Before anything else: a bad keystore file is bad input (exit 2), never an open participant.
  const auto choice = security::resolve_choice(security_flag);
  if (!choice) {
    log_->error("{}", security::no_choice_message());
    return kExitBadInput;
  }
  if (choice->off) {
    log_->warn("DDS-Security OFF ({} off): any participant on domain {} can read this service and command it",
               choice->source, options_.transport.domain_id);
  } else {
    try {
      options_.transport.security = security::load_credentials(choice->dir, name_);
    } catch (const security::SecurityError& e) {
      log_->error("security ({} {}): {}", choice->source, choice->dir.string(), e.what());
      return kExitBadInput;
    }
  }

  try {
    scenario_ = config::load_scenario(options_.scenario_file, options_.overrides);
    steps_ = static_cast<std::uint64_t>(std::lround(scenario_.sim.duration_s / scenario_.sim.dt_s));
  } catch (const std::exception& e) {
    log_->error("{}", e.what());
    return kExitBadInput;
  }

  int code = kExitOk;
  try {
    code = lifecycle();
  } catch (const core::ConfigError& e) {
    log_->error("{}: {}", options_.scenario_file, e.what());
    code = kExitBadInput;
  } catch (const Diverged& e) {
    log_->error("diverged: {}", e.what());
    set_state(idl::SERVICE_STATE_FAULT, e.what());
    code = kExitDiverged;
  } catch (const std::exception& e) {
    log_->error("{}", e.what());
    set_state(idl::SERVICE_STATE_FAULT, e.what());
    code = kExitFailure;
  }
  try {
    shutdown();
  } catch (const std::exception& e) {
    log_->error("shutdown: {}", e.what());
  }
  return code;
}

}  // namespace ptsurg::services
