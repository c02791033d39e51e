#pragma once
// One DomainParticipant with its topics, publisher and subscriber; every entity
// is checked at creation (DdsError names it) and the destructor tears all of them
// down (delete_contained_entities, then delete_participant).
//
// Static QoS comes from the XML profiles (deploy/qos/ptsurg_qos.xml): the
// participant profile chooses the transports; each endpoint takes the profile of
// its topic's kind (TopicTraits<T>::kind). The timing QoS of a loop topic
// (deadline, lifespan) is passed in, computed from the scenario (timing_qos.hpp).
//
// With TransportOptions::security the participant loads the DDS-Security builtin
// plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC) with that identity's files;
// a writer or reader its permissions do not grant is refused (DdsError naming the
// topic and the identity).

#include "security/keystore.hpp"
#include "services/common/dds_types.hpp"
#include "services/common/timing_qos.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <spdlog/logger.h>

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ptsurg::services {

namespace dds = eprosima::fastdds::dds;

/// A DDS entity could not be created or an XML profile is missing.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where and how a participant talks.
struct TransportOptions {
  int domain_id = 0;               ///< DDS domain, [0, 232]
  std::string qos_file;            ///< XML profiles; empty: default_qos_file()
  std::string profile = "ptsurg_shm";  ///< participant profile of that file
  std::vector<std::string> peers;  ///< extra UDPv4 initial peers (IPv4 addresses)
  /// DDS-Security (docs/security.md): the identity's validated files, or none (an
  /// open participant). Secured, every endpoint has data sharing off.
  std::optional<security::Credentials> security;
  /// RTPS participant id: kUnusedParticipantId (default) takes unused_participant_id()
  /// unless the profile sets one; -1 leaves the choice to Fast DDS (which reuses a
  /// killed process's ports); >= 0 is taken as given. $PTSURG_PARTICIPANT_ID
  /// ("fastdds" or an id) overrides it.
  int participant_id = -2;
};
inline constexpr int kUnusedParticipantId = -2;

/// $PTSURG_QOS_FILE if set, else deploy/qos/ptsurg_qos.xml of the source tree.
std::string default_qos_file();

/// RTPS port numbers of a participant (the shared-memory transport uses the same
/// numbers for its ports, files `fastrtps_port<N>` in /dev/shm).
struct PortRule {
  int base = 7400, domain_gain = 250, participant_gain = 2, meta_unicast = 10, user_unicast = 11;
};

/// The lowest participant id of `domain_id` neither of whose unicast ports
/// (metatraffic, user) has a `fastrtps_port<N>` file in `shm_dir`, or -1 if none
/// in [0, 119] (the ids whose ports stay within the domain's 250).
///
/// Why: Fast DDS 2.9.1 gives a restarted process the killed one's participant id
/// (its port numbers), finds the killed one's port a zombie, unlinks it and creates
/// a new one without marking the old one failed. Survivors that had opened the old
/// port keep writing to the unlinked copy, which nobody reads: they never reach the
/// restarted process over shared memory (docs/performance.md, "A killed and
/// restarted controller"). A port a killed process left has its file until the
/// launcher removes it; live participants' ports have theirs: an id without files
/// is one no survivor holds a stale port of.
int unused_participant_id(int domain_id, const std::string& shm_dir = "/dev/shm", PortRule rule = {});

/// Which timing policies a service applies to the loop topics.
struct TimingPolicy {
  bool deadline = true;
  bool lifespan = true;
};

class Participant {
 public:
  /// Loads the XML profiles (once per process) and creates the participant
  /// named `name` on `o.domain_id`. Throws DdsError.
  Participant(const std::string& name, const TransportOptions& o, std::shared_ptr<spdlog::logger> log);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// A writer of T's topic with T's endpoint profile; `timing` (loop topics)
  /// sets deadline and lifespan per `policy`. Throws DdsError.
  template <class T>
  dds::DataWriter* writer(const TopicTiming* timing = nullptr, TimingPolicy policy = {},
                          dds::DataWriterListener* listener = nullptr);

  /// A reader of T's topic; `profile` overrides the endpoint profile name.
  template <class T>
  dds::DataReader* reader(dds::DataReaderListener* listener, const TopicTiming* timing = nullptr,
                          TimingPolicy policy = {}, const char* profile = nullptr);

  /// Waits (at most `timeout`) until every sample written so far is acknowledged.
  void flush(std::chrono::milliseconds timeout);

  dds::DomainParticipant* get() const { return participant_; }
  const std::string& name() const { return name_; }
  /// The authenticated identity of this participant ("" when open).
  const std::string& identity() const { return identity_; }

 private:
  dds::Topic* topic(const char* topic_name, const char* type_name, dds::TopicDataType* type);
  dds::DataWriter* make_writer(dds::Topic* t, EndpointKind kind, const TopicTiming* timing,
                               TimingPolicy policy, dds::DataWriterListener* listener);
  dds::DataReader* make_reader(dds::Topic* t, EndpointKind kind, const TopicTiming* timing,
                               TimingPolicy policy, dds::DataReaderListener* listener,
                               const char* profile);

  std::string name_;
  std::string identity_;
  std::shared_ptr<spdlog::logger> log_;
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, dds::Topic*> topics_;
};

template <class T>
dds::DataWriter* Participant::writer(const TopicTiming* timing, TimingPolicy policy,
                                     dds::DataWriterListener* listener) {
  using Tr = TopicTraits<T>;
  return make_writer(topic(Tr::name, Tr::type, new typename Tr::PubSubType()), Tr::kind, timing, policy,
                     listener);
}

template <class T>
dds::DataReader* Participant::reader(dds::DataReaderListener* listener, const TopicTiming* timing,
                                     TimingPolicy policy, const char* profile) {
  using Tr = TopicTraits<T>;
  return make_reader(topic(Tr::name, Tr::type, new typename Tr::PubSubType()), Tr::kind, timing, policy,
                     listener, profile);
}

/// Follows how many readers a writer has matched (from the middleware's callback),
/// so that a writer can skip samples nobody reads without asking DDS every step.
class MatchCounter : public dds::DataWriterListener {
 public:
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& st) override {
    matched_.store(st.current_count, std::memory_order_relaxed);
  }
  bool any() const { return matched_.load(std::memory_order_relaxed) > 0; }

 private:
  std::atomic<int> matched_{0};
};

/// Matched readers of a writer / writers of a reader, right now.
int matched_count(dds::DataWriter* w);
int matched_count(dds::DataReader* r);

/// Writes one sample; false (and a warning on `log`) if the middleware refused it.
template <class T>
bool publish(dds::DataWriter* w, T& sample, spdlog::logger& log) {
  if (w->write(&sample)) return true;
  log.warn("write to {} failed", w->get_topic()->get_name());
  return false;
}

}  // namespace ptsurg::services
