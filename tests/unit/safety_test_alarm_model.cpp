// The alarm model after IEC 60601-1-8: latch, acknowledge, clear, escalate,
// audio-pause expiry, restore after a restart; stable ids (checked against an
// independent FNV-1a over the same bytes) and inline messages cut at UTF-8 boundaries.
// Linked to ptsurg_core_safety only.

#include "core/safety/alarm_model.hpp"

#include "tests/support/alloc_counter.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

using namespace ptsurg::core::safety;
using ptsurg::core::ConfigError;

namespace {

AlarmModelConfig config(double escalate_after_s = 10.0, double audio_pause_s = 120.0) {
  AlarmModelConfig c;
  c.escalate_after_s = escalate_after_s;
  c.audio_pause_s = audio_pause_s;
  return c;
}

/// The kinds of the last batch, in order.
std::vector<TransitionKind> kinds(const AlarmModel& m) {
  std::vector<TransitionKind> k;
  for (const auto& t : m.transitions()) k.push_back(t.what);
  return k;
}

/// Reference FNV-1a 32 over a std::string, written independently of alarm.cpp.
std::uint32_t fnv1a(const std::string& s) {
  std::uint64_t h = 0x811C9DC5u;
  for (unsigned char c : s) h = ((h ^ c) * 0x01000193u) & 0xFFFFFFFFu;
  return static_cast<std::uint32_t>(h);
}

}  // namespace

TEST_CASE("alarm ids are stable: FNV-1a of \"<code>:<channel>\"", "[safety]") {
  CHECK(alarm_id(ConditionCode::kSensorFault, "theta_2") == fnv1a("101:theta_2"));
  CHECK(alarm_id(ConditionCode::kServiceLost, "controller") == fnv1a("203:controller"));
  CHECK(alarm_id(ConditionCode::kSensorFault, "theta_1") != alarm_id(ConditionCode::kSensorFault, "theta_2"));
  CHECK(alarm_id(ConditionCode::kSensorFault, "theta_1") != alarm_id(ConditionCode::kActuatorFault, "theta_1"));
  // Pinned values: ids are in the journal and on the Alarm topic, they must never change.
  CHECK(alarm_id(ConditionCode::kSensorFault, "theta_1") == 0xD58886B1u);
  CHECK(fnv1a("") == 0x811C9DC5u);  // the reference itself: FNV-1a of "" is the offset basis
  CHECK(fnv1a("a") == 0xE40C292Cu);  // published test vector

  AlarmModel a(config()), b(config());
  const auto sa = a.add(ConditionCode::kActuatorFault, "theta_1");
  b.add(ConditionCode::kSensorFault, "theta_1");
  const auto sb = b.add(ConditionCode::kActuatorFault, "theta_1");
  CHECK(a.alarm(sa).id == b.alarm(sb).id);  // registration order does not matter
  CHECK_THROWS_AS(a.add(ConditionCode::kActuatorFault, "theta_1"), std::invalid_argument);
  CHECK_THROWS_AS(a.add(ConditionCode::kActuatorFault, ""), std::invalid_argument);
}

TEST_CASE("condition codes, priorities and kinds", "[safety]") {
  CHECK(kind_of(ConditionCode::kSensorFault) == AlarmKind::kControl);
  CHECK(kind_of(ConditionCode::kActuatorFault) == AlarmKind::kControl);
  CHECK(kind_of(ConditionCode::kPtDeadlineMissed) == AlarmKind::kControl);
  CHECK(kind_of(ConditionCode::kSaturationPersistent) == AlarmKind::kTechnical);
  CHECK(kind_of(ConditionCode::kInvalidData) == AlarmKind::kTechnical);
  CHECK(priority_of(ConditionCode::kSensorFault) == Priority::kHigh);
  CHECK(priority_of(ConditionCode::kServiceLost) == Priority::kHigh);
  CHECK(priority_of(ConditionCode::kJournalFailure) == Priority::kHigh);
  CHECK(priority_of(ConditionCode::kActuatorFault) == Priority::kMedium);
  CHECK(priority_of(ConditionCode::kInvalidData) == Priority::kLow);
  for (int c : {101, 102, 103, 201, 202, 203, 204, 205, 206, 207}) {
    const auto code = code_from_number(c);
    REQUIRE(code);
    CHECK(static_cast<int>(*code) == c);
    CHECK(to_string(*code) != "?");
  }
  CHECK_FALSE(code_from_number(0));
  for (auto p : {Priority::kLow, Priority::kMedium, Priority::kHigh}) CHECK(priority_from_string(to_string(p)) == p);
  for (auto s : {AlarmState::kCleared, AlarmState::kActive, AlarmState::kLatched, AlarmState::kAcknowledged})
    CHECK(state_from_string(to_string(s)) == s);
}

