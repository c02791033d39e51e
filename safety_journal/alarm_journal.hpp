#pragma once
// The durable alarm journal: an SQLite database in WAL mode with one row per alarm
// transition (acknowledgements and audio pauses included, with the operator) and one
// row per safety command. Outside core/ because it does I/O.
//
//   alarm_transitions(seq, wall_time, t_s, event, from_state, to_state, alarm_id,
//                     code, code_name, channel, kind, priority, base_priority,
//                     first_s, onset_s, raised_s, last_s, count, value, message, operator)
//   safety_commands(seq, wall_time, t_s, action, alarm_id, reason, operator)
//   meta(key, value)                         schema_version = 1
//
// Durability: a batch is one transaction, committed before append() returns. A batch
// holding a high-priority alarm is committed with synchronous = FULL (the WAL is
// fsync'ed: on disk before the caller publishes it); other batches with NORMAL (safe
// against a crash of the process, not of the machine).
//
// Nothing here throws. A journal that cannot be opened, is not an SQLite database,
// fails its integrity check or fails a write is reported by ok() = false and error();
// every later call then does nothing and returns false (the supervisor keeps running
// in memory, JournaledSupervisor raises the journal-failure alarm).

#include "core/safety/alarm.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;

namespace ptsurg::journal {

enum class SafetyAction { kHold, kResume, kStop };
std::string_view to_string(SafetyAction a);

/// One row of the journal, either table, for history listings.
struct JournalRow {
  std::int64_t seq = 0;
  std::string table;  ///< "alarm_transitions" | "safety_commands"
  std::string wall_time;
  double t_s = 0.0;
  std::string event;  ///< transition kind, or the safety action
  std::string from_state, to_state;
  core::safety::AlarmId alarm_id = 0;
  std::string code_name, channel, priority, kind, message, operator_id;
  std::uint32_t count = 0;
  double onset_s = 0.0;  ///< alarm transitions: the estimated onset of the episode (NaN if none)
};

class AlarmJournal {
 public:
  /// Opens (or creates) the journal at `path`, switches it to WAL and checks it.
  explicit AlarmJournal(std::string path);
  ~AlarmJournal();
  AlarmJournal(const AlarmJournal&) = delete;
  AlarmJournal& operator=(const AlarmJournal&) = delete;

  bool ok() const { return db_ != nullptr && error_.empty(); }
  const std::string& error() const { return error_; }
  const std::string& path() const { return path_; }
  /// "wal" when open (PRAGMA journal_mode), empty otherwise.
  std::string journal_mode();

  /// Writes the batch in one transaction. False on failure (ok() is false from then on).
  bool append(std::span<const core::safety::AlarmTransition> batch, std::string_view operator_id = {});
  bool append_command(double t_s, SafetyAction action, core::safety::AlarmId cause,
                      std::string_view reason, std::string_view operator_id);

  /// The newest snapshot of every alarm whose last transition left it open (active,
  /// latched or acknowledged), in journal order.
  std::vector<core::safety::Alarm> open_alarms();
  /// Every row of both tables, ordered by the supervisor's time t_s (rows of equal
  /// t_s: transitions before commands, each table in the order written).
  std::vector<JournalRow> history();

 private:
  bool exec(const char* sql);
  bool fail(const std::string& what);

  std::string path_;
  sqlite3* db_ = nullptr;
  std::string error_;
};

}  // namespace ptsurg::journal
