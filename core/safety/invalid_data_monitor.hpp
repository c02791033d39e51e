#pragma once
// Invalid-data monitor per input source (technical): a sample that is non-finite,
// out of range or out of order was received. The adapters drop such samples and
// count them (design.md: validate in the callback, use the last good sample); the
// supervisor also checks the estimate and command it is given. One invalid sample
// raises the source's alarm (low priority: the loop runs on the last good sample);
// it clears after clear_persistence_s without another.
//
// Inputs:  t_s, per source "invalid this step" and the number of invalid samples
// Outputs: per source a raise/clear edge

#include "core/common.hpp"
#include "core/safety/debouncer.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace ptsurg::core::safety {

struct InvalidDataConfig {
  double clear_persistence_s = 1.0;  ///< no invalid sample this long clears

  void validate(const std::string& prefix = "safety.invalid_data") const;
};

class InvalidDataMonitor {
 public:
  struct SourceResult {
    Debouncer::Edge edge;
    std::uint64_t invalid = 0;  ///< invalid samples this step
    std::uint64_t total = 0;    ///< since start
  };

  InvalidDataMonitor(const InvalidDataConfig& config, std::vector<std::string> sources);

  /// Reports `count` invalid samples of `source` for the current step.
  void report(std::size_t source, std::uint64_t count) { pending_[source] += count; }
  std::span<const SourceResult> step(double t_s);
  const std::vector<std::string>& sources() const { return sources_; }
  void reset();

 private:
  InvalidDataConfig config_;
  std::vector<std::string> sources_;
  std::vector<std::uint64_t> pending_;
  std::vector<Debouncer> debounce_;
  std::vector<SourceResult> result_;
};

}  // namespace ptsurg::core::safety
