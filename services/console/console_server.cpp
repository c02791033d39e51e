#include "services/console/console_server.hpp"

#include "config/scenario_loader.hpp"
#include "services/common/clock.hpp"
#include "services/common/service.hpp"
#include "services/common/topic_listener.hpp"
#include "services/console/console_state.hpp"
#include "services/supervisor/alarm_sample.hpp"

#include <fmt/format.h>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <thread>

#ifndef PTSURG_CONSOLE_SOURCE_WEB_DIR
#define PTSURG_CONSOLE_SOURCE_WEB_DIR ""
#endif

namespace ptsurg::services::console {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

std::int64_t epoch_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// 128 random bits as 32 hex digits, from the kernel's generator.
std::string make_token() {
  std::random_device rd;
  std::string t;
  for (int i = 0; i < 4; ++i) t += fmt::format("{:08x}", static_cast<std::uint32_t>(rd()));
  return t;
}

/// Compares without an early exit, so the time taken says nothing of the token.
bool same_secret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

struct Endpoint {
  std::string host;
  int port = 0;
  bool loopback = false;
};

Endpoint parse_listen(const std::string& s, bool insecure) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == s.size())
    throw std::invalid_argument(fmt::format("--listen '{}': expected HOST:PORT, e.g. 127.0.0.1:8080", s));
  Endpoint e;
  e.host = s.substr(0, colon);
  const std::string port = s.substr(colon + 1);
  if (!std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; }) || port.size() > 5 ||
      std::stoi(port) > 65535)
    throw std::invalid_argument(fmt::format("--listen '{}': port '{}' is not in [0, 65535]", s, port));
  e.port = std::stoi(port);
  e.loopback = e.host == "localhost" || e.host.rfind("127.", 0) == 0 || e.host == "::1";
  if (!e.loopback && !insecure)
    throw std::invalid_argument(fmt::format(
        "--listen '{}': only a loopback address (127.0.0.1) may be served without TLS, which ptsurg console does "
        "not have yet; give --insecure to serve plain HTTP on {} anyway (anyone on that network can see the page "
        "and, with the token, act)",
        s, e.host));
  return e;
}

std::string find_web_dir(const std::string& given) {
  std::vector<fs::path> candidates;
  if (!given.empty()) {
    candidates.push_back(given);
  } else {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back(exe.parent_path() / "../share/ptsurg/web/console");
    candidates.push_back(PTSURG_CONSOLE_SOURCE_WEB_DIR);
  }
  for (const auto& c : candidates)
    if (!c.empty() && fs::is_regular_file(c / "index.html")) return fs::canonical(c).string();
  throw std::invalid_argument(fmt::format("console page: no index.html in {}{}", candidates.front().string(),
                                          given.empty() ? " nor in the source tree's web/console (give --web-dir)" : ""));
}

json error_body(const std::string& message) { return {{"ok", false}, {"error", message}}; }

/// The console's DDS side: one participant, the readers feeding ConsoleState,
/// the AlarmAck writer.
class Bus {
 public:
  Bus(const TransportOptions& t, ConsoleState& state, std::shared_ptr<spdlog::logger> log)
      : state_(state), log_(std::move(log)) {
    participant_ = std::make_unique<Participant>("ptsurg_console", t, log_);
    alarm_listener_ = std::make_unique<TopicListener<idl::Alarm>>(
        topics::kAlarm, log_, nullptr, [this](const idl::Alarm& a, const dds::SampleInfo&) {
          state_.on_alarm(a);
          wake();
        });
    alarm_reader_ = participant_->reader<idl::Alarm>(alarm_listener_.get());
    safety_listener_ = std::make_unique<TopicListener<idl::SafetyCommand>>(
        topics::kSafetyCommand, log_, nullptr, [this](const idl::SafetyCommand& c, const dds::SampleInfo& info) {
          state_.on_safety_command(c, info.source_timestamp.to_ns());
          wake();
        });
    participant_->reader<idl::SafetyCommand>(safety_listener_.get());
    heartbeat_listener_ = std::make_unique<TopicListener<idl::Heartbeat>>(
        topics::kHeartbeat, log_, nullptr,
        [this](const idl::Heartbeat& hb, const dds::SampleInfo&) { state_.on_heartbeat(hb, monotonic_ns()); });
    participant_->reader<idl::Heartbeat>(heartbeat_listener_.get());
    tap<idl::JointMeasurementTap>([this](const auto& b) { state_.on_measurements(b); });
    tap<idl::StateEstimateTap>([this](const auto& b) { state_.on_estimates(b); });
    tap<idl::ActuatorCommandTap>([this](const auto& b) { state_.on_commands(b); });
    tap<idl::GroundTruthTap>([this](const auto& b) { state_.on_truths(b); });
    request_writer_ = participant_->writer<idl::AlarmAck>();
  }
  ~Bus() { participant_.reset(); }  // no callback may outlive the listeners
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  bool supervisor_present() const { return matched_count(alarm_reader_) > 0 && matched_count(request_writer_) > 0; }

