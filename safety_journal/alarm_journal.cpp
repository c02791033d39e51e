#include "safety_journal/alarm_journal.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>

namespace ptsurg::journal {

namespace safety = core::safety;

std::string_view to_string(SafetyAction a) {
  switch (a) {
    case SafetyAction::kHold: return "HOLD";
    case SafetyAction::kResume: return "RESUME";
    case SafetyAction::kStop: return "STOP";
  }
  return "?";
}

namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
INSERT OR IGNORE INTO meta(key, value) VALUES('schema_version', '1');
CREATE TABLE IF NOT EXISTS alarm_transitions(
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  wall_time TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  t_s REAL NOT NULL,
  event TEXT NOT NULL,
  from_state TEXT NOT NULL,
  to_state TEXT NOT NULL,
  alarm_id INTEGER NOT NULL,
  code INTEGER NOT NULL,
  code_name TEXT NOT NULL,
  channel TEXT NOT NULL,
  kind TEXT NOT NULL,
  priority TEXT NOT NULL,
  base_priority TEXT NOT NULL,
  first_s REAL, onset_s REAL, raised_s REAL, last_s REAL,
  count INTEGER NOT NULL,
  value REAL,
  message TEXT NOT NULL,
  operator TEXT);
CREATE INDEX IF NOT EXISTS alarm_transitions_by_alarm ON alarm_transitions(alarm_id, seq);
CREATE TABLE IF NOT EXISTS safety_commands(
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  wall_time TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  t_s REAL NOT NULL,
  action TEXT NOT NULL,
  alarm_id INTEGER,
  reason TEXT NOT NULL,
  operator TEXT);
)sql";

/// A prepared statement, finalized on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  bool ok() const { return rc_ == SQLITE_OK || rc_ == SQLITE_ROW || rc_ == SQLITE_DONE; }
  int rc() const { return rc_; }
  void bind(int i, double v) {
    if (ok()) rc_ = std::isnan(v) ? sqlite3_bind_null(stmt_, i) : sqlite3_bind_double(stmt_, i, v);
  }
  void bind(int i, std::int64_t v) {
    if (ok()) rc_ = sqlite3_bind_int64(stmt_, i, v);
  }
  void bind(int i, std::string_view v) {
    if (ok()) rc_ = sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  }
  void bind_null(int i) {
    if (ok()) rc_ = sqlite3_bind_null(stmt_, i);
  }
  /// One step: true while a row is available.
  bool step() {
    if (!ok()) return false;
    rc_ = sqlite3_step(stmt_);
    return rc_ == SQLITE_ROW;
  }
  /// Runs to completion (INSERT etc.); true when done without error.
  bool run() {
    step();
    return rc_ == SQLITE_DONE;
  }
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    rc_ = SQLITE_OK;
  }
  double real(int c) const {
    return sqlite3_column_type(stmt_, c) == SQLITE_NULL ? std::numeric_limits<double>::quiet_NaN()
                                                        : sqlite3_column_double(stmt_, c);
  }
  std::int64_t integer(int c) const { return sqlite3_column_int64(stmt_, c); }
  std::string text(int c) const {
    const auto* p = sqlite3_column_text(stmt_, c);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c)))
             : std::string();
  }
  std::string error() const { return sqlite3_errmsg(db_); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  int rc_ = SQLITE_OK;
};

}  // namespace

AlarmJournal::AlarmJournal(std::string path) : path_(std::move(path)) {
  try {
    const int rc = sqlite3_open_v2(path_.c_str(), &db_,
                                   SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                                   nullptr);
    if (rc != SQLITE_OK) {
      fail(std::string("cannot open: ") + (db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc)));
      return;
    }
    sqlite3_extended_result_codes(db_, 1);
    sqlite3_busy_timeout(db_, 1000);
    {
      Statement mode(db_, "PRAGMA journal_mode=WAL");
      if (!mode.step() || mode.text(0) != "wal") {
        fail("cannot switch to WAL: " + mode.error());
        return;
      }
    }
    {
      Statement check(db_, "PRAGMA quick_check");
      if (!check.step() || check.text(0) != "ok") {
        fail("integrity check failed: " + (check.ok() ? check.text(0) : check.error()));
        return;
      }
    }
    if (!exec("PRAGMA synchronous=NORMAL") || !exec(kSchema)) return;
  } catch (const std::exception& e) {
    fail(e.what());
  }
}

