#include "services/common/dds_participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/rtps/common/GuidPrefix_t.hpp>
#include <fmt/format.h>

#include <arpa/inet.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>
#include <sstream>

#ifndef PTSURG_DEFAULT_QOS_FILE
#define PTSURG_DEFAULT_QOS_FILE "deploy/qos/ptsurg_qos.xml"
#endif

namespace ptsurg::services {

namespace {

using eprosima::fastrtps::types::ReturnCode_t;

const char* writer_profile(EndpointKind k) {
  switch (k) {
    case EndpointKind::kLoop: return "ptsurg_loop_writer";
    case EndpointKind::kState: return "ptsurg_state_writer";
    case EndpointKind::kEvent: return "ptsurg_event_writer";
    case EndpointKind::kAlarm: return "ptsurg_alarm_writer";
    case EndpointKind::kRequest: return "ptsurg_request_writer";
    case EndpointKind::kTap: return "ptsurg_tap_writer";
  }
  return "";
}

const char* reader_profile(EndpointKind k) {
  switch (k) {
    case EndpointKind::kLoop: return "ptsurg_loop_reader";
    case EndpointKind::kState: return "ptsurg_state_reader";
    case EndpointKind::kEvent: return "ptsurg_event_reader";
    case EndpointKind::kAlarm: return "ptsurg_alarm_reader";
    case EndpointKind::kRequest: return "ptsurg_request_reader";
    case EndpointKind::kTap: return "ptsurg_tap_reader";
  }
  return "";
}

/// Loads each XML file once per process (the factory keeps the profiles).
void load_profiles(const std::string& file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(file) > 0) return;
  if (!std::filesystem::is_regular_file(file))
    throw DdsError(fmt::format("QoS profiles file '{}' does not exist (set --qos-file or PTSURG_QOS_FILE)", file));
  if (dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK)
    throw DdsError(fmt::format("{}: not a valid Fast DDS XML profiles file", file));
  loaded.insert(file);
}

/// Rounded to the nanosecond (Duration_t(long double) truncates: 0.303 s would become 302.999999 ms).
eprosima::fastrtps::Duration_t seconds(double s) {
  const long long ns = std::llround(s * 1e9);
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ns / 1'000'000'000LL),
                                        static_cast<std::uint32_t>(ns % 1'000'000'000LL));
}

template <class Qos>
void apply_timing(Qos& qos, const TopicTiming* timing, TimingPolicy policy) {
  if (timing == nullptr) return;
  if (policy.deadline) qos.deadline().period = seconds(timing->deadline_s);
  if (policy.lifespan) qos.lifespan().duration = seconds(timing->lifespan_s);
}

std::string timing_note(const TopicTiming* timing, TimingPolicy policy) {
  if (timing == nullptr) return "";
  return fmt::format(", deadline {}, lifespan {}",
                     policy.deadline ? fmt::format("{:g} ms", 1e3 * timing->deadline_s) : "off",
                     policy.lifespan ? fmt::format("{:g} ms", 1e3 * timing->lifespan_s) : "off");
}

}  // namespace

std::string default_qos_file() {
  if (const char* env = std::getenv("PTSURG_QOS_FILE"); env != nullptr && *env != '\0') return env;
  return PTSURG_DEFAULT_QOS_FILE;
}

int unused_participant_id(int domain_id, const std::string& shm_dir, PortRule rule) {
  namespace fs = std::filesystem;
  std::error_code ec;
  auto used = [&](int port) { return fs::exists(fs::path(shm_dir) / fmt::format("fastrtps_port{}", port), ec); };
  const int first = rule.base + rule.domain_gain * domain_id;
  for (int id = 0; rule.user_unicast + rule.participant_gain * id < rule.domain_gain; ++id) {
    if (used(first + rule.meta_unicast + rule.participant_gain * id)) continue;
    if (used(first + rule.user_unicast + rule.participant_gain * id)) continue;
    return id;
  }
  return -1;
}

Participant::Participant(const std::string& name, const TransportOptions& o,
                         std::shared_ptr<spdlog::logger> log)
    : name_(name), log_(std::move(log)) {
  if (o.domain_id < 0 || o.domain_id > 232)
    throw DdsError(fmt::format("--domain must be in [0, 232] (got {})", o.domain_id));
  const std::string file = o.qos_file.empty() ? default_qos_file() : o.qos_file;
  load_profiles(file);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(o.profile, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError(fmt::format("{}: no participant profile '{}' (ptsurg_shm, ptsurg_udp, ptsurg_test)", file,
                               o.profile));
  qos.name(name);
  if (o.security) {
    identity_ = o.security->identity;
    for (const auto& [key, value] : o.security->properties()) qos.properties().properties().emplace_back(key, value);
  }
  // Unless the profile sets one: a participant id whose shared-memory ports no
  // killed process left behind (see unused_participant_id).
  int requested = o.participant_id;
  // $PTSURG_PARTICIPANT_ID: "fastdds" (Fast DDS's own choice, -1) or an id, for every
  // participant of the process (an operator's override, like $PTSURG_QOS_FILE).
  if (const char* env = std::getenv("PTSURG_PARTICIPANT_ID"); env != nullptr && *env != '\0') {
    const std::string v = env;
    char* end = nullptr;
    const long id = std::strtol(env, &end, 10);
    if (v == "fastdds") requested = -1;
    else if (*end == '\0' && id >= 0 && id <= 119) requested = static_cast<int>(id);
    else throw DdsError(fmt::format("$PTSURG_PARTICIPANT_ID '{}': not 'fastdds' nor an id in [0, 119]", v));
  }
  if (requested >= -1) {
    qos.wire_protocol().participant_id = requested;
  } else if (qos.wire_protocol().participant_id < 0) {
    const auto& port = qos.wire_protocol().port;
    PortRule rule;
    rule.base = static_cast<int>(port.portBase);
    rule.domain_gain = static_cast<int>(port.domainIDGain);
    rule.participant_gain = static_cast<int>(port.participantIDGain);
    rule.meta_unicast = static_cast<int>(port.offsetd1);
    rule.user_unicast = static_cast<int>(port.offsetd3);
    qos.wire_protocol().participant_id = unused_participant_id(o.domain_id, "/dev/shm", rule);
  }
  for (const auto& peer : o.peers) {
    eprosima::fastrtps::rtps::Locator_t loc;
    loc.kind = LOCATOR_KIND_UDPv4;
    in_addr addr{};
    if (inet_pton(AF_INET, peer.c_str(), &addr) != 1 || !eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, peer))
      throw DdsError(fmt::format("--peer '{}': not an IPv4 address", peer));
    qos.wire_protocol().builtin.initialPeersList.push_back(loc);
  }
  participant_ = factory->create_participant(static_cast<dds::DomainId_t>(o.domain_id), qos);
  if (participant_ == nullptr && o.security)
    throw DdsError(fmt::format("could not create the secured DomainParticipant '{}' (identity '{}', keystore files "
                               "{}, {}, {}): the security plugins refused them (see the Fast DDS error above)",
                               name, identity_, o.security->certificate.string(), o.security->permissions.string(),
                               o.security->governance.string()));
  if (participant_ == nullptr)
    throw DdsError(fmt::format("could not create DomainParticipant '{}' on domain {} with profile '{}'", name,
                               o.domain_id, o.profile));
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  if (publisher_ == nullptr) throw DdsError(fmt::format("{}: could not create the Publisher", name));
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (subscriber_ == nullptr) throw DdsError(fmt::format("{}: could not create the Subscriber", name));
  std::ostringstream prefix;
  prefix << participant_->guid().guidPrefix;
  log_->info("participant '{}' on domain {} (profile '{}' of {}{}; participant id {}, GUID prefix {}), {}", name,
             o.domain_id, o.profile, file, o.peers.empty() ? "" : fmt::format(", {} extra peer(s)", o.peers.size()),
             qos.wire_protocol().participant_id, prefix.str(),
             o.security ? fmt::format("secured as identity '{}' ({})", identity_, security::subject_of(identity_))
                        : std::string("open (no DDS-Security)"));
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  if (participant_->delete_contained_entities() != ReturnCode_t::RETCODE_OK)
    log_->warn("{}: delete_contained_entities failed", name_);
  if (dds::DomainParticipantFactory::get_instance()->delete_participant(participant_) != ReturnCode_t::RETCODE_OK)
    log_->warn("{}: delete_participant failed", name_);
}

void Participant::flush(std::chrono::milliseconds timeout) {
  if (publisher_ == nullptr) return;
  if (publisher_->wait_for_acknowledgments(seconds(1e-3 * static_cast<double>(timeout.count()))) !=
      ReturnCode_t::RETCODE_OK)
    log_->debug("{}: not every sample was acknowledged within {} ms", name_, timeout.count());
}

dds::Topic* Participant::topic(const char* topic_name, const char* type_name, dds::TopicDataType* type) {
  dds::TypeSupport support(type);  // owns `type`
  if (auto it = topics_.find(topic_name); it != topics_.end()) return it->second;
  if (support.register_type(participant_) != ReturnCode_t::RETCODE_OK)
    throw DdsError(fmt::format("{}: could not register type {}", name_, type_name));
  dds::Topic* t = participant_->create_topic(topic_name, support.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw DdsError(fmt::format("{}: could not create topic {}", name_, topic_name));
  topics_.emplace(topic_name, t);
  return t;
}

dds::DataWriter* Participant::make_writer(dds::Topic* t, EndpointKind kind, const TopicTiming* timing,
                                          TimingPolicy policy, dds::DataWriterListener* listener) {
  const char* profile = writer_profile(kind);
  dds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError(fmt::format("QoS profiles: no data_writer profile '{}'", profile));
  apply_timing(qos, timing, policy);
  if (!identity_.empty()) qos.data_sharing().off();  // Fast DDS 2.9: data sharing bypasses the crypto plugin
  dds::DataWriter* w = publisher_->create_datawriter(t, qos, listener, dds::StatusMask::all());
  if (w == nullptr && !identity_.empty())
    throw DdsError(fmt::format("{}: the DataWriter of {} was refused: identity '{}' may not publish it (its "
                               "permissions, docs/security.md)",
                               name_, t->get_name(), identity_));
  if (w == nullptr)
    throw DdsError(fmt::format("{}: could not create the DataWriter of {}", name_, t->get_name()));
  log_->debug("writer {} ({}{})", t->get_name(), profile, timing_note(timing, policy));
  return w;
}

dds::DataReader* Participant::make_reader(dds::Topic* t, EndpointKind kind, const TopicTiming* timing,
                                          TimingPolicy policy, dds::DataReaderListener* listener,
                                          const char* profile) {
  if (profile == nullptr) profile = reader_profile(kind);
  dds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError(fmt::format("QoS profiles: no data_reader profile '{}'", profile));
  apply_timing(qos, timing, policy);
  if (!identity_.empty()) qos.data_sharing().off();
  dds::DataReader* r = subscriber_->create_datareader(t, qos, listener, dds::StatusMask::all());
  if (r == nullptr && !identity_.empty())
    throw DdsError(fmt::format("{}: the DataReader of {} was refused: identity '{}' may not subscribe to it (its "
                               "permissions, docs/security.md)",
                               name_, t->get_name(), identity_));
  if (r == nullptr)
    throw DdsError(fmt::format("{}: could not create the DataReader of {}", name_, t->get_name()));
  log_->debug("reader {} ({}{})", t->get_name(), profile, timing_note(timing, policy));
  return r;
}

int matched_count(dds::DataWriter* w) {
  dds::PublicationMatchedStatus st;
  if (w->get_publication_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
  return st.current_count;
}

int matched_count(dds::DataReader* r) {
  dds::SubscriptionMatchedStatus st;
  if (r->get_subscription_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
  return st.current_count;
}

}  // namespace ptsurg::services