  void send(idl::OperatorRequest request, std::uint32_t id, const std::string& operator_id) {
    idl::AlarmAck r;
    r.alarm_id(id);
    r.stamp().wall_ns(monotonic_ns());
    r.request(request);
    r.operator_id(operator_id.substr(0, 64));
    r.comment("ptsurg console (browser)");
    publish(request_writer_, r, *log_);
  }

  void wake() {
    {
      std::lock_guard<std::mutex> lock(wake_mutex_);
      ++wakes_;
    }
    wake_cv_.notify_all();
  }
  /// Waits up to `ms` for a wake() after `seen`; returns the wake count.
  std::uint64_t wait(std::uint64_t seen, int ms) {
    std::unique_lock<std::mutex> lock(wake_mutex_);
    wake_cv_.wait_for(lock, std::chrono::milliseconds(ms), [&] { return wakes_ != seen || stop_flag().load(); });
    return wakes_;
  }
  template <class Pred>
  bool wait_until(Pred done, double timeout_s) {
    const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
    std::uint64_t seen = 0;
    while (!done()) {
      if (Clock::now() >= until || stop_flag().load()) return false;
      seen = wait(seen, 50);
    }
    return true;
  }

 private:
  template <class Tap, class F>
  void tap(F handle) {
    auto listener = std::make_unique<TopicListener<Tap>>(
        TopicTraits<Tap>::name, log_, nullptr, [handle](const Tap& b, const dds::SampleInfo&) { handle(b); });
    participant_->reader<Tap>(listener.get());
    tap_listeners_.push_back(std::move(listener));
  }

  ConsoleState& state_;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<TopicListener<idl::Alarm>> alarm_listener_;
  std::unique_ptr<TopicListener<idl::SafetyCommand>> safety_listener_;
  std::unique_ptr<TopicListener<idl::Heartbeat>> heartbeat_listener_;
  std::vector<std::unique_ptr<dds::DataReaderListener>> tap_listeners_;
  std::unique_ptr<Participant> participant_;  // declared after the listeners: destroyed first
  dds::DataReader* alarm_reader_ = nullptr;
  dds::DataWriter* request_writer_ = nullptr;
  std::mutex wake_mutex_;
  std::condition_variable wake_cv_;
  std::uint64_t wakes_ = 0;
};

/// Checks an action's credential; empty when it may go on, else the refusal.
struct Refusal {
  int status = 0;
  std::string message;
};

class Actions {
 public:
  Actions(const WebConsoleOptions& o, std::string token, std::vector<std::string> origins, Bus& bus,
          ConsoleState& state, spdlog::logger& log)
      : o_(o), token_(std::move(token)), origins_(std::move(origins)), bus_(bus), state_(state), log_(log) {}

  void handle(const std::string& action, const httplib::Request& req, httplib::Response& res) {
    std::string who;
    const Refusal r = run(action, req, who);
    const bool ok = r.status == 200;
    if (ok)
      log_.info("{} by '{}': {}", action, who, r.message);
    else
      log_.warn("{} refused ({}{}{}): {}", action, r.status, who.empty() ? "" : ", operator '", who.empty() ? "" : who + "'",
                r.message);
    res.status = r.status;
    res.set_header("Cache-Control", "no-store");
    res.set_content((ok ? json{{"ok", true}, {"message", r.message}} : error_body(r.message)).dump(),
                    "application/json");
  }

