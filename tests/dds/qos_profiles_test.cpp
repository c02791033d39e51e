// The XML profiles of deploy/qos/ptsurg_qos.xml load, say what they promise
// (reliability, durability, history, transports), and the endpoints the services
// create carry the deadline and lifespan computed from the delay model.

#include "services/common/dds_participant.hpp"
#include "services/common/loop_tap.hpp"
#include "services/common/service.hpp"

#include <catch2/catch.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <memory>

using namespace ptsurg::services;
namespace idl = ptsurg::idl;
namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

const std::string kQosFile = std::string(PTSURG_SOURCE_DIR) + "/deploy/qos/ptsurg_qos.xml";
constexpr int kDomain = 41;

fdds::DomainParticipantQos participant_qos(const std::string& profile) {
  auto* f = fdds::DomainParticipantFactory::get_instance();
  REQUIRE(f->load_XML_profiles_file(kQosFile) == ReturnCode_t::RETCODE_OK);
  fdds::DomainParticipantQos q;
  REQUIRE(f->get_participant_qos_from_profile(profile, q) == ReturnCode_t::RETCODE_OK);
  return q;
}

}  // namespace

TEST_CASE("participant profiles choose their transports", "[qos][xml]") {
  using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;

  const auto shm = participant_qos("ptsurg_shm");
  CHECK_FALSE(shm.transport().use_builtin_transports);
  REQUIRE(shm.transport().user_transports.size() == 1);
  const auto shm_t = std::dynamic_pointer_cast<SharedMemTransportDescriptor>(shm.transport().user_transports[0]);
  REQUIRE(shm_t != nullptr);
  // A killed peer's port is recognised as dead within 250 ms, not the default 1 s.
  CHECK(shm_t->healthy_check_timeout_ms() == 250);

  const auto udp = participant_qos("ptsurg_udp");
  CHECK_FALSE(udp.transport().use_builtin_transports);
  REQUIRE(udp.transport().user_transports.size() == 2);

  // CI: shared memory, and UDP only on the loopback interface, unicast discovery to it.
  const auto test = participant_qos("ptsurg_test");
  CHECK_FALSE(test.transport().use_builtin_transports);
  bool has_shm = false, has_loopback_udp = false;
  for (const auto& t : test.transport().user_transports) {
    if (std::dynamic_pointer_cast<SharedMemTransportDescriptor>(t)) has_shm = true;
    if (auto u = std::dynamic_pointer_cast<UDPv4TransportDescriptor>(t)) {
      REQUIRE(u->interfaceWhiteList.size() == 1);
      CHECK(u->interfaceWhiteList[0] == "127.0.0.1");
      has_loopback_udp = true;
    }
  }
  CHECK(has_shm);
  CHECK(has_loopback_udp);
  REQUIRE(test.wire_protocol().builtin.initialPeersList.size() == 1);
}

