#include "safety_journal/journaled_supervisor.hpp"

namespace ptsurg::journal {

namespace safety = core::safety;

JournaledSupervisor::JournaledSupervisor(const safety::SafetyConfig& config,
                                         const safety::SupervisorSetup& setup,
                                         const std::string& journal_path, double t_start_s)
    : supervisor_(config, setup), journal_(journal_path) {
  std::span<const safety::AlarmTransition> first;
  if (journal_.ok()) {
    const std::vector<safety::Alarm> open = journal_.open_alarms();
    first = commit(supervisor_.restore(open, t_start_s), t_start_s, {});
  }
  if (!journal_.ok()) first = supervisor_.set_journal_fault(true, t_start_s, journal_.error());
  restored_.assign(first.begin(), first.end());
}

std::span<const safety::AlarmTransition> JournaledSupervisor::commit(
    std::span<const safety::AlarmTransition> batch, double t_s, std::string_view operator_id) {
  if (batch.empty() || !journal_.ok()) return batch;
  if (journal_.append(batch, operator_id)) return batch;
  // The journal failed now: raise its alarm in the same batch (it cannot be journaled).
  return supervisor_.set_journal_fault(true, t_s, journal_.error());
}

std::span<const safety::AlarmTransition> JournaledSupervisor::step(const safety::SupervisorInput& in,
                                                                   double t_s) {
  return commit(supervisor_.step(in, t_s), t_s, {});
}

std::span<const safety::AlarmTransition> JournaledSupervisor::acknowledge(safety::AlarmId id, double t_s,
                                                                          std::string_view operator_id) {
  return commit(supervisor_.acknowledge(id, t_s), t_s, operator_id);
}

std::span<const safety::AlarmTransition> JournaledSupervisor::pause_audio(double t_s,
                                                                          std::string_view operator_id) {
  return commit(supervisor_.pause_audio(t_s), t_s, operator_id);
}

std::span<const safety::AlarmTransition> JournaledSupervisor::command(SafetyAction action, safety::AlarmId cause,
                                                                      double t_s, std::string_view reason,
                                                                      std::string_view operator_id) {
  if (!journal_.ok() || journal_.append_command(t_s, action, cause, reason, operator_id)) return {};
  // Only the journal-failure alarm is new: the rest of the batch was returned before.
  const std::size_t before = supervisor_.transitions().size();
  return supervisor_.set_journal_fault(true, t_s, journal_.error()).subspan(before);
}

}  // namespace ptsurg::journal
