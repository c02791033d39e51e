#pragma once
// The supervisor with its journal: every batch of alarm transitions is committed
// to the journal before it is returned, so a caller that publishes what it gets
// (services/supervisor) never publishes an alarm the journal does not hold — a
// high-priority one is on disk (fsync) first.
//
//   start     opens the journal and reloads the alarms that were open (active or
//             latched come back latched: core/safety/alarm_model.hpp); restored()
//             holds those transitions for the caller to publish again
//   failure   a journal that cannot be opened, is corrupt or fails a write never
//             throws out of here: it raises the high-priority technical alarm
//             journal_failure and the supervisor goes on in memory; the transitions
//             that could not be journaled are returned as usual
//
// Not for the per-sample real-time path of a hard loop: a commit with fsync takes
// milliseconds. Batches are empty on almost every sample (then nothing is written).

#include "core/safety/supervisor.hpp"
#include "safety_journal/alarm_journal.hpp"

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ptsurg::journal {

class JournaledSupervisor {
 public:
  /// Throws only for an invalid config or setup (ConfigError), never for the journal.
  JournaledSupervisor(const core::safety::SafetyConfig& config, const core::safety::SupervisorSetup& setup,
                      const std::string& journal_path, double t_start_s);

  /// The first batch to publish: restored alarms, or the journal-failure alarm.
  std::span<const core::safety::AlarmTransition> restored() const { return restored_; }

  std::span<const core::safety::AlarmTransition> step(const core::safety::SupervisorInput& in, double t_s);
  std::span<const core::safety::AlarmTransition> acknowledge(core::safety::AlarmId id, double t_s,
                                                             std::string_view operator_id);
  std::span<const core::safety::AlarmTransition> pause_audio(double t_s, std::string_view operator_id);
  /// Journals a safety command (HOLD / RESUME / STOP) before the caller sends it; the
  /// returned transitions are non-empty only if that made the journal fail.
  std::span<const core::safety::AlarmTransition> command(SafetyAction action, core::safety::AlarmId cause,
                                                         double t_s, std::string_view reason,
                                                         std::string_view operator_id);

  bool journal_ok() const { return journal_.ok(); }
  const std::string& journal_error() const { return journal_.error(); }
  AlarmJournal& journal() { return journal_; }
  const core::safety::Supervisor& supervisor() const { return supervisor_; }

 private:
  std::span<const core::safety::AlarmTransition> commit(std::span<const core::safety::AlarmTransition> batch,
                                                        double t_s, std::string_view operator_id);

  core::safety::Supervisor supervisor_;
  AlarmJournal journal_;
  std::vector<core::safety::AlarmTransition> restored_;
};

}  // namespace ptsurg::journal
