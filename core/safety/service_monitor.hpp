#pragma once
// Service monitor: the supervisor's own heartbeat and start-up timeouts (DDS
// liveliness does not report a writer that never published, and can be slow to
// report a lost one). The input is only "time of the last heartbeat per service",
// NaN for a service never heard from:
//
//   lost            heard from, and t − last > heartbeat_timeout_s
//                   (onset = last + heartbeat_timeout_s); clears on a fresh heartbeat
//   never appeared  never heard from, and t − t_start > startup_timeout_s;
//                   clears on its first heartbeat
//
// t_start is the first step's time (or start(t) called by the adapter).
//
// Inputs:  t_s, last heartbeat time per service (s, NaN = never)
// Outputs: per service raise/clear edges of both alarms and the silence (s)

#include "core/common.hpp"
#include "core/safety/debouncer.hpp"

#include <limits>
#include <span>
#include <string>
#include <vector>

namespace ptsurg::core::safety {

struct ServiceConfig {
  double heartbeat_timeout_s = 0.25;  ///< alarmed within 3 heartbeat periods (10 Hz) of the last beat, 50 ms spare
  double startup_timeout_s = 5.0;    ///< a service must appear this soon after start

  void validate(const std::string& prefix = "safety.services") const;
};

class ServiceMonitor {
 public:
  struct ServiceResult {
    Debouncer::Edge lost;
    Debouncer::Edge never_appeared;
    double silence_s = std::numeric_limits<double>::quiet_NaN();  ///< t − last heartbeat
  };

  ServiceMonitor(const ServiceConfig& config, std::vector<std::string> services);

  void start(double t_s);
  /// heartbeat_s is indexed like services(); a shorter span counts the rest as unheard.
  std::span<const ServiceResult> step(double t_s, std::span<const double> heartbeat_s);
  const std::vector<std::string>& services() const { return services_; }
  void reset();

 private:
  ServiceConfig config_;
  std::vector<std::string> services_;
  std::vector<Debouncer> lost_, never_;
  std::vector<ServiceResult> result_;
  double t_start_s_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace ptsurg::core::safety