 private:
  Refusal run(const std::string& action, const httplib::Request& req, std::string& who) {
    // The credential first: nothing about the bus is told to a caller without it.
    const std::string token = req.get_header_value("X-Ptsurg-Token");
    if (token.empty()) return {401, "no operator token: send the token printed by `ptsurg console` in X-Ptsurg-Token"};
    if (!same_secret(token, token_)) return {401, "wrong operator token"};
    const std::string origin = req.get_header_value("Origin");
    if (origin.empty()) return {403, "no Origin header: actions are accepted only from this console's page"};
    if (std::find(origins_.begin(), origins_.end(), origin) == origins_.end())
      return {403, fmt::format("Origin '{}' is not this console ({}): a foreign page may not act", origin.substr(0, 100),
                               origins_.front())};
    json body;
    try {
      body = json::parse(req.body);
    } catch (const std::exception&) {
      return {400, "the request body is not JSON"};
    }
    if (!body.is_object() || !body.contains("operator") || !body["operator"].is_string())
      return {400, "the request names no operator (\"operator\": \"name\")"};
    who = body["operator"].get<std::string>();
    const bool printable = std::all_of(who.begin(), who.end(), [](char c) { return static_cast<unsigned char>(c) >= 0x20; });
    if (who.empty() || who.size() > 64 || !printable) {
      who.clear();
      return {400, "operator: 1 to 64 printable characters"};
    }
    if (!bus_.supervisor_present())
      return {503, fmt::format("no supervisor on domain {}: the request was not sent", o_.transport.domain_id)};
    if (action == "ack") return acknowledge(body, who);
    if (action == "pause-audio") {
      bus_.send(idl::OPERATOR_REQUEST_PAUSE_AUDIO, 0, who);
      return {200, "audio pause requested"};
    }
    return resume(who);
  }

  Refusal acknowledge(const json& body, const std::string& who) {
    if (!body.contains("id") || !body["id"].is_string()) return {400, "the request names no alarm (\"id\": \"8 hex digits\")"};
    const std::string text = body["id"].get<std::string>();
    const bool hex = !text.empty() && text.size() <= 8 &&
                     std::all_of(text.begin(), text.end(), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); });
    if (!hex) return {400, fmt::format("alarm id '{}': expected up to 8 hex digits", text.substr(0, 20))};
    const auto id = static_cast<std::uint32_t>(std::stoul(text, nullptr, 16));
    const auto a = state_.alarm(id);
    if (!a || !is_open(*a)) return {404, fmt::format("alarm {:08x} is not open", id)};
    if (a->state() == idl::ALARM_STATE_ACKNOWLEDGED) return {200, fmt::format("alarm {:08x} was already acknowledged", id)};
    bus_.send(idl::OPERATOR_REQUEST_ACKNOWLEDGE, id, who);
    const bool done = bus_.wait_until(
        [&] {
          const auto now = state_.alarm(id);
          return now && (now->state() == idl::ALARM_STATE_ACKNOWLEDGED || now->state() == idl::ALARM_STATE_CLEARED);
        },
        o_.timeout_s);
    if (!done) return {504, fmt::format("the supervisor did not confirm acknowledging {:08x} within {} s", id, o_.timeout_s)};
    return {200, fmt::format("acknowledged {:08x} ({} on {})", id, a->code_name().to_string(), a->channel().to_string())};
  }

  Refusal resume(const std::string& who) {
    // The answer is a SafetyCommand for this operator written after the request
    // (0.5 s of clock slack, as `ptsurg alarms resume`).
    const std::int64_t since = epoch_ns() - 500'000'000;
    bus_.send(idl::OPERATOR_REQUEST_RESUME, 0, who);
    std::optional<idl::SafetyCommand> answer;
    bus_.wait_until([&] { return (answer = state_.resume_answer(who, since)).has_value(); }, o_.timeout_s);
    if (!answer) return {504, fmt::format("no answer from the supervisor within {} s", o_.timeout_s)};
    if (answer->action() != idl::SAFETY_ACTION_RESUME) return {409, answer->reason().to_string()};
    return {200, "RESUME sent to the plant by the supervisor"};
  }

  const WebConsoleOptions& o_;
  std::string token_;
  std::vector<std::string> origins_;
  Bus& bus_;
  ConsoleState& state_;
  spdlog::logger& log_;
};

