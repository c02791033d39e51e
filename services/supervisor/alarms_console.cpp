#include "services/supervisor/alarms_console.hpp"

#include "services/common/clock.hpp"
#include "services/common/service.hpp"
#include "services/common/topic_listener.hpp"
#include "services/supervisor/alarm_sample.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <csignal>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace ptsurg::services::console {

namespace {

using Clock = std::chrono::steady_clock;

std::string default_operator() {
  const char* user = std::getenv("USER");
  return user != nullptr && *user != '\0' ? user : "console";
}

std::uint32_t parse_alarm_id(const std::string& text) {
  const bool hex = !text.empty() && text.size() <= 8 &&
                   std::all_of(text.begin(), text.end(), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); });
  if (!hex) throw std::invalid_argument(fmt::format("alarm id '{}': expected up to 8 hex digits, as `ptsurg alarms --live` shows it", text));
  return static_cast<std::uint32_t>(std::stoul(text, nullptr, 16));
}

const char* colour(idl::AlarmPriority p) {
  switch (p) {
    case idl::ALARM_PRIORITY_HIGH: return "\033[1;31m";
    case idl::ALARM_PRIORITY_MEDIUM: return "\033[33m";
    case idl::ALARM_PRIORITY_LOW: return "\033[36m";
  }
  return "";
}

/// The bus as the console sees it: alarms by id, safety commands, the plant's mode.
class Console {
 public:
  explicit Console(const ConsoleOptions& o)
      : o_(o), log_(make_logger("console", "warn")),
        participant_(std::make_unique<Participant>("ptsurg_console", o.transport, log_)) {
    alarm_listener_ = std::make_unique<TopicListener<idl::Alarm>>(
        topics::kAlarm, log_, nullptr, [this](const idl::Alarm& a, const dds::SampleInfo&) {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            alarms_[a.alarm_id()] = a;
            changes_.push_back(a);
            ++generation_;
          }
          cv_.notify_all();
        });
    alarm_reader_ = participant_->reader<idl::Alarm>(alarm_listener_.get());
    safety_listener_ = std::make_unique<TopicListener<idl::SafetyCommand>>(
        topics::kSafetyCommand, log_, nullptr, [this](const idl::SafetyCommand& c, const dds::SampleInfo& info) {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            if (commands_.size() >= 1000) commands_.erase(commands_.begin());
            commands_.push_back({c, info.source_timestamp.to_ns()});
            ++generation_;
          }
          cv_.notify_all();
        });
    participant_->reader<idl::SafetyCommand>(safety_listener_.get());
    heartbeat_listener_ = std::make_unique<TopicListener<idl::Heartbeat>>(
        topics::kHeartbeat, log_, nullptr, [this](const idl::Heartbeat& hb, const dds::SampleInfo&) {
          if (hb.service().to_string() != "plant") return;
          std::lock_guard<std::mutex> lock(mutex_);
          const std::string detail = hb.detail().to_string();
          const std::string mode = detail.rfind("HOLD", 0) == 0 ? detail : to_string(hb.state());
          if (mode != plant_) ++generation_;
          plant_ = mode;
        });
    participant_->reader<idl::Heartbeat>(heartbeat_listener_.get());
    request_writer_ = participant_->writer<idl::AlarmAck>();
  }

  ~Console() { participant_.reset(); }  // no callback may outlive the members below
  Console(const Console&) = delete;
  Console& operator=(const Console&) = delete;

  /// Waits until a supervisor is on the bus (its Alarm writer and request reader),
  /// then briefly for the alarms it holds (transient-local) to arrive.
  bool wait_for_supervisor() {
    const auto until = Clock::now() + std::chrono::duration<double>(o_.timeout_s);
    while (matched_count(alarm_reader_) == 0 || matched_count(request_writer_) == 0) {
      if (Clock::now() >= until || stop_flag().load()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    return true;
  }

  void send(idl::OperatorRequest request, std::uint32_t id) {
    idl::AlarmAck r;
    r.alarm_id(id);
    r.stamp().wall_ns(monotonic_ns());
    r.request(request);
    r.operator_id(o_.operator_id.substr(0, 64));
    r.comment("ptsurg alarms");
    publish(request_writer_, r, *log_);
  }

  /// Waits (up to the timeout) until `done` holds for the state under the lock.
  template <class Pred>
  bool wait_until(Pred done) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, std::chrono::duration<double>(o_.timeout_s), [&] { return done(); });
  }

  bool supervisor_present() const { return matched_count(alarm_reader_) > 0; }

  std::vector<idl::Alarm> open_alarms() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<idl::Alarm> out;
    for (const auto& [id, a] : alarms_)
      if (is_open(a)) out.push_back(a);
    std::sort(out.begin(), out.end(), [](const idl::Alarm& a, const idl::Alarm& b) {
      if (a.priority() != b.priority()) return a.priority() > b.priority();
      return a.raised_s() < b.raised_s();
    });
    return out;
  }

  std::vector<idl::Alarm> take_changes() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<idl::Alarm> out;
    out.swap(changes_);
    return out;
  }

  std::string plant() {
    std::lock_guard<std::mutex> lock(mutex_);
    return plant_.empty() ? "not seen" : plant_;
  }
  std::uint64_t generation() {
    std::lock_guard<std::mutex> lock(mutex_);
    return generation_;
  }

  std::mutex mutex_;
  std::map<std::uint32_t, idl::Alarm> alarms_;
  std::vector<idl::Alarm> changes_;
  std::vector<std::pair<idl::SafetyCommand, std::int64_t>> commands_;  ///< with the source time (ns since epoch)

 private:
  ConsoleOptions o_;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<TopicListener<idl::Alarm>> alarm_listener_;
  std::unique_ptr<TopicListener<idl::SafetyCommand>> safety_listener_;
  std::unique_ptr<TopicListener<idl::Heartbeat>> heartbeat_listener_;
  std::unique_ptr<Participant> participant_;  // declared last, destroyed first: its readers use the listeners
  dds::DataReader* alarm_reader_ = nullptr;
  dds::DataWriter* request_writer_ = nullptr;
  std::condition_variable cv_;
  std::string plant_;
  std::uint64_t generation_ = 0;
};