TEST_CASE("a high-priority alarm latches until acknowledged", "[safety]") {
  AlarmModel m(config());
  const auto s = m.add(ConditionCode::kSensorFault, "theta_2");
  REQUIRE(m.alarm(s).priority == Priority::kHigh);

  m.begin_batch();
  m.raise(s, 35.005, 35.0, -0.104, "Sensor fault on segment 2 bending angle — estimated -0.10 rad");
  REQUIRE(kinds(m) == std::vector{TransitionKind::kRaised});
  const Alarm& a = m.alarm(s);
  CHECK(a.state == AlarmState::kActive);
  CHECK(a.count == 1);
  CHECK(a.first_s == 35.005);
  CHECK(a.onset_s == 35.0);
  CHECK(a.audible(35.005));
  CHECK(m.transitions()[0].from == AlarmState::kCleared);
  CHECK(m.transitions()[0].to == AlarmState::kActive);

  m.begin_batch();
  m.refresh(s, 35.2, -0.11);
  CHECK(m.transitions().empty());
  CHECK(a.last_s == 35.2);
  CHECK(a.value == -0.11);  // signed peak
  m.refresh(s, 35.3, 0.05);
  CHECK(a.value == -0.11);

  m.begin_batch();
  m.clear(s, 36.0);  // condition gone: the signal stays
  REQUIRE(kinds(m) == std::vector{TransitionKind::kLatched});
  CHECK(a.state == AlarmState::kLatched);
  CHECK(a.open());

  m.begin_batch();
  CHECK(m.acknowledge(a.id, 40.0));
  REQUIRE(kinds(m) == std::vector{TransitionKind::kAcknowledged});
  CHECK(m.transitions()[0].from == AlarmState::kLatched);
  CHECK(a.state == AlarmState::kCleared);
  CHECK_FALSE(m.acknowledge(a.id, 41.0));  // nothing left to acknowledge

  m.begin_batch();
  m.raise(s, 42.2, 41.9, -0.05, "again");
  CHECK(a.state == AlarmState::kActive);
  CHECK(a.count == 2);
  CHECK(a.first_s == 35.005);
  CHECK(a.raised_s == 42.2);
}

TEST_CASE("a latched alarm that recurs becomes active again (count + 1)", "[safety]") {
  AlarmModel m(config());
  const auto s = m.add(ConditionCode::kServiceLost, "controller");
  m.raise(s, 1.0, 0.9, 0.4, "Controller lost");
  m.clear(s, 2.0);
  REQUIRE(m.alarm(s).state == AlarmState::kLatched);
  m.begin_batch();
  m.raise(s, 3.0, 2.9, 0.4, "Controller lost");
  REQUIRE(kinds(m) == std::vector{TransitionKind::kRaised});
  CHECK(m.transitions()[0].from == AlarmState::kLatched);
  CHECK(m.alarm(s).count == 2);
}

TEST_CASE("medium and low alarms do not latch, acknowledged alarms clear with the condition", "[safety]") {
  AlarmModel m(config(0.0));
  const auto med = m.add(ConditionCode::kActuatorFault, "theta_1");
  const auto low = m.add(ConditionCode::kInvalidData, "StateEstimate");
  m.raise(med, 1.0, 0.9, 0.03, "a");
  m.raise(low, 1.0, 1.0, 1, "b");
  m.begin_batch();
  m.clear(med, 2.0);
  m.clear(low, 2.0);
  CHECK(kinds(m) == std::vector{TransitionKind::kCleared, TransitionKind::kCleared});
  CHECK(m.alarm(med).state == AlarmState::kCleared);

  m.raise(med, 3.0, 3.0, 0.03, "a");
  m.begin_batch();
  CHECK(m.acknowledge(m.alarm(med).id, 3.5));
  CHECK(m.alarm(med).state == AlarmState::kAcknowledged);
  CHECK_FALSE(m.alarm(med).audible(3.5));
  m.raise(med, 3.6, 3.6, 0.04, "ignored: already on");  // still present: no new episode
  CHECK(m.alarm(med).count == 2);
  m.begin_batch();
  m.clear(med, 4.0);
  CHECK(kinds(m) == std::vector{TransitionKind::kCleared});
  CHECK(m.transitions()[0].from == AlarmState::kAcknowledged);

  // A high alarm acknowledged while its condition persists clears (no latch) when it ends.
  const auto high = m.add(ConditionCode::kSensorFault, "theta_1");
  m.raise(high, 5.0, 5.0, 0.1, "s");
  m.acknowledge(m.alarm(high).id, 5.5);
  m.begin_batch();
  m.clear(high, 6.0);
  CHECK(kinds(m) == std::vector{TransitionKind::kCleared});
  CHECK(m.alarm(high).state == AlarmState::kCleared);
}