std::string sse(const char* event, const json& data) { return fmt::format("event: {}\ndata: {}\n\n", event, data.dump()); }

extern "C" void web_console_on_signal(int) { request_stop(); }

}  // namespace

CLI::App* add_web_console_subcommand(CLI::App& app, WebConsoleOptions& o) {
  CLI::App* c = app.add_subcommand(
      "console",
      "The surgeon's console in a browser: joins the domain and serves a live page of the alarms, the plant's mode, "
      "the loop's plots and the services' health (docs/console.md). Prints the URL with the operator token.");
  c->add_option("--listen", o.listen, "HOST:PORT to serve (default 127.0.0.1:8080; port 0 picks a free one)")
      ->type_name("HOST:PORT");
  c->add_flag("--insecure", o.insecure, "Serve plain HTTP on a non-loopback address (there is no TLS yet)");
  c->add_option("--scenario", o.scenario_file,
                "The run's scenario: the thresholds, saturation and T_p the plots draw (default: built-in defaults)")
      ->type_name("FILE");
  c->add_option("--web-dir", o.web_dir, "Directory of the page (default: installed beside the binary, or the source tree's web/console)")
      ->type_name("DIR");
  c->add_option("--dygraphs-dir", o.dygraphs_dir, "Directory of dygraph.min.js (Debian's libjs-dygraphs)")->type_name("DIR");
  c->add_option("--duration-s", o.duration_s, "Stop after this long (default: until Ctrl-C)")->check(CLI::Range(0.0, 1e7));
  c->add_option("--timeout-s", o.timeout_s, "Longest wait for the supervisor's answer to an action")
      ->check(CLI::Range(0.1, 3600.0));
  c->add_option("--domain", o.transport.domain_id, "DDS domain id of the run")->check(CLI::Range(0, 232));
  c->add_option("--profile", o.transport.profile, "Participant profile: ptsurg_shm (default), ptsurg_udp, ptsurg_test");
  c->add_option("--qos-file", o.transport.qos_file, "Fast DDS XML profiles (default deploy/qos/ptsurg_qos.xml)")
      ->type_name("FILE");
  c->add_option("--peer", o.transport.peers, "IPv4 address of another host to discover (repeatable; ptsurg_udp)");
  c->add_option("--security", o.security,
                "DDS-Security keystore of the run (the console's identity; `ptsurg run` prints the one it made), "
                "or off (default: $PTSURG_SECURITY; one is required)")
      ->type_name("DIR|off");
  return c;
}

