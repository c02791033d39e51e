#include "cli/alarm_history.hpp"

#include "cli/json_writer.hpp"
#include "cli/staged_output.hpp"
#include "safety_journal/alarm_journal.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace ptsurg::cli {

namespace {

/// SQLite files start with this 16-byte header.
bool looks_like_sqlite(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char head[16] = {};
  f.read(head, sizeof head);
  return f.gcount() == sizeof head && std::string(head, 15) == "SQLite format 3";
}

}  // namespace

int run_alarm_history(const AlarmHistoryOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(o.journal_file, ec))
    throw UsageError(fmt::format("--journal {}: no such journal file", o.journal_file));
  if (!looks_like_sqlite(o.journal_file)) {
    std::fprintf(stderr, "ptsurg: error: %s: not an alarm journal (not an SQLite database)\n",
                 o.journal_file.c_str());
    return 1;
  }
  journal::AlarmJournal j(o.journal_file);
  const std::vector<journal::JournalRow> rows = j.ok() ? j.history() : std::vector<journal::JournalRow>{};
  if (!j.ok()) {
    std::fprintf(stderr, "ptsurg: error: %s: %s\n", o.journal_file.c_str(), j.error().c_str());
    return 1;
  }
  if (o.json) {
    JsonWriter w;
    w.begin_object();
    w.member("journal", o.journal_file);
    w.key("entries").begin_array();
    for (const auto& r : rows) {
      w.begin_object();
      w.member("seq", static_cast<long long>(r.seq));
      w.member("table", r.table);
      w.member("wall_time", r.wall_time);
      w.member("t_s", r.t_s);
      w.member("event", r.event);
      w.member("alarm_id", fmt::format("{:08x}", r.alarm_id));
      if (r.table == "alarm_transitions") {
        w.member("from_state", r.from_state);
        w.member("to_state", r.to_state);
        w.member("code", r.code_name);
        w.member("channel", r.channel);
        w.member("priority", r.priority);
        w.member("kind", r.kind);
        w.member("count", static_cast<long long>(r.count));
      }
      w.member("message", r.message);
      w.member("operator", r.operator_id);
      w.end_object();
    }
    w.end_array();
    w.end_object();
    std::fputs((w.str() + "\n").c_str(), stdout);
    return 0;
  }
  std::fputs(fmt::format("{:>5}  {:>10}  {:<13} {:<8}  {:<22} {:<18} {:<7} {:<25} {:<10} {}\n", "seq", "t (s)",
                         "event", "id", "condition", "channel", "prio", "state", "operator", "message")
                 .c_str(),
             stdout);
  for (const auto& r : rows) {
    const bool transition = r.table == "alarm_transitions";
    const std::string state = transition ? r.from_state + " -> " + r.to_state : "";
    std::fputs(fmt::format("{:>5}  {:>10.3f}  {:<13} {:08x}  {:<22} {:<18} {:<7} {:<25} {:<10} {}\n", r.seq, r.t_s,
                           transition ? r.event : "command " + r.event, r.alarm_id, r.code_name, r.channel,
                           r.priority, state, r.operator_id.empty() ? "-" : r.operator_id, r.message)
                   .c_str(),
               stdout);
  }
  std::fputs(fmt::format("{} entries in {}\n", rows.size(), o.journal_file).c_str(), stdout);
  return 0;
}

}  // namespace ptsurg::cli
