#include "services/console/console_state.hpp"

#include "services/common/clock.hpp"
#include "services/common/dds_types.hpp"
#include "services/supervisor/alarm_sample.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ptsurg::services::console {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::int64_t kJoinTimeout_ns = 1'000'000'000;  ///< a row waits this long for its other taps
constexpr std::size_t kMaxWindows = 8;
constexpr std::size_t kMaxCommands = 200;
constexpr std::size_t kLoopStatSamples = 1000;  ///< GroundTruth samples in the loop statistics

// Bits of Pending::parts, and the columns each tap fills.
enum Part : std::uint8_t { kTruth = 1, kCommand = 2, kEstimate = 4, kMeasurement = 8 };
constexpr std::uint8_t kAllParts = kTruth | kCommand | kEstimate;  // the measurement adds no column

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

const char* plant_mode_name(int m) {
  switch (m) {
    case idl::PLANT_MODE_RUN: return "RUN";
    case idl::PLANT_MODE_HOLD_SUPERVISOR: return "HOLD";
    case idl::PLANT_MODE_HOLD_COMMAND_DEADLINE: return "HOLD";
    default: return "UNKNOWN";
  }
}

const char* safety_action_name(idl::SafetyAction a) {
  switch (a) {
    case idl::SAFETY_ACTION_NONE: return "none";
    case idl::SAFETY_ACTION_HOLD: return "hold";
    case idl::SAFETY_ACTION_RESUME: return "resume";
    case idl::SAFETY_ACTION_STOP: return "stop";
  }
  return "?";
}

double percentile(std::deque<std::int64_t> v, double p) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return static_cast<double>(v[std::min(i, v.size() - 1)]);
}

}  // namespace

ConsoleLimits ConsoleLimits::from(const core::sim::Scenario& s) {
  ConsoleLimits l;
  l.actuator_threshold_nm = s.safety.actuator_fault.threshold_nm;
  l.sensor_threshold_rad = s.safety.sensor_fault.threshold_rad;
  l.u_max_nm = {s.channels.u_max_nm[0], s.channels.u_max_nm[1]};
  l.controller_tp_s = s.ptftc.timebase.tp_s;
  l.observer_tp_s = s.observer.timebase.tp_s;
  l.tracking_bound_rad = s.safety.pt_deadline.tracking_bound_rad;
  l.e_y_bound_rad = s.safety.pt_deadline.e_y_bound_rad;
  l.dt_s = s.sim.dt_s;
  l.audio_pause_s = s.safety.alarms.audio_pause_s;
  return l;
}

nlohmann::json ConsoleLimits::to_json() const {
  return {{"actuator_threshold_nm", actuator_threshold_nm}, {"sensor_threshold_rad", sensor_threshold_rad},
          {"u_max_nm", u_max_nm},                           {"controller_tp_s", controller_tp_s},
          {"observer_tp_s", observer_tp_s},                 {"tracking_bound_rad", tracking_bound_rad},
          {"e_y_bound_rad", e_y_bound_rad},                 {"dt_s", dt_s},
          {"audio_pause_s", audio_pause_s}};
}

ConsoleState::ConsoleState(ConsoleLimits limits, std::size_t plot_every_steps, std::size_t history_rows)
    : limits_(limits), every_(std::max<std::size_t>(1, plot_every_steps)), history_rows_(history_rows) {}

void ConsoleState::on_alarm(const idl::Alarm& a) {
  std::lock_guard<std::mutex> lock(mutex_);
  alarms_[a.alarm_id()] = a;
  // The pause is the supervisor's: each paused alarm reports it, and its expiry.
  const std::string tr = a.transition().to_string();
  if (tr == "audio_paused") audio_paused_until_s_ = a.stamp().t_s() + limits_.audio_pause_s;
  if (tr == "audio_resumed") audio_paused_until_s_ = -1.0;
  note_t(a.stamp().t_s());
  ++generation_;
}

void ConsoleState::on_safety_command(const idl::SafetyCommand& c, std::int64_t source_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (commands_.size() >= kMaxCommands) commands_.pop_front();
  commands_.emplace_back(c, source_ns);
  ++generation_;
}

void ConsoleState::on_heartbeat(const idl::Heartbeat& hb, std::int64_t now_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto& s = services_[hb.service().to_string()];
  if (s.seen_ns == 0 || s.last.state() != hb.state() || s.last.detail() != hb.detail()) ++generation_;
  s.last = hb;
  s.seen_ns = now_ns;
}

void ConsoleState::set_supervisor_present(bool present) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (present != supervisor_present_) ++generation_;
  supervisor_present_ = present;
}