int run_web_console(WebConsoleOptions o) {
  const auto choice = security::resolve_choice(o.security);
  if (!choice) throw std::invalid_argument("console: " + security::no_choice_message());
  if (choice->off)
    std::fprintf(stderr, "ptsurg: warning: DDS-Security OFF (%s off): this console joins the domain open\n",
                 choice->source.c_str());
  else
    o.transport.security = security::load_credentials(choice->dir, "console");  // SecurityError: exit 2
  const Endpoint endpoint = parse_listen(o.listen, o.insecure);
  const std::string web_dir = find_web_dir(o.web_dir);
  if (!fs::is_regular_file(fs::path(o.dygraphs_dir) / "dygraph.min.js"))
    throw std::invalid_argument(fmt::format("--dygraphs-dir {}: no dygraph.min.js (install libjs-dygraphs: deploy/install.sh)",
                                            o.dygraphs_dir));
  ConsoleLimits limits;
  if (!o.scenario_file.empty()) limits = ConsoleLimits::from(config::load_scenario(o.scenario_file));

  struct sigaction sa {};
  sa.sa_handler = web_console_on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);  // a browser closing its stream is not a reason to die

  auto log = make_logger("console", "info");
  // A plot row every 20 ms of loop time (50 per second), 30 s kept.
  const auto every = static_cast<std::size_t>(std::max(1.0, std::round(0.02 / limits.dt_s)));
  ConsoleState state(limits, every, 1500);
  Bus bus(o.transport, state, log);

  const char* env_token = std::getenv("PTSURG_CONSOLE_TOKEN");
  const std::string token = env_token != nullptr && std::string(env_token).size() >= 16 ? env_token : make_token();

  httplib::Server server;
  server.new_task_queue = [] { return new httplib::ThreadPool(24); };
  server.set_keep_alive_timeout(2);
  // A small send buffer (accepted sockets inherit it): a browser that reads its
  // event stream slowly blocks the stream's writes within ~1 s of events, and
  // each write sends the newest state, instead of the kernel queueing minutes
  // of stale events for it.
  server.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    int bytes = 32 * 1024;
    ::setsockopt(sock, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
  });
  server.set_mount_point("/", web_dir);
  server.set_mount_point("/dygraphs", o.dygraphs_dir);
  server.set_default_headers({{"X-Content-Type-Options", "nosniff"}, {"X-Frame-Options", "DENY"}});

  server.Get("/api/state", [&](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(state.snapshot(monotonic_ns()).dump(), "application/json");
  });
  server.Get("/api/events", [&](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider("text/event-stream", [&](std::size_t, httplib::DataSink& sink) {
      std::uint64_t seq = 0, drawn = ~0ULL, wakes = 0;
      auto last_state = Clock::now() - std::chrono::seconds(1);
      auto last_points = last_state;
      const std::string retry = "retry: 1000\n\n";
      if (!sink.write(retry.data(), retry.size())) return false;
      while (!stop_flag().load()) {
        const auto now = Clock::now();
        const auto g = state.generation();
        if (g != drawn || now - last_state >= std::chrono::milliseconds(250)) {
          drawn = g;
          last_state = now;
          const std::string m = sse("state", state.snapshot(monotonic_ns()));
          if (!sink.write(m.data(), m.size())) return false;
        }
        if (now - last_points >= std::chrono::milliseconds(100)) {
          last_points = now;
          std::uint64_t newest = seq;
          json rows = state.points_since(seq, &newest);
          seq = newest;
          if (!rows.empty()) {
            const std::string m = sse("points", rows);
            if (!sink.write(m.data(), m.size())) return false;
          }
        }
        wakes = bus.wait(wakes, 50);
      }
      sink.done();
      return true;
    });
  });

  std::vector<std::string> origins;
  int port = endpoint.port;
  if (port == 0) {
    port = server.bind_to_any_port(endpoint.host);
    if (port <= 0) throw std::runtime_error(fmt::format("cannot listen on {}: no free port", endpoint.host));
  } else if (!server.bind_to_port(endpoint.host, port)) {
    throw std::runtime_error(fmt::format("cannot listen on {}:{} (in use, or not an address of this host)", endpoint.host, port));
  }
  origins.push_back(fmt::format("http://{}:{}", endpoint.host, port));
  if (endpoint.loopback) {
    for (const char* h : {"127.0.0.1", "localhost"}) {
      const std::string origin = fmt::format("http://{}:{}", h, port);
      if (origin != origins.front()) origins.push_back(origin);
    }
  }
  Actions actions(o, token, origins, bus, state, *log);
  for (const char* a : {"ack", "pause-audio", "resume"}) {
    const std::string action = a;
    server.Post("/api/" + action,
                [&actions, action](const httplib::Request& req, httplib::Response& res) { actions.handle(action, req, res); });
  }

  if (!endpoint.loopback)
    log->warn("--insecure: serving plain HTTP on {}:{}; the page and the token cross the network unencrypted",
              endpoint.host, port);
  std::printf("ptsurg console: domain %d, serving %s\nptsurg console: open %s/?token=%s\n", o.transport.domain_id,
              web_dir.c_str(), origins.front().c_str(), token.c_str());
  std::fflush(stdout);

  std::thread http([&server] { server.listen_after_bind(); });
  const auto until = o.duration_s > 0 ? Clock::now() + std::chrono::duration<double>(o.duration_s)
                                      : Clock::time_point::max();
  while (!stop_flag().load() && Clock::now() < until) {
    state.set_supervisor_present(bus.supervisor_present());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  request_stop();  // ends the event streams
  bus.wake();
  server.stop();
  http.join();
  return 0;
}

}  // namespace ptsurg::services::console