TEST_CASE("a medium alarm that persists unacknowledged escalates to high and then latches", "[safety]") {
  AlarmModel m(config(10.0));
  const auto s = m.add(ConditionCode::kActuatorFault, "theta_1");
  m.raise(s, 20.114, 20.094, 0.031, "Actuator fault on segment 1");
  m.begin_batch();
  m.tick(30.113);
  CHECK(m.transitions().empty());
  CHECK(m.alarm(s).priority == Priority::kMedium);
  m.tick(30.114);
  REQUIRE(kinds(m) == std::vector{TransitionKind::kEscalated});
  CHECK(m.alarm(s).priority == Priority::kHigh);
  CHECK(m.alarm(s).base_priority == Priority::kMedium);
  m.begin_batch();
  m.tick(40.0);  // once
  CHECK(m.transitions().empty());
  m.clear(s, 41.0);
  CHECK(m.alarm(s).state == AlarmState::kLatched);  // escalated to high: it latches
  m.acknowledge(m.alarm(s).id, 42.0);
  m.raise(s, 43.0, 43.0, 0.03, "again");
  CHECK(m.alarm(s).priority == Priority::kMedium);  // a new episode starts at the base priority

  SECTION("an acknowledged alarm does not escalate") {
    m.acknowledge(m.alarm(s).id, 43.5);
    m.begin_batch();
    m.tick(60.0);
    CHECK(m.transitions().empty());
    CHECK(m.alarm(s).priority == Priority::kMedium);
  }
  SECTION("escalate_after_s = 0 disables escalation") {
    AlarmModel never(config(0.0));
    const auto n = never.add(ConditionCode::kActuatorFault, "theta_1");
    never.raise(n, 0.0, 0.0, 0.03, "x");
    never.tick(1e6);
    CHECK(never.alarm(n).priority == Priority::kMedium);
  }
}

TEST_CASE("audio paused expires by itself", "[safety]") {
  AlarmModel m(config(0.0, 120.0));  // no escalation here: it would end b's pause
  const auto a = m.add(ConditionCode::kSensorFault, "theta_1");
  const auto b = m.add(ConditionCode::kActuatorFault, "theta_1");
  const auto c = m.add(ConditionCode::kInvalidData, "StateEstimate");
  m.raise(a, 1.0, 1.0, 0.1, "a");
  m.raise(b, 1.0, 1.0, 0.05, "b");
  m.begin_batch();
  CHECK(m.pause_audio(2.0) == 2);
  CHECK(kinds(m) == std::vector{TransitionKind::kAudioPaused, TransitionKind::kAudioPaused});
  CHECK_FALSE(m.alarm(a).audible(2.0));
  CHECK(m.alarm(a).state == AlarmState::kActive);  // paused, not acknowledged
  m.raise(c, 3.0, 3.0, 1, "new condition during the pause");
  CHECK(m.alarm(c).audible(3.0));

  m.begin_batch();
  m.tick(121.999);
  CHECK(m.transitions().empty());
  m.clear(b, 100.0);  // b ended during the pause
  m.begin_batch();
  m.tick(122.0);
  REQUIRE(kinds(m) == std::vector{TransitionKind::kAudioResumed});  // only the one still active
  CHECK(m.transitions()[0].alarm.id == m.alarm(a).id);
  CHECK(m.alarm(a).audible(122.0));

  SECTION("escalation ends the pause of that alarm") {
    AlarmModel e(config(10.0, 120.0));
    const auto d = e.add(ConditionCode::kPtDeadlineMissed, "tracking_error");
    e.raise(d, 200.0, 200.0, 0.03, "d");
    e.pause_audio(201.0);
    CHECK_FALSE(e.alarm(d).audible(205.0));
    e.tick(210.0);
    CHECK(e.alarm(d).priority == Priority::kHigh);
    CHECK(e.alarm(d).audible(210.0));
  }
  SECTION("configuration") {
    CHECK_THROWS_AS(AlarmModel(config(10.0, 0.0)), ConfigError);
    CHECK_THROWS_AS(AlarmModel(config(10.0, 601.0)), ConfigError);
    CHECK_THROWS_AS(AlarmModel(config(-1.0)), ConfigError);
    try {
      config(10.0, 0.0).validate();
    } catch (const ConfigError& e) {
      CHECK(e.key() == "safety.alarms.audio_pause_s");
    }
  }
}