ConsoleState::Pending& ConsoleState::pending(std::uint64_t k, std::int64_t now_ns) {
  auto [it, inserted] = pending_.try_emplace(k);
  if (inserted) {
    it->second.row.fill(kNaN);
    it->second.first_ns = now_ns;
  }
  return it->second;
}

void ConsoleState::flush_pending(std::int64_t now_ns, bool all) {
  // Rows leave in step order: a row whose taps are complete waits for older ones.
  while (!pending_.empty()) {
    auto it = pending_.begin();
    const bool complete = (it->second.parts & kAllParts) == kAllParts;
    if (!all && !complete && now_ns - it->second.first_ns < kJoinTimeout_ns) break;
    rows_.emplace_back(++seq_, it->second.row);
    while (rows_.size() > history_rows_) rows_.pop_front();
    pending_.erase(it);
  }
}

void ConsoleState::note_t(double t_s) {
  if (t_s > t_now_s_) t_now_s_ = t_s;
}

void ConsoleState::restart_check(const char* block, double gain, Gain& g, double t_s, double tp_s, double bound) {
  // A time-base gain only grows within a window (eq. 29). A drop is a restart at
  // that step if the gain grows again at the next one; a gain released after its
  // window (after_window: release) drops to k_rho and stays there: no window.
  if (!std::isfinite(gain)) return;
  if (g.drop_t_s >= 0.0 && gain > g.previous * (1.0 + 1e-12)) {
    if (windows_.size() >= kMaxWindows) windows_.erase(windows_.begin());
    windows_.push_back({block, g.drop_t_s, tp_s, bound, 0.0});
    ++generation_;
  }
  g.drop_t_s = g.previous > 0.0 && gain < g.previous * (1.0 - 1e-9) ? t_s : -1.0;
  g.previous = gain;
}

template <class Tap>
void ConsoleState::note_readers(const Tap& tap) {
  for (const auto& h : tap.readers()) readers_[tap.service().to_string() + "/" + h.topic().to_string()] = h;
}

void ConsoleState::on_measurements(const idl::JointMeasurementTap& tap) {
  std::lock_guard<std::mutex> lock(mutex_);
  note_readers(tap);
  for (const auto& m : tap.samples()) {
    note_t(m.stamp().t_s());
    if (static_cast<int>(m.mode()) != plant_mode_) {
      plant_mode_ = static_cast<int>(m.mode());
      ++generation_;
    }
  }
}

void ConsoleState::on_estimates(const idl::StateEstimateTap& tap) {
  const std::int64_t now = monotonic_ns();
  std::lock_guard<std::mutex> lock(mutex_);
  note_readers(tap);
  for (const auto& e : tap.samples()) {
    const double t = e.stamp().t_s();
    note_t(t);
    e_y_err_rad_ = std::hypot(e.e_y_rad()[0], e.e_y_rad()[1]);
    if (e.observer_active())
      restart_check("observer", e.rho_o(), rho_o_, t, limits_.observer_tp_s, limits_.e_y_bound_rad);
    if (e.stamp().k() % every_ != 0) continue;
    Pending& p = pending(e.stamp().k(), now);
    p.row[0] = t;
    p.row[5] = e.xi_hat()[0];
    p.row[6] = e.xi_hat()[1];
    p.row[7] = e.y_rad()[0];
    p.row[8] = e.y_rad()[1];
    p.row[9] = e.fa_hat_nm()[0];
    p.row[10] = e.fa_hat_nm()[1];
    p.row[11] = e.fs_hat_rad()[0];
    p.row[12] = e.fs_hat_rad()[1];
    p.parts |= kEstimate;
  }
  flush_pending(now, false);
}

void ConsoleState::on_commands(const idl::ActuatorCommandTap& tap) {
  const std::int64_t now = monotonic_ns();
  std::lock_guard<std::mutex> lock(mutex_);
  note_readers(tap);
  for (const auto& c : tap.samples()) {
    const double t = c.stamp().t_s();
    note_t(t);
    tracking_err_rad_ = std::hypot(c.theta_hat_rad()[0] - c.r_rad()[0], c.theta_hat_rad()[1] - c.r_rad()[1]);
    restart_check("controller", c.rho(), rho_c_, t, limits_.controller_tp_s, limits_.tracking_bound_rad);
    if (c.stamp().k() % every_ != 0) continue;
    Pending& p = pending(c.stamp().k(), now);
    p.row[0] = t;
    p.row[3] = c.r_rad()[0];
    p.row[4] = c.r_rad()[1];
    p.row[13] = c.u_nm()[0];
    p.row[14] = c.u_nm()[1];
    p.row[15] = c.u_s_nm()[0];
    p.row[16] = c.u_s_nm()[1];
    p.parts |= kCommand;
  }
  flush_pending(now, false);
}