std::string alarm_line(const idl::Alarm& a) {
  return fmt::format("ALARM {:08x} {} {} {} {} t={:.3f}s count={} \"{}\"", a.alarm_id(), to_string(a.priority()),
                     to_string(a.state()), a.code_name().to_string(), a.channel().to_string(), a.stamp().t_s(),
                     a.count(), a.message().to_string());
}

std::string table(const std::vector<idl::Alarm>& open, bool tty) {
  std::string out = fmt::format(" #  {:<7} {:<13} {:<8}  {:>10}  {:>5}  {}\n", "PRIO", "STATE", "ID", "RAISED", "COUNT",
                                "MESSAGE");
  int row = 0;
  for (const auto& a : open) {
    ++row;
    std::string prio = to_string(a.priority());
    for (auto& c : prio) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    out += fmt::format("{}{:>2}  {:<7} {:<13} {:08x}  {:>9.3f}s  {:>5}  {}{}{}\n", tty ? colour(a.priority()) : "",
                       row, prio, std::string(to_string(a.state())) + (a.audible() ? " *" : ""), a.alarm_id(),
                       a.raised_s(), a.count(), a.message().to_string(),
                       a.channel().size() > 0 ? " [" + a.channel().to_string() + "]" : "", tty ? "\033[0m" : "");
  }
  if (open.empty()) out += "    no open alarm\n";
  return out;
}