AlarmJournal::~AlarmJournal() {
  if (db_) sqlite3_close_v2(db_);
}

bool AlarmJournal::fail(const std::string& what) {
  if (error_.empty()) error_ = path_ + ": " + what;
  return false;
}

bool AlarmJournal::exec(const char* sql) {
  if (!db_) return false;
  char* msg = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
    const std::string m = msg ? msg : sqlite3_errmsg(db_);
    sqlite3_free(msg);
    return fail(m);
  }
  return true;
}

std::string AlarmJournal::journal_mode() {
  if (!ok()) return {};
  Statement s(db_, "PRAGMA journal_mode");
  return s.step() ? s.text(0) : std::string();
}

bool AlarmJournal::append(std::span<const safety::AlarmTransition> batch, std::string_view operator_id) {
  if (!ok()) return false;
  if (batch.empty()) return true;
  try {
    bool high = false;
    for (const auto& t : batch) high = high || t.alarm.priority == safety::Priority::kHigh;
    if (!exec(high ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL")) return false;
    if (!exec("BEGIN IMMEDIATE")) return false;
    Statement ins(db_,
                  "INSERT INTO alarm_transitions(t_s, event, from_state, to_state, alarm_id, code, "
                  "code_name, channel, kind, priority, base_priority, first_s, onset_s, raised_s, "
                  "last_s, count, value, message, operator) "
                  "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19)");
    for (const auto& t : batch) {
      const safety::Alarm& a = t.alarm;
      ins.bind(1, t.t_s);
      ins.bind(2, safety::to_string(t.what));
      ins.bind(3, safety::to_string(t.from));
      ins.bind(4, safety::to_string(t.to));
      ins.bind(5, static_cast<std::int64_t>(a.id));
      ins.bind(6, static_cast<std::int64_t>(a.code));
      ins.bind(7, safety::to_string(a.code));
      ins.bind(8, a.channel.view());
      ins.bind(9, safety::to_string(a.kind));
      ins.bind(10, safety::to_string(a.priority));
      ins.bind(11, safety::to_string(a.base_priority));
      ins.bind(12, a.first_s);
      ins.bind(13, a.onset_s);
      ins.bind(14, a.raised_s);
      ins.bind(15, a.last_s);
      ins.bind(16, static_cast<std::int64_t>(a.count));
      ins.bind(17, a.value);
      ins.bind(18, a.message.view());
      const bool by_operator = t.what == safety::TransitionKind::kAcknowledged ||
                               t.what == safety::TransitionKind::kAudioPaused;
      if (by_operator && !operator_id.empty())
        ins.bind(19, operator_id);
      else
        ins.bind_null(19);
      if (!ins.run()) {
        const std::string e = ins.error();
        exec("ROLLBACK");
        return fail("cannot write an alarm transition: " + e);
      }
      ins.reset();
    }
    if (!exec("COMMIT")) {
      exec("ROLLBACK");
      return false;
    }
    return true;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

bool AlarmJournal::append_command(double t_s, SafetyAction action, safety::AlarmId cause,
                                  std::string_view reason, std::string_view operator_id) {
  if (!ok()) return false;
  try {
    if (!exec("PRAGMA synchronous=FULL")) return false;  // a safety command is always durable
    Statement ins(db_,
                  "INSERT INTO safety_commands(t_s, action, alarm_id, reason, operator) "
                  "VALUES(?1, ?2, ?3, ?4, ?5)");
    ins.bind(1, t_s);
    ins.bind(2, to_string(action));
    if (cause != 0)
      ins.bind(3, static_cast<std::int64_t>(cause));
    else
      ins.bind_null(3);
    ins.bind(4, reason);
    if (operator_id.empty())
      ins.bind_null(5);
    else
      ins.bind(5, operator_id);
    if (!ins.run()) return fail("cannot write a safety command: " + ins.error());
    return true;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

std::vector<safety::Alarm> AlarmJournal::open_alarms() {
  std::vector<safety::Alarm> out;
  if (!ok()) return out;
  try {
    Statement q(db_,
                "SELECT alarm_id, code, channel, kind, priority, base_priority, to_state, first_s, "
                "onset_s, raised_s, last_s, count, value, message FROM alarm_transitions t "
                "WHERE seq = (SELECT MAX(seq) FROM alarm_transitions u WHERE u.alarm_id = t.alarm_id) "
                "AND to_state != 'cleared' ORDER BY seq");
    while (q.step()) {
      safety::Alarm a;
      a.id = static_cast<safety::AlarmId>(q.integer(0));
      const auto code = safety::code_from_number(static_cast<int>(q.integer(1)));
      const auto kind = safety::kind_from_string(q.text(3));
      const auto priority = safety::priority_from_string(q.text(4));
      const auto base = safety::priority_from_string(q.text(5));
      const auto state = safety::state_from_string(q.text(6));
      if (!code || !kind || !priority || !base || !state) continue;  // a row from a newer schema
      a.code = *code;
      a.channel.assign(q.text(2));
      a.kind = *kind;
      a.priority = *priority;
      a.base_priority = *base;
      a.state = *state;
      a.first_s = q.real(7);
      a.onset_s = q.real(8);
      a.raised_s = q.real(9);
      a.last_s = q.real(10);
      a.count = static_cast<std::uint32_t>(q.integer(11));
      a.value = q.real(12);
      a.message.assign(q.text(13));
      out.push_back(a);
    }
    if (q.rc() != SQLITE_DONE) fail("cannot read the journal: " + q.error());
  } catch (const std::exception& e) {
    fail(e.what());
  }
  return out;
}

std::vector<JournalRow> AlarmJournal::history() {
  std::vector<JournalRow> out;
  if (!ok()) return out;
  try {
    Statement q(db_,
                "SELECT seq, wall_time, t_s, event, from_state, to_state, alarm_id, code_name, channel, "
                "priority, kind, message, operator, count, onset_s FROM alarm_transitions ORDER BY seq");
    while (q.step()) {
      JournalRow r;
      r.seq = q.integer(0);
      r.table = "alarm_transitions";
      r.wall_time = q.text(1);
      r.t_s = q.real(2);
      r.event = q.text(3);
      r.from_state = q.text(4);
      r.to_state = q.text(5);
      r.alarm_id = static_cast<safety::AlarmId>(q.integer(6));
      r.code_name = q.text(7);
      r.channel = q.text(8);
      r.priority = q.text(9);
      r.kind = q.text(10);
      r.message = q.text(11);
      r.operator_id = q.text(12);
      r.count = static_cast<std::uint32_t>(q.integer(13));
      r.onset_s = q.real(14);
      out.push_back(std::move(r));
    }
    Statement c(db_, "SELECT seq, wall_time, t_s, action, alarm_id, reason, operator FROM safety_commands ORDER BY seq");
    while (c.step()) {
      JournalRow r;
      r.seq = c.integer(0);
      r.table = "safety_commands";
      r.wall_time = c.text(1);
      r.t_s = c.real(2);
      r.event = c.text(3);
      r.alarm_id = static_cast<safety::AlarmId>(c.integer(4));
      r.message = c.text(5);
      r.operator_id = c.text(6);
      out.push_back(std::move(r));
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const JournalRow& a, const JournalRow& b) { return a.t_s < b.t_s; });
  } catch (const std::exception& e) {
    fail(e.what());
  }
  return out;
}

}  // namespace ptsurg::journal