void ConsoleState::on_truths(const idl::GroundTruthTap& tap) {
  const std::int64_t now = monotonic_ns();
  std::lock_guard<std::mutex> lock(mutex_);
  note_readers(tap);
  for (const auto& g : tap.samples()) {
    note_t(g.stamp().t_s());
    ++truths_;
    if (g.period_missed()) ++periods_missed_;
    jitter_ns_.push_back(g.release_jitter_ns());
    if (g.loop_latency_ns() >= 0) latency_ns_.push_back(g.loop_latency_ns());
    while (jitter_ns_.size() > kLoopStatSamples) jitter_ns_.pop_front();
    while (latency_ns_.size() > kLoopStatSamples) latency_ns_.pop_front();
    if (g.stamp().k() % every_ != 0) continue;
    Pending& p = pending(g.stamp().k(), now);
    p.row[0] = g.stamp().t_s();
    p.row[1] = g.theta_rad()[0];
    p.row[2] = g.theta_rad()[1];
    p.parts |= kTruth;
  }
  flush_pending(now, tap.last());
}

std::uint64_t ConsoleState::generation() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return generation_;
}

std::optional<idl::Alarm> ConsoleState::alarm(std::uint32_t id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = alarms_.find(id);
  if (it == alarms_.end()) return std::nullopt;
  return it->second;
}

std::optional<idl::SafetyCommand> ConsoleState::resume_answer(const std::string& operator_id,
                                                              std::int64_t since_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [c, source_ns] : commands_)
    if (source_ns >= since_ns && c.operator_id().to_string() == operator_id &&
        (c.action() == idl::SAFETY_ACTION_RESUME || c.action() == idl::SAFETY_ACTION_NONE))
      return c;
  return std::nullopt;
}

