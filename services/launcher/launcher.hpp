#pragma once
// The launcher of `ptsurg run`: the four services as separate processes on this
// host, closed over DDS, recorded from the launcher's own participant.
//
//   1. start ptsurg-plant, -estimator, -controller, -supervisor with the same
//      scenario file and --set overrides (stdout/stderr in log_dir/<service>.log)
//   2. wait until every service reports READY (its readers and writers matched)
//      and the recorder has matched every loop writer; a service that does not
//      within startup_timeout_s fails the run, named
//   3. announce the launcher READY: the plant starts step 0
//   4. record JointMeasurement, StateEstimate, ActuatorCommand, GroundTruth by k;
//      a service that exits with an error or a signal fails the run, named; a
//      stalled loop fails it after step_timeout_s naming the stage that stalled
//   5. stop the services (SIGTERM, then SIGKILL after grace_s), remove the
//      shared-memory files killed processes left
//   6. rebuild the simulator's trace (core::sim::trace_columns) and metrics; the
//      alarms (and each fault's detection latency) are the supervisor service's,
//      read back from its journal
//
// Lockstep reproduces core::sim::simulate of the same scenario (doubles go over
// the wire unchanged). Realtime adds the plant's timing figures (RealtimeStats).

#include "core/sim/metrics.hpp"
#include "core/sim/simulator.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/trace.hpp"
#include "services/common/service.hpp"
#include "services/common/timing_qos.hpp"

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ptsurg::services::launcher {

/// The run failed because of one service (or the launcher itself when service() is empty).
class LaunchError : public std::runtime_error {
 public:
  LaunchError(std::string service, const std::string& what)
      : std::runtime_error(what), service_(std::move(service)) {}
  const std::string& service() const { return service_; }

 private:
  std::string service_;
};

/// The services, in loop order.
const std::vector<std::string>& service_names();

struct LaunchOptions {
  std::string scenario_file;
  std::vector<std::string> overrides;
  ClockMode clock = ClockMode::kLockstep;
  TransportOptions transport{};           ///< domain, QoS file, participant profile
  std::filesystem::path service_dir;      ///< empty: find_service_dir()
  std::filesystem::path log_dir;          ///< must exist; service logs and supervisor.json
  std::filesystem::path journal_file;     ///< the supervisor's alarm journal; empty: log_dir/alarms.sqlite
  std::vector<std::string> services = service_names();  ///< which to start (tests leave one out)
  double startup_timeout_s = 20.0;
  double step_timeout_s = 10.0;
  double grace_s = 3.0;
  double qos_margin_s = 0.005;
  int rt_priority = 0;                    ///< --rt-priority of every service (0: normal scheduling)
  /// DDS-Security: a keystore DIR (`ptsurg security init`; each service loads its own
  /// identity, the recorder "launcher"), "off", or "" for $PTSURG_SECURITY — one of
  /// them is required (LaunchError otherwise). Every identity the run needs is
  /// validated before any process starts (security::SecurityError naming the file).
  std::string security;
  /// Progress lines for the user ("started controller (pid 123)"); may be empty.
  std::function<void(const std::string&)> on_event;
};

struct ServiceReport {
  std::string name;
  int pid = 0;
  std::string exit;  ///< "exit code 0", "killed by signal 9 (Killed)"
  bool ok = true;
  bool killed = false;  ///< needed SIGKILL
};

/// The plant's timing figures (realtime clock), from GroundTruth.
struct RealtimeStats {
  std::size_t steps = 0;
  std::size_t periods_missed = 0;
  std::size_t commands_missed = 0;   ///< no command k within its period (held)
  double jitter_mean_us = 0, jitter_p99_us = 0, jitter_max_us = 0;
  double latency_p50_us = 0, latency_p99_us = 0, latency_max_us = 0;  ///< measurement k sent → command k received
  /// Medians of the loop latency's three legs, from the samples' wall_ns (one host):
  /// measurement written → estimate written (hop 1 + the estimator's step),
  /// estimate written → command written (hop 2 + the controller's step), and the
  /// rest of the latency (hop 3 to the plant).
  double leg_estimator_p50_us = 0, leg_controller_p50_us = 0, leg_plant_p50_us = 0;
};

struct LaunchResult {
  bool secured = false;  ///< the run's participants used DDS-Security
  core::sim::Trace trace{core::sim::trace_columns()};
  core::sim::Metrics metrics;
  std::vector<TopicTiming> timing;     ///< the QoS the services computed (same function)
  RealtimeStats realtime;
  std::size_t commands_held = 0;       ///< steps the plant held its last valid command
  std::size_t commands_rejected = 0;   ///< commands the plant rejected
  std::size_t rows_filled = 0;         ///< realtime: rows with a missing estimate/command, held from the previous row
  std::string supervisor_report;       ///< JSON written by the supervisor (may be empty)
  std::vector<ServiceReport> services;
  std::size_t shm_files_removed = 0;
  double wall_s = 0.0;
};

/// Where the service executables are: $PTSURG_SERVICE_DIR, the directory of this
/// executable, its services/bin, or the build tree's services/bin.
std::filesystem::path find_service_dir();

/// Runs the scenario (already loaded from options.scenario_file + overrides).
/// Throws LaunchError naming the failing service.
LaunchResult launch(const core::sim::Scenario& scenario, const LaunchOptions& options);

/// metrics.json's "dds" member: clock, domain, QoS, services, realtime figures.
std::string dds_json(const LaunchResult& r, const LaunchOptions& o);

}  // namespace ptsurg::services::launcher
