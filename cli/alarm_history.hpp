#pragma once
// `ptsurg alarms --journal FILE [--json]`: the history of an alarm journal
// (safety_journal/alarm_journal.hpp) — every alarm transition, acknowledgement and
// safety command, in the supervisor's time order — as a table or as JSON.
//
// A missing file is a usage error (the journal is never created by reading it);
// a file that is not a ptsurg journal, or is corrupt, is one error line (exit 1).

#include <string>

namespace ptsurg::cli {

struct AlarmHistoryOptions {
  std::string journal_file;
  bool json = false;
};

/// Prints the history on stdout; returns the exit code. Throws UsageError.
int run_alarm_history(const AlarmHistoryOptions& o);

}  // namespace ptsurg::cli