nlohmann::json ConsoleState::snapshot(std::int64_t now_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  nlohmann::json j;
  j["generation"] = generation_;
  j["t_s"] = t_now_s_;
  j["supervisor"] = supervisor_present_ ? "connected" : "not connected";

  std::vector<const idl::Alarm*> open;
  for (const auto& [id, a] : alarms_)
    if (is_open(a)) open.push_back(&a);
  std::sort(open.begin(), open.end(), [](const idl::Alarm* a, const idl::Alarm* b) {
    if (a->priority() != b->priority()) return a->priority() > b->priority();
    if (a->raised_s() != b->raised_s()) return a->raised_s() < b->raised_s();
    return a->alarm_id() < b->alarm_id();
  });
  auto& alarms = j["alarms"] = nlohmann::json::array();
  for (const idl::Alarm* a : open) {
    char id[9];
    std::snprintf(id, sizeof id, "%08x", a->alarm_id());
    alarms.push_back({{"id", id},
                      {"priority", to_string(a->priority())},
                      {"base_priority", to_string(a->base_priority())},
                      {"kind", to_string(a->kind())},
                      {"state", to_string(a->state())},
                      {"transition", a->transition().to_string()},
                      {"code", a->code()},
                      {"code_name", a->code_name().to_string()},
                      {"channel", a->channel().to_string()},
                      {"raised_s", a->raised_s()},
                      {"onset_s", a->onset_s()},
                      {"last_s", a->last_s()},
                      {"age_s", std::max(0.0, t_now_s_ - a->raised_s())},
                      {"count", a->count()},
                      {"value", num(a->value())},
                      {"audible", a->audible()},
                      {"message", a->message().to_string()}});
  }

  // The plant: RUN / HOLD from its measurements (the mode it applies), and who
  // ordered the hold and why from the supervisor's last HOLD or RESUME.
  nlohmann::json plant{{"mode", plant_mode_name(plant_mode_)}};
  if (plant_mode_ == idl::PLANT_MODE_HOLD_COMMAND_DEADLINE) {
    plant["by"] = "plant";
    plant["why"] = "no valid controller command within the command deadline";
  }
  for (auto it = commands_.rbegin(); it != commands_.rend(); ++it) {
    const auto& c = it->first;
    if (c.action() != idl::SAFETY_ACTION_HOLD && c.action() != idl::SAFETY_ACTION_RESUME &&
        c.action() != idl::SAFETY_ACTION_STOP)
      continue;
    plant["last_command"] = {{"action", safety_action_name(c.action())},
                             {"by", c.operator_id().size() == 0 ? std::string("supervisor") : c.operator_id().to_string()},
                             {"why", c.reason().to_string()},
                             {"t_s", c.stamp().t_s()}};
    if (plant_mode_ != idl::PLANT_MODE_HOLD_COMMAND_DEADLINE && c.action() == idl::SAFETY_ACTION_HOLD) {
      plant["by"] = plant["last_command"]["by"];
      plant["why"] = c.reason().to_string();
    }
    break;
  }
  if (!commands_.empty() && commands_.back().first.action() == idl::SAFETY_ACTION_NONE)
    plant["last_refusal"] = {{"by", commands_.back().first.operator_id().to_string()},
                             {"why", commands_.back().first.reason().to_string()}};
  // What blocks a RESUME while held, as far as the console can tell: each open
  // alarm, unacknowledged (active, latched) or acknowledged but not yet cleared
  // (its condition may persist). The supervisor's interlock decides; its refusal
  // (last_refusal) is the authoritative reason.
  auto& blocking = plant["resume_blocked_by"] = nlohmann::json::array();
  if (plant_mode_ == idl::PLANT_MODE_HOLD_SUPERVISOR || plant_mode_ == idl::PLANT_MODE_HOLD_COMMAND_DEADLINE) {
    for (const idl::Alarm* a : open) {
      const bool unacknowledged = a->state() == idl::ALARM_STATE_ACTIVE || a->state() == idl::ALARM_STATE_LATCHED;
      char id[9];
      std::snprintf(id, sizeof id, "%08x", a->alarm_id());
      blocking.push_back({{"id", id},
                          {"code_name", a->code_name().to_string()},
                          {"channel", a->channel().to_string()},
                          {"why", unacknowledged ? "not acknowledged" : "acknowledged, not cleared yet"}});
    }
  }
  j["plant"] = plant;

  auto& services = j["services"] = nlohmann::json::object();
  for (const auto& [name, s] : services_)
    services[name] = {{"state", to_string(s.last.state())},
                      {"detail", s.last.detail().to_string()},
                      {"beat", s.last.beat()},
                      {"k", s.last.stamp().k()},
                      {"age_s", static_cast<double>(now_ns - s.seen_ns) * 1e-9}};

  auto& readers = j["readers"] = nlohmann::json::object();
  for (const auto& [name, h] : readers_)
    readers[name] = {{"samples", h.samples()}, {"rejected", h.rejected()}, {"stale", h.stale()},
                     {"lost", h.lost()},       {"deadline_missed", h.deadline_missed()}};

  j["loop"] = {{"steps_seen", truths_},
               {"periods_missed", periods_missed_},
               {"jitter_us_p50", num(percentile(jitter_ns_, 0.5) * 1e-3)},
               {"jitter_us_max", num(jitter_ns_.empty() ? kNaN : static_cast<double>(*std::max_element(jitter_ns_.begin(), jitter_ns_.end())) * 1e-3)},
               {"latency_us_p50", num(percentile(latency_ns_, 0.5) * 1e-3)},
               {"latency_us_p99", num(percentile(latency_ns_, 0.99) * 1e-3)}};

  auto& windows = j["windows"] = nlohmann::json::array();
  for (const auto& w : windows_) {
    const double remaining = w.t0_s + w.tp_s - t_now_s_;
    const double err = w.block == "controller" ? tracking_err_rad_ : e_y_err_rad_;
    windows.push_back({{"block", w.block},
                       {"t0_s", w.t0_s},
                       {"tp_s", w.tp_s},
                       {"deadline_s", w.t0_s + w.tp_s},
                       {"remaining_s", remaining},
                       {"open", remaining > 0.0},
                       {"bound_rad", w.bound_rad},
                       {"check", w.block == "controller" ? "|theta_hat - r|" : "|e_y|"},
                       {"error_rad", num(err)}});
  }
  const bool paused = audio_paused_until_s_ >= 0.0 && audio_paused_until_s_ > t_now_s_;
  j["audio"] = {{"paused", paused}, {"remaining_s", paused ? audio_paused_until_s_ - t_now_s_ : 0.0},
                {"audible", std::any_of(open.begin(), open.end(), [](const idl::Alarm* a) { return a->audible(); })}};
  j["limits"] = limits_.to_json();
  return j;
}

nlohmann::json ConsoleState::points_since(std::uint64_t seq, std::uint64_t* newest) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto rows = nlohmann::json::array();
  for (const auto& [s, row] : rows_) {
    if (s <= seq) continue;
    auto r = nlohmann::json::array();
    for (double v : row) r.push_back(num(v));
    rows.push_back(std::move(r));
  }
  if (newest != nullptr) *newest = seq_;
  return rows;
}

}  // namespace ptsurg::services::console
