// ptsurg_pingpong: the raw Fast DDS round trip between two processes, over the
// transport and endpoint QoS of the ptsurg loop (deploy/qos/ptsurg_qos.xml), as
// the floor against which the four-process loop's latency is judged
// (docs/performance.md, "The DDS loop").
//
//   ping  (this process)  releases exchange k at t0 + k / rate, writes Ping k,
//                         and waits (at most 0.9 of a period) for Pong k
//   pong  (a child, the same executable with --role pong) takes each Ping in
//                         its DataReaderListener and writes it back as a Pong
//                         from that callback: no buffer, no thread hand-off.
//                         With --handoff it hands the Ping to its main thread
//                         through a StepMailbox (services/common/step_mailbox.hpp)
//                         and writes the Pong from there, as a ptsurg service
//                         does: the difference is the cost of that hand-off
//   listen (--listeners N children, --role listen) read both topics and do
//                         nothing else, as the supervisor and the recorder read
//                         every loop topic: the difference is the cost of the
//                         fan-out (each write goes to 1 + N readers)
//
// Both topics use the loop topics' endpoint profiles (ptsurg_loop_writer /
// ptsurg_loop_reader: reliable, transient-local, 1000 samples of history,
// synchronous publication) and the participant profile of --profile, through the
// services' own Participant class (services/common/dds_participant.hpp). No
// deadline or lifespan is set: they are timers, not part of the delivery path.
//
// Measured exactly as the plant measures the loop (services/plant, realtime):
// the round trip of exchange k runs from the return of Ping k's write() to the
// ping's listener callback that takes Pong k; an exchange whose Pong has not
// arrived within 0.9 of a period is counted as missed, and a release that comes
// more than a period late as a missed period.
//
// Inputs:  --profile, --qos-file, --domain, --rate-hz, --duration-s, --handoff, --listeners N,
//          --rt-priority N (SCHED_FIFO for both processes, as `ptsurg run --rt-priority`),
//          --json FILE
// Outputs: one summary line on stdout; with --json, the figures as JSON:
//   {"profile", "handoff", "listeners", "rate_hz", "exchanges", "missed", "missed_periods",
//    "round_trip_us": {"p50", "p99", "max", "min"}}
// Exit codes: 0 done, 1 runtime failure (DDS, the pong never matched or died),
//   2 bad command line.

#include "pingpongPubSubTypes.h"
#include "services/common/clock.hpp"
#include "services/common/dds_participant.hpp"
#include "services/common/step_mailbox.hpp"
#include "services/common/topic_listener.hpp"
#include "services/launcher/child_process.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <fstream>
#include <optional>
#include <thread>

namespace ptsurg::services {

template <>
struct TopicTraits<bench::Ping> {
  using PubSubType = bench::PingPubSubType;
  static constexpr const char* name = "ptsurg_bench/ping";
  static constexpr const char* type = "Ping";
  static constexpr EndpointKind kind = EndpointKind::kLoop;
};

template <>
struct TopicTraits<bench::Pong> {
  using PubSubType = bench::PongPubSubType;
  static constexpr const char* name = "ptsurg_bench/pong";
  static constexpr const char* type = "Pong";
  static constexpr EndpointKind kind = EndpointKind::kLoop;
};

}  // namespace ptsurg::services

namespace {

namespace fs = std::filesystem;
using namespace ptsurg;
using services::dds::DataReader;
using services::dds::DataWriter;
using services::dds::SampleInfo;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

struct Options {
  std::string role = "ping";
  services::TransportOptions transport;
  double rate_hz = 1000.0;
  double duration_s = 30.0;
  double startup_timeout_s = 20.0;
  bool handoff = false;
  int listeners = 0;
  int rt_priority = 0;
  std::string json_file;
};

std::shared_ptr<spdlog::logger> make_log(const std::string& name) {
  auto log = std::make_shared<spdlog::logger>(name, std::make_shared<spdlog::sinks::stderr_sink_mt>());
  log->set_pattern("%Y-%m-%d %H:%M:%S.%e [%n] %l: %v");
  log->set_level(spdlog::level::warn);
  return log;
}

/// Round trips in ns and what went missing; percentiles by nearest rank, as the
/// launcher computes the loop's (services/launcher/launcher.cpp).
struct RoundTrips {
  std::vector<double> us;
  std::size_t missed = 0;          ///< no Pong k within 0.9 of a period
  std::size_t missed_periods = 0;  ///< release more than a period late

