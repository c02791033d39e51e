// The alarm journal (SQLite, WAL): WAL mode on, one row per transition,
// acknowledgement and safety command, a high-priority entry committed (visible to
// another connection) before step() returns it, latched and active alarms reloaded
// after a reopen, and a corrupt or unwritable journal turned into a high-priority
// technical alarm while the supervisor keeps running in memory.

#include "safety_journal/journaled_supervisor.hpp"

#include <catch2/catch.hpp>
#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace ptsurg::core::safety;
using ptsurg::core::Vec2;
using ptsurg::journal::AlarmJournal;
using ptsurg::journal::JournaledSupervisor;
using ptsurg::journal::SafetyAction;

namespace {

constexpr double kDt = 1e-3;

struct TempDir {
  fs::path path;
  TempDir() {
    static int n = 0;
    path = fs::temp_directory_path() / ("ptsurg_journal_test_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

SupervisorSetup setup() {
  SupervisorSetup s;
  s.observer_tp_s = 0.2;
  s.controller_tp_s = 0.2;
  s.output_delay_nominal_s = Vec2(0.001, 0.001);
  return s;
}

SupervisorInput at_rest() {
  SupervisorInput in;
  in.has_estimate = true;
  in.has_reference = true;
  return in;
}

/// A sensor jump of −0.1 rad on joint 2 from t = 0.01 s: raises the high-priority alarm.
SupervisorInput jumped() {
  SupervisorInput in = at_rest();
  in.fs_hat(1) = -0.1;
  return in;
}

/// Scalar query on a second, independent connection.
std::string query(const std::string& file, const std::string& sql) {
  sqlite3* db = nullptr;
  std::string out;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW) {
      const auto* p = sqlite3_column_text(st, 0);
      out = p ? reinterpret_cast<const char*>(p) : "";
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return out;
}

const AlarmTransition* find(std::span<const AlarmTransition> ts, ConditionCode code, TransitionKind what) {
  for (const auto& t : ts)
    if (t.alarm.code == code && t.what == what) return &t;
  return nullptr;
}

}  // namespace

TEST_CASE("the journal is in WAL mode and has its schema", "[journal]") {
  TempDir tmp;
  const std::string f = tmp.file("alarms.db");
  AlarmJournal j(f);
  REQUIRE(j.ok());
  CHECK(j.journal_mode() == "wal");
  CHECK(query(f, "PRAGMA journal_mode") == "wal");  // persistent in the file
  CHECK(query(f, "SELECT value FROM meta WHERE key = 'schema_version'") == "1");
  CHECK(query(f, "SELECT count(*) FROM alarm_transitions") == "0");
}

TEST_CASE("one row per transition, acknowledgement and safety command, high priority committed before it is returned",
          "[journal]") {
  TempDir tmp;
  const std::string f = tmp.file("alarms.db");
  JournaledSupervisor s(SafetyConfig{}, setup(), f, 0.0);
  REQUIRE(s.journal_ok());
  CHECK(s.restored().empty());
  const AlarmTransition* raised = nullptr;
  double t = 0.0;
  for (int k = 0; k < 100 && !raised; ++k) {
    t = k * kDt;
    const auto ts = s.step(k < 10 ? at_rest() : jumped(), t);
    raised = find(ts, ConditionCode::kSensorFault, TransitionKind::kRaised);
    if (raised) {
      // step() has returned it: another connection already sees it.
      CHECK(query(f, "SELECT count(*) FROM alarm_transitions WHERE event = 'raised' AND priority = 'high'") == "1");
      CHECK(query(f, "SELECT message FROM alarm_transitions ORDER BY seq DESC LIMIT 1") ==
            std::string(raised->alarm.message.view()));
    }
  }
  REQUIRE(raised != nullptr);
  const AlarmId id = raised->alarm.id;
  for (int k = 1; k <= 700; ++k) s.step(at_rest(), t + k * kDt);  // the estimate clears: latched
  const auto ack = s.acknowledge(id, t + 1.0, "dr.lee");
  REQUIRE(ack.size() == 1);
  CHECK(s.command(SafetyAction::kHold, id, t + 1.1, "sensor fault on segment 2", "dr.lee").empty());

  CHECK(query(f, "SELECT count(*) FROM alarm_transitions") == "3");  // raised, latched, acknowledged
  CHECK(query(f, "SELECT group_concat(event, ',') FROM (SELECT event FROM alarm_transitions ORDER BY seq)") ==
        "raised,latched,acknowledged");
  CHECK(query(f, "SELECT operator FROM alarm_transitions WHERE event = 'acknowledged'") == "dr.lee");
  CHECK(query(f, "SELECT alarm_id FROM alarm_transitions WHERE event = 'acknowledged'") == std::to_string(id));
  CHECK(query(f, "SELECT action || ' ' || alarm_id || ' ' || operator FROM safety_commands") ==
        "HOLD " + std::to_string(id) + " dr.lee");
  const auto rows = s.journal().history();
  REQUIRE(rows.size() == 4);
  CHECK(rows[0].event == "raised");
  CHECK(rows[3].table == "safety_commands");
  CHECK(rows[3].event == "HOLD");
}

TEST_CASE("reopening reloads the active and latched alarms", "[journal]") {
  TempDir tmp;
  const std::string f = tmp.file("alarms.db");
  AlarmId sensor = 0, actuator = 0;
  std::string message;
  {
    JournaledSupervisor s(SafetyConfig{}, setup(), f, 0.0);
    for (int k = 0; k < 1500; ++k) {
      const double t = k * kDt;
      SupervisorInput in = at_rest();
      if (t >= 0.01 && t < 0.1) in.fs_hat(1) = -0.1;  // joint 2: jump, gone → latched
      if (t >= 0.5) in.fa_hat(0) = 0.05;              // joint 1: actuator fault, still active
      s.step(in, t);
    }
    sensor = alarm_id(ConditionCode::kSensorFault, "theta_2");
    actuator = alarm_id(ConditionCode::kActuatorFault, "theta_1");
    REQUIRE(s.supervisor().model().find(sensor)->state == AlarmState::kLatched);
    REQUIRE(s.supervisor().model().find(actuator)->state == AlarmState::kActive);
    message = std::string(s.supervisor().model().find(sensor)->message.view());
  }  // the supervisor "crashes" here: nothing but the journal survives

  JournaledSupervisor again(SafetyConfig{}, setup(), f, 100.0);
  REQUIRE(again.journal_ok());
  REQUIRE(again.restored().size() == 2);
  for (const auto& t : again.restored()) CHECK(t.what == TransitionKind::kRestored);
  const Alarm* rs = again.supervisor().model().find(sensor);
  const Alarm* ra = again.supervisor().model().find(actuator);
  REQUIRE(rs);
  REQUIRE(ra);
  CHECK(rs->state == AlarmState::kLatched);
  CHECK(rs->message == std::string_view(message));
  CHECK(rs->priority == Priority::kHigh);
  CHECK(rs->count == 1);
  CHECK(rs->first_s == Approx(0.015).margin(1e-9));
  CHECK(ra->state == AlarmState::kLatched);  // active before the restart: latched after it
  CHECK(std::isnan(ra->value) == false);

  // Acknowledged, they stay cleared across the next restart.
  again.acknowledge(sensor, 101.0, "dr.lee");
  again.acknowledge(actuator, 101.0, "dr.lee");
  JournaledSupervisor third(SafetyConfig{}, setup(), f, 200.0);
  CHECK(third.restored().empty());
}

TEST_CASE("a corrupt journal file becomes a high-priority technical alarm and the supervisor keeps running", "[journal]") {
  TempDir tmp;
  const std::string f = tmp.file("alarms.db");
  SECTION("garbage from the start") {
    std::mt19937 rng(1234);  // fixed seed
    std::ofstream out(f, std::ios::binary);
    for (int i = 0; i < 64 * 1024; ++i) out.put(static_cast<char>(rng() & 0xFF));
  }
  SECTION("a valid journal whose pages are overwritten with garbage") {
    {
      JournaledSupervisor s(SafetyConfig{}, setup(), f, 0.0);
      for (int k = 0; k < 100; ++k) s.step(k < 10 ? at_rest() : jumped(), k * kDt);
    }
    REQUIRE(fs::file_size(f) > 0);
    std::fstream io(f, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(0);
    for (int i = 0; i < 200; ++i) io.put('\x5A');  // the header and the start of page 1
  }
  JournaledSupervisor s(SafetyConfig{}, setup(), f, 0.0);
  CHECK_FALSE(s.journal_ok());
  INFO(s.journal_error());
  CHECK(s.journal_error().find(f) == 0);
  const AlarmTransition* j = find(s.restored(), ConditionCode::kJournalFailure, TransitionKind::kRaised);
  REQUIRE(j != nullptr);
  CHECK(j->alarm.priority == Priority::kHigh);
  CHECK(j->alarm.kind == AlarmKind::kTechnical);
  CHECK(std::string(j->alarm.message.view()).rfind("Alarm journal failure \u2014 ", 0) == 0);

  // In memory from here on: alarms are still raised and returned, nothing throws.
  const AlarmTransition* raised = nullptr;
  for (int k = 0; k < 100 && !raised; ++k)
    raised = find(s.step(k < 10 ? at_rest() : jumped(), k * kDt), ConditionCode::kSensorFault, TransitionKind::kRaised);
  CHECK(raised != nullptr);
  CHECK(s.acknowledge(alarm_id(ConditionCode::kJournalFailure, "journal"), 1.0, "tech").size() == 1);
  CHECK(s.command(SafetyAction::kHold, 0, 1.0, "x", "").empty());  // journal down: not written, no throw
}

TEST_CASE("an unwritable journal path becomes the same alarm", "[journal]") {
  TempDir tmp;
  for (const std::string f : {tmp.file("no/such/dir/alarms.db"), tmp.path.string() /* a directory */}) {
    INFO(f);
    JournaledSupervisor s(SafetyConfig{}, setup(), f, 0.0);
    CHECK_FALSE(s.journal_ok());
    CHECK(find(s.restored(), ConditionCode::kJournalFailure, TransitionKind::kRaised) != nullptr);
    CHECK_NOTHROW(s.step(at_rest(), 0.0));
  }
}

TEST_CASE("a write that fails mid-run raises the alarm in the same batch", "[journal]") {
  TempDir tmp;
  const std::string f = tmp.file("alarms.db");
  JournaledSupervisor s(SafetyConfig{}, setup(), f, 0.0);
  REQUIRE(s.journal_ok());
  s.step(at_rest(), 0.0);
  // Take the table away from under the supervisor (another process damaging the file
  // would do the same): the next INSERT fails.
  {
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open(f.c_str(), &db) == SQLITE_OK);
    CHECK(sqlite3_exec(db, "DROP TABLE alarm_transitions", nullptr, nullptr, nullptr) == SQLITE_OK);
    sqlite3_close(db);
  }
  std::span<const AlarmTransition> ts;
  for (int k = 1; k < 100; ++k) {
    ts = s.step(k < 10 ? at_rest() : jumped(), k * kDt);
    if (!ts.empty()) break;
  }
  CHECK_FALSE(s.journal_ok());
  CHECK(find(ts, ConditionCode::kSensorFault, TransitionKind::kRaised) != nullptr);  // still returned
  CHECK(find(ts, ConditionCode::kJournalFailure, TransitionKind::kRaised) != nullptr);
}
