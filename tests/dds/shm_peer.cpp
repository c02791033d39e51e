// A test peer for shm_restart_test.cpp: a participant of the given domain with a
// reader of AlarmAck (reliable, volatile) that prints "received <alarm_id>" for
// each sample. With --block, the first sample's callback never returns: the
// shared-memory listener of the peer's user port is then busy, not waiting, as a
// 1 kHz service's often is when it is killed (Fast DDS's watchdog sees only
// waiting listeners die).
//
// With --fastdds-id, Fast DDS chooses the participant id (the behaviour before
// unused_participant_id), to show what the test guards against.
//
//   test_dds_shm_peer DOMAIN QOS_FILE [--block] [--fastdds-id]

#include "services/common/dds_participant.hpp"
#include "services/common/service.hpp"
#include "services/common/topic_listener.hpp"

#include <fastdds/dds/log/Log.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

using namespace ptsurg::services;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s DOMAIN QOS_FILE [--block] [--fastdds-id]\n", argv[0]);
    return 2;
  }
  bool block = false, fastdds_id = false;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--block") block = true;
    else if (a == "--fastdds-id") fastdds_id = true;
    else {
      std::fprintf(stderr, "shm_peer: unknown option '%s'\n", argv[i]);
      return 2;
    }
  }
  if (std::getenv("PTSURG_SHM_TEST_VERBOSE") != nullptr)
    eprosima::fastdds::dds::Log::SetVerbosity(eprosima::fastdds::dds::Log::Warning);
  auto log = make_logger("shm_peer", "info");
  TransportOptions t;
  t.domain_id = std::atoi(argv[1]);
  t.qos_file = argv[2];
  t.profile = "ptsurg_test";
  if (fastdds_id) t.participant_id = -1;
  try {
    Participant p("shm_peer", t, log);
    TopicListener<ptsurg::idl::AlarmAck> listener(
        topics::kAlarmAck, log, nullptr, [&](const ptsurg::idl::AlarmAck& a, const ptsurg::services::dds::SampleInfo&) {
          std::printf("received %u\n", a.alarm_id());
          std::fflush(stdout);
          if (block) {
            std::printf("blocked\n");
            std::fflush(stdout);
            for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
          }
        });
    auto* r = p.reader<ptsurg::idl::AlarmAck>(&listener);
    std::printf("ready\n");
    std::fflush(stdout);
    for (int was = 0;;) {
      const int now = matched_count(r);
      if (now != was) std::printf("matched %d writer(s)\n", now);
      std::fflush(stdout);
      was = now;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shm_peer: %s\n", e.what());
    return 1;
  }
}