/// Raw, non-blocking keys on a terminal for the life of the object.
class RawKeys {
 public:
  RawKeys() : active_(::isatty(STDIN_FILENO) == 1) {
    if (!active_) return;
    ::tcgetattr(STDIN_FILENO, &saved_);
    termios raw = saved_;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    ::tcsetattr(STDIN_FILENO, TCSANOW, &raw);
  }
  ~RawKeys() {
    if (active_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  /// A key pressed within `ms`, or 0.
  char poll_key(int ms) {
    if (!active_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(ms));
      return 0;
    }
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (::poll(&p, 1, ms) <= 0) return 0;
    char c = 0;
    return ::read(STDIN_FILENO, &c, 1) == 1 ? c : 0;
  }

 private:
  bool active_;
  termios saved_{};
};

/// Waits for the supervisor; false, with the error line, if it is not there.
bool supervisor_found(Console& c, const ConsoleOptions& o) {
  if (c.wait_for_supervisor()) return true;
  std::fprintf(stderr, "ptsurg: error: no supervisor on domain %d within %g s\n", o.transport.domain_id, o.timeout_s);
  return false;
}

int live(Console& c, const ConsoleOptions& o) {
  const bool tty = ::isatty(STDOUT_FILENO) == 1;
  if (o.once && !supervisor_found(c, o)) return 1;
  if (o.once) {
    const auto open = c.open_alarms();
    std::fputs(fmt::format("plant: {}; {} open alarm(s)\n", c.plant(), open.size()).c_str(), stdout);
    std::fputs(table(open, tty).c_str(), stdout);
    return 0;
  }
  // Live: waits for a supervisor as long as it runs, and keeps the last state shown
  // when the supervisor goes away.
  RawKeys keys;
  std::string status;
  std::uint64_t drawn = ~0ULL;
  bool connected = false;
  std::vector<std::uint32_t> rows;  // alarm ids in the order last shown: keys 1-9 pick from these
  const auto until = o.duration_s > 0 ? Clock::now() + std::chrono::duration<double>(o.duration_s)
                                      : Clock::time_point::max();
  while (!stop_flag().load() && Clock::now() < until) {
    const bool now_connected = c.supervisor_present();
    if (now_connected != connected) {
      connected = now_connected;
      drawn = ~0ULL;
      if (!tty) std::printf("supervisor %s on domain %d\n", connected ? "connected" : "gone", o.transport.domain_id);
    }
    if (tty) {
      if (c.generation() != drawn) {
        drawn = c.generation();
        const auto open = c.open_alarms();
        rows.clear();
        for (const auto& a : open) rows.push_back(a.alarm_id());
        std::fputs(fmt::format("\033[H\033[2Jptsurg alarms - domain {} - supervisor: {} - plant: {} - {} open\n"
                               "keys: 1-9 acknowledge, p pause audio, r resume, q quit   {}\n\n{}",
                               o.transport.domain_id, connected ? "connected" : "waiting", c.plant(), open.size(),
                               status, table(open, true))
                       .c_str(),
                   stdout);
        std::fflush(stdout);
      }
      c.take_changes();  // shown through the table
    } else {
      for (const auto& a : c.take_changes()) std::fputs((alarm_line(a) + "\n").c_str(), stdout);
      std::fflush(stdout);
    }
    const char key = keys.poll_key(100);
    if (key == 'q') break;
    if (key >= '1' && key <= '9') {
      const auto row = static_cast<std::size_t>(key - '1');
      if (row < rows.size()) {  // the row the surgeon saw, even if the list changed since
        c.send(idl::OPERATOR_REQUEST_ACKNOWLEDGE, rows[row]);
        status = fmt::format("acknowledge {:08x} sent", rows[row]);
      }
      drawn = ~0ULL;
    } else if (key == 'p') {
      c.send(idl::OPERATOR_REQUEST_PAUSE_AUDIO, 0);
      status = "audio pause sent";
      drawn = ~0ULL;
    } else if (key == 'r') {
      c.send(idl::OPERATOR_REQUEST_RESUME, 0);
      status = "resume requested";
      drawn = ~0ULL;
    }
  }
  return 0;
}

int acknowledge(Console& c, const ConsoleOptions& o, std::uint32_t id) {
  if (!supervisor_found(c, o)) return 1;
  {
    std::lock_guard<std::mutex> lock(c.mutex_);
    const auto it = c.alarms_.find(id);
    if (it == c.alarms_.end() || !is_open(it->second)) {
      std::fprintf(stderr, "ptsurg: error: alarm %08x is not open on domain %d\n", id, o.transport.domain_id);
      return 1;
    }
    if (it->second.state() == idl::ALARM_STATE_ACKNOWLEDGED) {
      std::printf("alarm %08x is already acknowledged\n", id);
      return 0;
    }
  }
  c.send(idl::OPERATOR_REQUEST_ACKNOWLEDGE, id);
  const bool done = c.wait_until([&] {
    const auto& a = c.alarms_[id];
    return a.transition().to_string() == "acknowledged" || a.state() == idl::ALARM_STATE_CLEARED;
  });
  if (!done) {
    std::fprintf(stderr, "ptsurg: error: the supervisor did not confirm acknowledging %08x within %g s\n", id,
                 o.timeout_s);
    return 1;
  }
  std::lock_guard<std::mutex> lock(c.mutex_);
  const auto& a = c.alarms_[id];
  std::printf("acknowledged %08x (%s, now %s): %s\n", id, a.code_name().c_str(), to_string(a.state()),
              a.message().c_str());
  return 0;
}

int resume(Console& c, const ConsoleOptions& o) {
  if (!supervisor_found(c, o)) return 1;
  // The answer is a SafetyCommand for this operator written after the request
  // (transient-local history may still bring older ones; 0.5 s of clock slack).
  const std::int64_t sent_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count() - 500'000'000;
  c.send(idl::OPERATOR_REQUEST_RESUME, 0);
  idl::SafetyCommand answer;
  const bool got = c.wait_until([&] {
    for (const auto& [sc, source_ns] : c.commands_) {
      if (source_ns >= sent_ns && sc.operator_id().to_string() == o.operator_id &&
          (sc.action() == idl::SAFETY_ACTION_RESUME || sc.action() == idl::SAFETY_ACTION_NONE)) {
        answer = sc;
        return true;
      }
    }
    return false;
  });
  if (!got) {
    std::fprintf(stderr, "ptsurg: error: no answer from the supervisor within %g s\n", o.timeout_s);
    return 1;
  }
  if (answer.action() != idl::SAFETY_ACTION_RESUME) {
    std::fprintf(stderr, "ptsurg: error: %s\n", answer.reason().c_str());
    return 1;
  }
  std::printf("RESUME sent to the plant by the supervisor\n");
  return 0;
}

}  // namespace