TEST_CASE("restore after a restart: active and latched come back latched", "[safety]") {
  AlarmModel before(config());
  const auto s = before.add(ConditionCode::kActuatorFault, "theta_1");
  const auto l = before.add(ConditionCode::kSensorFault, "theta_2");
  const auto k = before.add(ConditionCode::kPtDeadlineMissed, "tracking_error");
  before.raise(s, 20.1, 20.09, 0.031, "Actuator fault on segment 1");
  before.raise(l, 35.0, 35.0, -0.1, "Sensor fault on segment 2");
  before.clear(l, 36.0);
  before.raise(k, 0.2, 0.0, 0.03, "PT");
  before.acknowledge(before.alarm(k).id, 0.5);

  AlarmModel after(config());
  after.add(ConditionCode::kSensorFault, "theta_2");
  after.add(ConditionCode::kActuatorFault, "theta_1");
  after.add(ConditionCode::kPtDeadlineMissed, "tracking_error");
  after.begin_batch();
  for (const Alarm& a : before.alarms()) CHECK(after.restore(a, 100.0));
  CHECK(kinds(after) == std::vector(3, TransitionKind::kRestored));
  const Alarm* ra = after.find(before.alarm(s).id);
  const Alarm* rl = after.find(before.alarm(l).id);
  const Alarm* rk = after.find(before.alarm(k).id);
  REQUIRE(ra);
  REQUIRE(rl);
  REQUIRE(rk);
  CHECK(ra->state == AlarmState::kLatched);
  CHECK(ra->message == std::string_view("Actuator fault on segment 1"));
  CHECK(ra->count == 1);
  CHECK(ra->first_s == 20.1);
  CHECK(rl->state == AlarmState::kLatched);
  CHECK(rk->state == AlarmState::kCleared);
  CHECK(after.acknowledge(ra->id, 101.0));
  CHECK(ra->state == AlarmState::kCleared);

  Alarm unknown = before.alarm(s);
  unknown.id = 12345;
  CHECK_FALSE(after.restore(unknown, 100.0));
}

TEST_CASE("alarm model calls do not allocate", "[safety]") {
  AlarmModel m(config(1.0, 1.0));
  std::vector<std::size_t> slots;
  for (int j = 0; j < 8; ++j) slots.push_back(m.add(ConditionCode::kInvalidData, "topic_" + std::to_string(j)));
  const std::string long_message(500, 'x');
  ptsurg::support::AllocScope scope;
  for (int k = 0; k < 1000; ++k) {
    const double t = 0.01 * k;
    m.begin_batch();
    for (auto s : slots) {
      if (k % 7 == 0) m.raise(s, t, t, 1.0, long_message);
      m.refresh(s, t, 2.0);
      if (k % 11 == 0) m.clear(s, t);
    }
    if (k % 13 == 0) m.pause_audio(t);
    if (k % 17 == 0) m.acknowledge(m.alarm(slots[0]).id, t);
    m.tick(t);
  }
  const auto counts = scope.stop();
  if (ptsurg::support::alloc_counting_available()) CHECK(counts.total() == 0);
  CHECK(m.dropped_transitions() == 0);
  CHECK(m.alarm(slots[0]).message.size() == AlarmMessage::capacity());
}

TEST_CASE("inline strings cut at a UTF-8 boundary", "[safety]") {
  FixedString<8> s;
  s.assign("abcd\u2014efg");  // "—" is 3 bytes at [4, 7): fits exactly
  CHECK(s.view() == "abcd\u2014");
  s.assign("abcde\u2014");  // would need bytes [5, 8): cut before it
  CHECK(s.view() == "abcde");
  s.format("%s %.2f rad", "\u03b8\u0302", 0.1234);  // "θ̂ 0.12 rad" is 13 bytes, θ̂ 4 of them
  CHECK(s.view() == "\u03b8\u0302 0.");
  CHECK(utf8_prefix("a\xE2\x80", 3) == 1);
  CHECK(utf8_prefix("a\xE2\x80\x94", 4) == 4);
  CHECK(utf8_prefix("", 0) == 0);
}
