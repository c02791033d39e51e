// A service killed while its shared-memory listener is busy, then restarted: the
// survivors' samples reach the new process (services/common/dds_participant.hpp,
// unused_participant_id). With Fast DDS 2.9.1's own choice of participant id the
// new process took the killed one's ports; Fast DDS took them for zombies,
// unlinked and recreated them, and the survivor kept writing to the unlinked copy:
// nothing reached the new process over shared memory.

#include "services/common/dds_participant.hpp"
#include "services/common/service.hpp"
#include "services/launcher/child_process.hpp"
#include "services/launcher/shm_cleanup.hpp"
#include "tests/dds/launch_fixture.hpp"

#include <catch2/catch.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <signal.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <thread>

using namespace ptsurg::services;
namespace fs = std::filesystem;

namespace {

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Waits up to `timeout` for `text` in the file, calling `tick` every 20 ms meanwhile.
bool wait_for_text(const fs::path& file, const std::string& text, std::chrono::milliseconds timeout,
                   const std::function<void()>& tick) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (read_all(file).find(text) != std::string::npos) return true;
    tick();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return read_all(file).find(text) != std::string::npos;
}

std::string participant_id(const std::string& log) {
  std::smatch m;
  static const std::regex id("participant id (-?[0-9]+)");
  return std::regex_search(log, m, id) ? m[1].str() : "?";
}

std::vector<std::string> args(const std::string& peer, int domain, const std::string& qos,
                              const std::vector<std::string>& extra, bool block) {
  std::vector<std::string> a{peer, std::to_string(domain), qos};
  if (block) a.push_back("--block");
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

}  // namespace

TEST_CASE("a peer killed while busy and restarted receives the survivor's samples over shared memory",
          "[dds][shm]") {
  constexpr int kDomain = 137;
  ptsurg::testing::TempDir tmp;
  const std::string qos = ptsurg::testing::kSourceDir + "/deploy/qos/ptsurg_qos.xml";
  const std::string peer = std::string(PTSURG_TEST_PEER);
  // PTSURG_SHM_PEER_FASTDDS_ID=1: the peers let Fast DDS choose their participant id
  // (the behaviour before the fix; the test then fails with Fast DDS 2.9.1).
  std::vector<std::string> extra;
  if (const char* e = std::getenv("PTSURG_SHM_PEER_FASTDDS_ID"); e != nullptr && std::string(e) == "1")
    extra.push_back("--fastdds-id");
  if (std::getenv("PTSURG_SHM_TEST_VERBOSE") != nullptr)
    eprosima::fastdds::dds::Log::SetVerbosity(eprosima::fastdds::dds::Log::Warning);
  auto log = make_logger("survivor", "warn");
  TransportOptions t;
  t.domain_id = kDomain;
  t.qos_file = qos;
  t.profile = "ptsurg_test";
  Participant survivor("survivor", t, log);
  auto* w = survivor.writer<ptsurg::idl::AlarmAck>();
  std::uint32_t n = 0;
  const bool verbose = std::getenv("PTSURG_SHM_TEST_VERBOSE") != nullptr;
  auto send = [&] {
    ptsurg::idl::AlarmAck a;
    ++n;
    a.alarm_id(7);  // AlarmAck is keyed by alarm id: one instance (the default limit is 10)
    a.request(ptsurg::idl::OPERATOR_REQUEST_ACKNOWLEDGE);
    a.operator_id("test");
    const bool ok = w->write(&a);
    if (verbose && (n % 50 == 0 || !ok))
      std::fprintf(stderr, "sample %u: write %s, %d reader(s) matched\n", n, ok ? "ok" : "FAILED", matched_count(w));
  };
  auto matched = [&] { return matched_count(w) > 0; };

  // The first peer takes a sample and stays in its callback; killed there.
  const fs::path log1 = tmp.path / "peer-1.log";
  auto peer1 = std::make_unique<launcher::ChildProcess>("peer", args(peer, kDomain, qos, extra, true), log1);
  REQUIRE(wait_for_text(log1, "ready", std::chrono::seconds(20), [] {}));
  for (int i = 0; i < 500 && !matched(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  REQUIRE(matched());
  {
    INFO("peer 1: " << read_all(log1));
    REQUIRE(wait_for_text(log1, "blocked", std::chrono::seconds(10), send));
  }
  for (int i = 0; i < 20; ++i) send();  // queued in its port
  REQUIRE(::kill(peer1->pid(), SIGKILL) == 0);
  REQUIRE(peer1->wait_for(std::chrono::seconds(5)));

  // The restarted peer: the survivor's new samples reach it.
  const fs::path log2 = tmp.path / "peer-2.log";
  auto peer2 = std::make_unique<launcher::ChildProcess>("peer", args(peer, kDomain, qos, extra, false), log2);
  REQUIRE(wait_for_text(log2, "ready", std::chrono::seconds(20), [] {}));
  const bool received = wait_for_text(log2, "received", std::chrono::seconds(10), send);
  UNSCOPED_INFO("survivor's writer matched " << matched_count(w) << " reader(s) at the end");
  INFO("peer 1 (participant id " << participant_id(read_all(log1)) << "): " << read_all(log1));
  INFO("peer 2 (participant id " << participant_id(read_all(log2)) << "): " << read_all(log2));
  CHECK(received);
  CHECK(participant_id(read_all(log1)) != participant_id(read_all(log2)));
  peer2->stop(std::chrono::milliseconds(2000));
}