void add_console_options(CLI::App& alarms, ConsoleOptions& o) {
  alarms.add_flag("--live", o.live, "Join the domain and show the open alarms, updated in place");
  alarms.add_flag("--once", o.once, "With --live: print the open alarms once and exit");
  alarms.add_option("--duration-s", o.duration_s, "With --live: stop after this long (default: until q or Ctrl-C)")
      ->check(CLI::Range(0.0, 1e6));
  alarms.add_option("--timeout-s", o.timeout_s, "Longest wait for the supervisor and for its answer")
      ->check(CLI::Range(0.1, 3600.0));
  alarms.add_option("--operator", o.operator_id, "Who acknowledges (default: $USER)");
  alarms.add_option("--domain", o.transport.domain_id, "DDS domain id of the run")->check(CLI::Range(0, 232));
  alarms.add_option("--profile", o.transport.profile, "Participant profile: ptsurg_shm (default), ptsurg_udp, ptsurg_test");
  alarms.add_option("--qos-file", o.transport.qos_file, "Fast DDS XML profiles (default deploy/qos/ptsurg_qos.xml)")
      ->type_name("FILE");
  alarms.add_option("--security", o.security,
                    "DDS-Security keystore of the run (the console's identity; `ptsurg run` prints the one it made), "
                    "or off (default: $PTSURG_SECURITY; one is required)")
      ->type_name("DIR|off");
  alarms.add_option("--peer", o.transport.peers, "IPv4 address of another host to discover (repeatable; ptsurg_udp)");
  CLI::App* ack = alarms.add_subcommand("ack", "Acknowledge one alarm (its id as --live shows it)");
  ack->add_option("id", o.alarm_id, "Alarm id, up to 8 hex digits")->required()->type_name("ID");
  ack->callback([&o] { o.action = "ack"; });
  CLI::App* resume = alarms.add_subcommand(
      "resume", "Ask the supervisor to lift the safe hold (refused while a hold alarm is open)");
  resume->callback([&o] { o.action = "resume"; });
  CLI::App* pause = alarms.add_subcommand("pause-audio", "Pause the audio of every audible alarm");
  pause->callback([&o] { o.action = "pause-audio"; });
  // The options of `alarms` (--domain, --operator, ...) may follow the subcommand.
  for (CLI::App* sub : {ack, resume, pause}) sub->fallthrough();
}

extern "C" void console_on_signal(int) { request_stop(); }

int run_console(ConsoleOptions o) {
  struct sigaction sa {};
  sa.sa_handler = console_on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  if (o.operator_id.empty()) o.operator_id = default_operator();
  std::uint32_t id = 0;
  if (o.action == "ack") id = parse_alarm_id(o.alarm_id);
  const auto choice = security::resolve_choice(o.security);
  if (!choice) throw std::invalid_argument("alarms: " + security::no_choice_message());
  if (choice->off)
    std::fprintf(stderr, "ptsurg: warning: DDS-Security OFF (%s off): this console joins the domain open\n",
                 choice->source.c_str());
  else
    o.transport.security = security::load_credentials(choice->dir, "console");  // SecurityError: exit 2
  Console c(o);
  if (o.action == "ack") return acknowledge(c, o, id);
  if (o.action == "resume") return resume(c, o);
  if (o.action == "pause-audio") {
    if (!supervisor_found(c, o)) return 1;
    c.send(idl::OPERATOR_REQUEST_PAUSE_AUDIO, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::printf("audio pause requested\n");
    return 0;
  }
  return live(c, o);
}

}  // namespace ptsurg::services::console