TEST_CASE("loop endpoints get the computed deadline and lifespan and the static QoS of the XML", "[qos][xml][dds]") {
  TransportOptions t;
  t.domain_id = kDomain;
  t.qos_file = kQosFile;
  t.profile = "ptsurg_test";
  Participant p("ptsurg_qos_test", t, make_logger("qos_test", "warn"));

  const TopicTiming timing = topic_timing(topics::kActuatorCommand, 1e-3, {0.05, 0.35}, 0.002);
  fdds::DataWriter* w = p.writer<idl::ActuatorCommand>(&timing, TimingPolicy{true, true});
  REQUIRE(w != nullptr);
  const fdds::DataWriterQos wq = w->get_qos();
  CHECK(wq.deadline().period.to_ns() == 303'000'000);  // 1 ms + (350 − 50) ms + 2 ms
  CHECK(wq.lifespan().duration.to_ns() == 352'000'000);
  CHECK(wq.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS);
  CHECK(wq.durability().kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  CHECK(wq.history().kind == fdds::KEEP_LAST_HISTORY_QOS);
  CHECK(wq.history().depth == 1000);

  fdds::DataReader* r = p.reader<idl::ActuatorCommand>(nullptr, &timing, TimingPolicy{true, false});
  REQUIRE(r != nullptr);
  const fdds::DataReaderQos rq = r->get_qos();
  CHECK(rq.deadline().period.to_ns() == 303'000'000);
  CHECK(rq.lifespan().duration == eprosima::fastrtps::c_TimeInfinite);

  // The heartbeat keeps one sample per service.
  fdds::DataWriter* hb = p.writer<idl::Heartbeat>();
  CHECK(hb->get_qos().history().depth == 1);
  CHECK(hb->get_qos().deadline().period == eprosima::fastrtps::c_TimeInfinite);
}

TEST_CASE("alarms are kept per id for late consoles, and operator requests are never replayed", "[qos][xml][dds]") {
  TransportOptions t;
  t.domain_id = kDomain;
  t.qos_file = kQosFile;
  t.profile = "ptsurg_test";
  Participant p("ptsurg_qos_alarm_test", t, make_logger("qos_test3", "warn"));

  const fdds::DataWriterQos alarm = p.writer<idl::Alarm>()->get_qos();
  CHECK(alarm.durability().kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  CHECK(alarm.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS);
  CHECK(alarm.history().depth == 1);  // per instance: the current state of each alarm
  CHECK(alarm.resource_limits().max_instances >= 100);
  const fdds::DataReaderQos alarm_r = p.reader<idl::Alarm>(nullptr)->get_qos();
  CHECK(alarm_r.durability().kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS);

  const fdds::DataWriterQos ack = p.writer<idl::AlarmAck>()->get_qos();
  CHECK(ack.durability().kind == fdds::VOLATILE_DURABILITY_QOS);
  CHECK(ack.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS);
  CHECK(p.reader<idl::AlarmAck>(nullptr)->get_qos().durability().kind == fdds::VOLATILE_DURABILITY_QOS);

  // A late plant still learns of a HOLD in force.
  CHECK(p.writer<idl::SafetyCommand>()->get_qos().durability().kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
}

TEST_CASE("a loop tap offers the tap deadline, never a lifespan, and keeps 1 s of batches", "[qos][xml][dds]") {
  TransportOptions t;
  t.domain_id = kDomain;
  t.qos_file = kQosFile;
  t.profile = "ptsurg_test";
  Participant p("ptsurg_qos_tap_test", t, make_logger("qos_test5", "warn"));
  auto log = make_logger("qos_test6", "warn");

  // τ in [50, 350] ms at 1 kHz: the command's deadline is 303 ms; its tap writes
  // every 10 steps, so a batch is due 9 periods later than a sample: 312 ms.
  const TopicTiming loop = topic_timing(topics::kActuatorCommand, 1e-3, {0.05, 0.35}, 0.002);
  LoopTap<idl::ActuatorCommand> tap(p, "controller", loop, TimingPolicy{true, true}, *log);
  CHECK(tap.every() == 10);
  CHECK(tap.timing().topic == topics::kActuatorCommandTap);
  const fdds::DataWriterQos q = tap.writer()->get_qos();
  CHECK(q.deadline().period.to_ns() == 312'000'000);
  CHECK(q.lifespan().duration == eprosima::fastrtps::c_TimeInfinite);  // a late batch is still every sample
  CHECK(q.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS);
  CHECK(q.durability().kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  CHECK(q.history().depth == 100);
  const fdds::DataReaderQos rq = p.reader<idl::ActuatorCommandTap>(nullptr)->get_qos();
  CHECK(rq.history().depth == 100);
  CHECK(rq.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS);

  // Under lockstep (policy off) nothing timed is applied; the batch size follows dt.
  LoopTap<idl::StateEstimate> lock(p, "estimator", topic_timing(topics::kStateEstimate, 2e-3, {}, 0.0),
                                   TimingPolicy{false, false}, *log);
  CHECK(lock.every() == 5);
  CHECK(lock.writer()->get_qos().deadline().period == eprosima::fastrtps::c_TimeInfinite);
  CHECK(tap_every(1e-5) == kTapMaxSamples);  // bounded by the IDL's sequence bound
  CHECK(tap_every(0.5) == 1);
}

TEST_CASE("a missing profile or file is a clear error", "[qos][xml]") {
  TransportOptions t;
  t.domain_id = kDomain;
  t.qos_file = kQosFile;
  t.profile = "no_such_profile";
  CHECK_THROWS_WITH(Participant("x", t, make_logger("qos_test2", "warn")),
                    Catch::Contains("no participant profile 'no_such_profile'"));
  t.qos_file = "/nonexistent/ptsurg_qos.xml";
  CHECK_THROWS_WITH(Participant("x", t, make_logger("qos_test3", "warn")), Catch::Contains("does not exist"));
  t.qos_file = kQosFile;
  t.profile = "ptsurg_test";
  t.peers = {"not-an-address"};
  CHECK_THROWS_WITH(Participant("x", t, make_logger("qos_test4", "warn")), Catch::Contains("not an IPv4 address"));
}