  double percentile(double q) const {
    if (us.empty()) return 0.0;
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(us.size())));
    return us[std::min(us.size() - 1, i == 0 ? 0 : i - 1)];
  }
};

/// Waits until `ready()` holds, `timeout_s` passes or a signal arrives.
template <class Pred>
bool wait_until(Pred ready, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!ready()) {
    if (g_stop.load() || std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

/// A command-line value the participant refused (a file that is not Fast DDS XML, a
/// profile it does not have): exit 2.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The participant of `o.transport`; what it refuses of the options is BadInput.
std::unique_ptr<services::Participant> make_participant(const std::string& name, const Options& o,
                                                        std::shared_ptr<spdlog::logger> log) {
  try {
    return std::make_unique<services::Participant>(name, o.transport, std::move(log));
  } catch (const services::DdsError& e) {
    if (std::string(e.what()).find("could not create") != std::string::npos) throw;
    throw BadInput(e.what());
  }
}

/// --role pong: echo every Ping as a Pong, until SIGTERM: from the listener
/// callback, or (--handoff) from the main thread, woken through a StepMailbox.
int run_pong(const Options& o) {
  auto log = make_log("pong");
  // The listener outlives the participant, whose destructor deletes the reader.
  DataWriter* writer = nullptr;
  bench::Pong pong;
  services::StepMailbox<bench::Ping> pings(1024);
  services::TopicListener<bench::Ping> listener(
      services::TopicTraits<bench::Ping>::name, log, nullptr, [&](const bench::Ping& ping, const SampleInfo&) {
        if (o.handoff) {
          pings.put(ping.stamp().k(), ping);
          return;
        }
        pong.stamp(ping.stamp());
        pong.payload(ping.payload());
        writer->write(&pong);
      });
  auto participant = make_participant("ptsurg_bench_pong", o, log);
  writer = participant->writer<bench::Pong>();
  participant->reader<bench::Ping>(&listener);
  std::optional<std::uint64_t> last;
  while (!g_stop.load()) {
    if (!o.handoff) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    bench::Ping ping;
    std::uint64_t k = 0;
    if (!pings.wait_newest(last, ping, k, std::chrono::milliseconds(100), g_stop)) continue;
    last = k;
    pong.stamp(ping.stamp());
    pong.payload(ping.payload());
    writer->write(&pong);
  }
  participant->flush(std::chrono::milliseconds(500));
  return kExitOk;
}

/// --role listen: read both topics, drop every sample, until SIGTERM.
int run_listen(const Options& o) {
  auto log = make_log("listen");
  services::TopicListener<bench::Ping> pings(services::TopicTraits<bench::Ping>::name, log, nullptr, nullptr);
  services::TopicListener<bench::Pong> pongs(services::TopicTraits<bench::Pong>::name, log, nullptr, nullptr);
  auto participant = make_participant("ptsurg_bench_listen", o, log);
  participant->reader<bench::Ping>(&pings);
  participant->reader<bench::Pong>(&pongs);
  while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return kExitOk;
}

/// --role ping: start the pong, pace the exchanges, collect the round trips.
int run_ping(const Options& o) {
  auto log = make_log("ping");
  struct Received {
    std::int64_t received_ns = 0;
  };
  services::StepMailbox<Received> replies(1024);
  services::TopicListener<bench::Pong> listener(
      services::TopicTraits<bench::Pong>::name, log, nullptr, [&](const bench::Pong& p, const SampleInfo&) {
        replies.put(p.stamp().k(), Received{services::monotonic_ns()});
      });
  auto participant = make_participant("ptsurg_bench_ping", o, log);
  DataWriter* writer = participant->writer<bench::Ping>();
  DataReader* reader = participant->reader<bench::Pong>(&listener);

  std::string tmpl = (fs::temp_directory_path() / "ptsurg-pingpong-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot create a log directory in /tmp");
  const fs::path log_dir = tmpl;
  struct RemoveDir {
    fs::path dir;
    ~RemoveDir() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } remove_log_dir{log_dir};
  const fs::path self = fs::read_symlink("/proc/self/exe");
  auto child_argv = [&](const char* role) {
    std::vector<std::string> argv{self.string(), "--role", role, "--domain", std::to_string(o.transport.domain_id),
                                  "--profile", o.transport.profile, "--rt-priority", std::to_string(o.rt_priority)};
    if (!o.transport.qos_file.empty()) {
      argv.push_back("--qos-file");
      argv.push_back(o.transport.qos_file);
    }
    if (o.handoff) argv.push_back("--handoff");
    return argv;
  };
  services::launcher::ChildProcess pong("pong", child_argv("pong"), log_dir / "pong.log");
  std::vector<services::launcher::ChildProcess> listeners;
  listeners.reserve(static_cast<std::size_t>(o.listeners));
  for (int i = 0; i < o.listeners; ++i)
    listeners.emplace_back(fmt::format("listener {}", i), child_argv("listen"), log_dir / fmt::format("listen{}.log", i));

  const bool matched = wait_until(
      [&] {
        return pong.poll().has_value() || (services::matched_count(writer) >= 1 + o.listeners &&
                                           services::matched_count(reader) > 0);
      },
      o.startup_timeout_s);
  if (auto st = pong.poll())
    throw std::runtime_error(fmt::format("the pong process ended ({}) before the run; log {}: {}", st->describe(),
                                         pong.log_file().string(), services::launcher::tail_of(pong.log_file(), 2)));
  if (!matched) {
    if (g_stop.load()) return kExitOk;
    throw std::runtime_error(fmt::format("the pong and {} listener(s) did not match within {:g} s (domain {}, profile {})",
                                         o.listeners, o.startup_timeout_s, o.transport.domain_id, o.transport.profile));
  }

  const auto exchanges = static_cast<std::uint64_t>(std::llround(o.duration_s * o.rate_hz));
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / o.rate_hz));
  const std::int64_t window_ns = period_ns * 9 / 10;
  RoundTrips trips;
  trips.us.reserve(exchanges);
  bench::Ping ping;
  for (std::size_t i = 0; i < ping.payload().size(); ++i) ping.payload()[i] = static_cast<double>(i);
  const std::int64_t t0_ns = services::monotonic_ns() + 10'000'000;  // 10 ms lead, as the plant
  for (std::uint64_t k = 0; k < exchanges && !g_stop.load(); ++k) {
    const std::int64_t release_ns = t0_ns + static_cast<std::int64_t>(k) * period_ns;
    if (services::monotonic_ns() > release_ns + period_ns)
      ++trips.missed_periods;
    else
      services::sleep_until_ns(release_ns);
    ping.stamp().k(k);
    ping.stamp().t_s(static_cast<double>(k) / o.rate_hz);
    ping.stamp().wall_ns(services::monotonic_ns());
    writer->write(&ping);
    const std::int64_t sent_ns = services::monotonic_ns();
    Received r;
    const std::int64_t wait_ns = std::max<std::int64_t>(release_ns + window_ns - services::monotonic_ns(), 0);
    if (replies.wait_take(k, r, std::chrono::nanoseconds(wait_ns), g_stop))
      trips.us.push_back(1e-3 * static_cast<double>(r.received_ns - sent_ns));
    else
      ++trips.missed;
  }
  for (auto& l : listeners)
    if (auto st = l.poll())
      throw std::runtime_error(fmt::format("{} ended during the run ({}); log {}", l.name(), st->describe(),
                                           services::launcher::tail_of(l.log_file(), 2)));
  pong.stop(std::chrono::milliseconds(2000));
  for (auto& l : listeners) l.stop(std::chrono::milliseconds(2000));

  std::sort(trips.us.begin(), trips.us.end());
  const double p50 = trips.percentile(0.50), p99 = trips.percentile(0.99);
  const double max = trips.us.empty() ? 0.0 : trips.us.back(), min = trips.us.empty() ? 0.0 : trips.us.front();
  std::printf("ping-pong (%s%s, %d listener(s), %g Hz, %llu exchanges): round trip p50 %.1f us, p99 %.1f us, max %.1f us; "
              "%zu missed, %zu missed periods\n",
              o.transport.profile.c_str(), o.handoff ? ", hand-off" : "", o.listeners, o.rate_hz, static_cast<unsigned long long>(exchanges), p50, p99, max,
              trips.missed, trips.missed_periods);
  if (!o.json_file.empty()) {
    std::ofstream f(o.json_file);
    f << fmt::format(
        "{{\"profile\": \"{}\", \"handoff\": {}, \"listeners\": {}, \"rate_hz\": {}, \"exchanges\": {}, \"missed\": {}, \"missed_periods\": {}, "
        "\"round_trip_us\": {{\"p50\": {}, \"p99\": {}, \"max\": {}, \"min\": {}}}}}\n",
        o.transport.profile, o.handoff ? "true" : "false", o.listeners, o.rate_hz, exchanges, trips.missed, trips.missed_periods, p50, p99, max, min);
    if (!f) throw std::runtime_error("cannot write " + o.json_file);
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Raw Fast DDS ping-pong over the ptsurg loop QoS (docs/performance.md)", "ptsurg_pingpong"};
  app.add_option("--role", o.role, "ping (default: starts the pong and the listeners itself), pong or listen")
      ->check(CLI::IsMember({"ping", "pong", "listen"}));
  app.add_option("--profile", o.transport.profile, "Participant profile: ptsurg_shm (default), ptsurg_udp, ptsurg_test");
  app.add_option("--qos-file", o.transport.qos_file,
                 "Fast DDS XML profiles (default: $PTSURG_QOS_FILE or deploy/qos/ptsurg_qos.xml)")
      ->type_name("FILE")
      ->check(CLI::ExistingFile);
  app.add_option("--domain", o.transport.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--rate-hz", o.rate_hz, "Exchanges per second")->check(CLI::Range(1.0, 20000.0));
  app.add_option("--duration-s", o.duration_s, "Length of the run")->check(CLI::Range(0.01, 3600.0));
  app.add_option("--startup-timeout-s", o.startup_timeout_s, "Longest wait for the pong to match")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_flag("--handoff", o.handoff,
               "The pong answers from its main thread, woken through a StepMailbox, as a ptsurg service");
  app.add_option("--listeners", o.listeners, "Extra processes that read both topics (the loop has 2: supervisor, recorder)")
      ->check(CLI::Range(0, 8));
  app.add_option("--rt-priority", o.rt_priority,
                 "Run both processes with SCHED_FIFO at this priority (1-99; needs the privilege; 0: normal)")
      ->check(CLI::Range(0, 99));
  app.add_option("--json", o.json_file, "Also write the figures to FILE as JSON")->type_name("FILE");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "ptsurg_pingpong: error: %s (see --help)\n", e.what());
    return kExitBadInput;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  if (o.rt_priority > 0) {  // before any DDS thread exists: they inherit it
    sched_param p{};
    p.sched_priority = o.rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0)
      std::fprintf(stderr, "ptsurg_pingpong: warning: --rt-priority %d: SCHED_FIFO refused (%s)\n", o.rt_priority,
                   std::strerror(errno));
  }
  try {
    if (o.role == "pong") return run_pong(o);
    if (o.role == "listen") return run_listen(o);
    return run_ping(o);
  } catch (const BadInput& e) {
    std::fprintf(stderr, "ptsurg_pingpong: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ptsurg_pingpong: error: %s\n", e.what());
    return kExitFailure;
  }
}
