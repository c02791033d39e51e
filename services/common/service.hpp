#pragma once
// The lifecycle every ptsurg service shares (style.md 8):
//
//   parse options → load scenario → configure → activate → (wait for peers) → run → deactivate
//
//   configure   build the core blocks from the scenario; no DDS yet
//   activate    create the participant's readers and writers (each checked)
//   ready       every reader and writer has matched at least one peer, within
//               --startup-timeout-s (else exit 1 naming the unmatched topics)
//   run         the loop, until it finishes or SIGINT/SIGTERM asks it to stop
//   deactivate  wait for the last samples to be acknowledged, log a summary;
//               then every DDS entity is deleted
//
// Each transition is published on ptsurg/heartbeat (keyed by service name), and
// the heartbeat repeats every 100 ms with the last step done.
//
// Common options (the same scenario flags as `ptsurg sim`):
//   --config FILE  --set KEY=VALUE ...  --domain N  --clock lockstep|realtime
//   --qos-file FILE  --profile NAME  --peer ADDR ...  --qos-margin-s S
//   --startup-timeout-s S  --step-timeout-s S  --log-level LEVEL  --rt-priority N
//   --security DIR|off     DDS-Security keystore (`ptsurg security init`), default
//                          $PTSURG_SECURITY; one of them is required (docs/security.md):
//                          a service never joins the domain open unless told "off"
// Exit codes: 0 finished or stopped by a signal, 1 runtime failure (DDS, a peer
// lost or never seen), 2 bad input (options, scenario, a keystore file), 3 the plant diverged.

#include "core/sim/scenario.hpp"
#include "services/common/dds_participant.hpp"
#include "services/common/step_driver.hpp"
#include "services/common/timing_qos.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/logger.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace ptsurg::services {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitDiverged = 3;

enum class ClockMode { kLockstep, kRealtime };
const char* to_string(ClockMode c);

struct ServiceOptions {
  std::string scenario_file;           ///< --config
  std::vector<std::string> overrides;  ///< --set, in order
  TransportOptions transport;          ///< --domain, --qos-file, --profile, --peer
  ClockMode clock = ClockMode::kLockstep;
  double qos_margin_s = 0.005;         ///< margin of deadline and lifespan (timing_qos.hpp)
  double startup_timeout_s = 30.0;     ///< longest wait for peers to match / appear
  double step_timeout_s = 10.0;        ///< lockstep: longest wait for the sample of the next step
  std::string log_level = "info";
  int rt_priority = 0;                 ///< SCHED_FIFO priority of the whole process (0: normal scheduling)
};

/// A failure of the run (exit 1).
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The plant state left the physical range (exit 3).
class Diverged : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Set by SIGINT/SIGTERM (async-signal-safe), read by every wait.
const std::atomic<bool>& stop_flag();
void request_stop();

class Service {
 public:
  explicit Service(std::string name);
  virtual ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  /// The whole lifecycle; returns the exit code.
  int main(int argc, char** argv);

 protected:
  virtual void add_options(CLI::App& app) { (void)app; }
  virtual void configure() = 0;
  virtual void activate() = 0;
  /// Topics whose readers/writers have no peer yet (empty: ready).
  virtual std::vector<std::string> unmatched() const = 0;
  virtual void run() = 0;
  virtual void deactivate() {}
  /// Writes the samples still batched in the service's loop taps (loop_tap.hpp);
  /// called when run() ends, normally or not, before the final state is published.
  virtual void flush_taps() {}

  const std::string& name() const { return name_; }
  spdlog::logger& log() const { return *log_; }
  const std::shared_ptr<spdlog::logger>& logger() const { return log_; }
  const ServiceOptions& options() const { return options_; }
  const core::sim::Scenario& scenario() const { return scenario_; }
  Participant& participant() { return *participant_; }
  /// Number of control steps of the scenario, round(duration / dt).
  std::uint64_t steps() const { return steps_; }
  bool stop_requested() const { return stop_flag().load(); }
  /// Timing policy of the loop topics: applied under realtime; under lockstep
  /// sim time is not wall time, so deadline and lifespan are logged, not applied.
  TimingPolicy timing_policy() const;

  /// The run of a service stepped by its listeners (step_driver.hpp): starts `driver`
  /// on `advance`, watches it until `done()` (or a stop), calling `tick` at every
  /// poll, and halts it. A stall — no step for --startup-timeout-s before the first
  /// one, --step-timeout-s after — throws RunError(stalled(seconds waited)).
  void drive(StepDriver& driver, std::function<void()> advance, std::function<bool()> done,
             std::function<void()> tick, const std::function<std::string(double)>& stalled);

  /// Publishes a lifecycle transition on the heartbeat topic.
  void set_state(idl::ServiceState state, const std::string& detail = "");
  /// Records the last step done (heartbeat stamp).
  void set_progress(std::uint64_t k, double t_s) {
    last_k_.store(k);
    last_t_s_.store(t_s);
  }

 private:
  void heartbeat_loop();
  void publish_heartbeat();
  void wait_ready();
  int lifecycle();
  void shutdown();
  void flush_taps_quietly();

  std::string name_;
  std::shared_ptr<spdlog::logger> log_;
  ServiceOptions options_;
  core::sim::Scenario scenario_;
  std::uint64_t steps_ = 0;
  std::unique_ptr<Participant> participant_;
  dds::DataWriter* heartbeat_writer_ = nullptr;

  std::mutex state_mutex_;
  idl::ServiceState state_ = idl::SERVICE_STATE_CONFIGURED;
  std::string detail_;
  std::uint64_t beat_ = 0;
  std::atomic<std::uint64_t> last_k_{0};
  std::atomic<double> last_t_s_{0.0};
  std::atomic<bool> heartbeat_stop_{false};
  std::thread heartbeat_thread_;
};

/// The stderr logger of a service: "2026-01-01 12:00:00.000 [plant] info: ...".
std::shared_ptr<spdlog::logger> make_logger(const std::string& name, const std::string& level = "info");

}  // namespace ptsurg::services
