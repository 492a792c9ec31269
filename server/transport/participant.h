// RAII owner of one Fast DDS DomainParticipant and of every entity created through it.
//
// Entities are created in the order a caller asks for them and deleted in the reverse order
// (readers and writers before their subscriber or publisher, those before the topics, the topics
// before the participant). Every failing Fast DDS call throws DdsError naming the call and its
// arguments. Not thread-safe: one thread sets up and tears down; the entities themselves may be
// used from other threads as Fast DDS allows.
//
// This header only forward-declares Fast DDS classes, so that including it stays cheap.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/security_files.h"
#include "transport/security.h"

namespace eprosima::fastdds::dds {
class ContentFilteredTopic;
class DataReader;
class DataReaderQos;
class DataWriter;
class DataWriterListener;
class DataWriterQos;
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
class TopicDataType;
class TopicDescription;
}  // namespace eprosima::fastdds::dds

namespace parasim::transport {

namespace dds = eprosima::fastdds::dds;

/// The largest DDS domain id: a participant's well-known UDP ports, 7400 + 250 x domain + offsets
/// (the RTPS specification's default port numbers), must stay below 65536.
inline constexpr int kMaxDomainId = 232;

struct ParticipantOptions {
  /// DDS domain id, 0..kMaxDomainId; the constructor refuses any other.
  int domain_id = 0;
  /// Profile in the QoS XML file (qos.h: kParticipantProfile, kLoopbackParticipantProfile).
  std::string profile = "parasim.participant";
  /// XML profiles to load first; empty means DefaultQosFile().
  std::string qos_file;
  /// Participant name announced in discovery; empty keeps the profile's name.
  std::string name;
  /// DDS Security (transport/security.h, docs/security.md): all empty (the default) keeps the
  /// participant exactly as the profile makes it; otherwise the builtin plugins are loaded with
  /// these files and the participant joins only domains whose governance they satisfy.
  SecurityFiles security;
  /// With security on: told of every peer authenticated or refused (Fast DDS' threads).
  SecurityLog security_log;
  /// The receive buffer of this participant's UDP sockets in bytes (the kernel caps it at
  /// net.core.rmem_max); 0: the system's default. A display that subscribes to hundreds of
  /// sessions wants megabytes, or its socket overflows while it is briefly descheduled. Not in
  /// the shared profiles: a large buffer lets a peer that floods queue thousands of datagrams,
  /// and Fast DDS 2.9 then spends seconds on the backlog of GAP messages of a reply writer
  /// (server_resources_test's flood stalled for minutes).
  uint32_t receive_buffer_bytes = 0;
};

/// The name a server's discovery probe announces, followed by the server id (ServerBridge): a
/// probe's authentication is not logged.
inline constexpr char kProbeNamePrefix[] = "parasim-probe ";

class Participant {
 public:
  /// Loads the QoS file and creates the participant. Throws DdsError.
  explicit Participant(const ParticipantOptions& options);
  /// Deletes every entity still owned, in reverse creation order, then the participant.
  ~Participant();

  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// Registers `type` under its own (fully qualified) name, unless a type of that name is
  /// registered already, and creates topic `topic_name`. Type information and type object are
  /// not sent in discovery (auto_fill_... false): Cyclone DDS rejects Fast DDS 2.9's
  /// TYPE_INFORMATION (docs/transport.md). Returns the existing topic if `topic_name` was created
  /// before with the same type; throws if it was created with another type.
  dds::Topic* AddTopic(const std::string& topic_name, std::unique_ptr<dds::TopicDataType> type);

  /// A content-filtered view of `topic` with the DDS-SQL filter `filter_expression` (parameters
  /// %0, %1... from `parameters`; string parameters are written in single quotes). A reader
  /// created on it sends the filter in discovery, and a Fast DDS writer then filters on its side:
  /// samples the reader does not want are not sent to it at all. Deleted after its readers and
  /// before `topic`. Throws DdsError naming the expression if Fast DDS refuses it.
  /// `filter_class` names a custom filter class registered in the participant (e.g.
  /// kClientIdFilterClass or kKeyExprFilterClass, which every Participant registers); empty means
  /// DDS-SQL.
  dds::ContentFilteredTopic* AddContentFilteredTopic(const std::string& name, dds::Topic* topic,
                                                     const std::string& filter_expression,
                                                     const std::vector<std::string>& parameters,
                                                     const std::string& filter_class = {});

  /// A publisher (subscriber) whose partition QoS holds `partitions`. Throws if the list is empty:
  /// that would be DDS' default partition "", which parasim never uses.
  dds::Publisher* CreatePublisher(const std::vector<std::string>& partitions);
  dds::Subscriber* CreateSubscriber(const std::vector<std::string>& partitions);

  /// A writer (reader) with the QoS of XML profile `profile`, optionally adjusted by `adjust`
  /// before creation. Throws if the profile is unknown or the QoS is refused.
  /// A listener given here (publication_matched only) hears every match from the first.
  dds::DataWriter* CreateWriter(dds::Publisher* publisher, dds::Topic* topic,
                                const std::string& profile,
                                const std::function<void(dds::DataWriterQos&)>& adjust = {},
                                dds::DataWriterListener* listener = nullptr);
  dds::DataReader* CreateReader(dds::Subscriber* subscriber, dds::Topic* topic,
                                const std::string& profile,
                                const std::function<void(dds::DataReaderQos&)>& adjust = {});
  /// The same on a content-filtered topic (AddContentFilteredTopic).
  dds::DataReader* CreateReader(dds::Subscriber* subscriber, dds::ContentFilteredTopic* topic,
                                const std::string& profile,
                                const std::function<void(dds::DataReaderQos&)>& adjust = {});

  /// Delete one entity early (a session ends). A publisher or subscriber is deleted with the
  /// writers or readers created in it. Throws DdsError if Fast DDS refuses, or if the entity is not
  /// owned by this participant.
  void DestroyWriter(dds::DataWriter* writer);
  void DestroyReader(dds::DataReader* reader);
  void DestroyPublisher(dds::Publisher* publisher);
  void DestroySubscriber(dds::Subscriber* subscriber);
  /// Fast DDS refuses while a reader of it exists: destroy its readers (their subscriber) first.
  void DestroyContentFilteredTopic(dds::ContentFilteredTopic* topic);

  dds::DomainParticipant* get() const { return participant_; }
  int domain_id() const { return domain_id_; }
  /// The peers DDS Security authenticated; null with security off.
  const PeerRegistry* peers() const { return peers_.get(); }
  /// Turns Fast DDS' intraprocess delivery off for the whole process: its participants then
  /// talk to one another over their transports, as to other processes. The server's discovery
  /// probe needs it: with intraprocess delivery, a probe participant deleted while the server's
  /// discovery writer sent it a GAP in-process crashed the server (a segmentation fault in
  /// StatefulWriter::intraprocess_gap, Fast DDS 2.9, the soak). Call before any participant.
  static void TurnOffIntraprocessDelivery();
  /// This participant's GUID prefix, as its peers see it in discovery.
  GuidPrefix guid_prefix() const;
  /// Waits until this participant's discovery has reported the participant of `prefix` (Fast
  /// DDS' discovery callback, on the thread that processed its announcement; the last 64
  /// discovered are remembered); false after `timeout`. The server's discovery probe
  /// (ServerBridge) uses it to see that its discovery still works.
  bool WaitForDiscoveryOf(const GuidPrefix& prefix, std::chrono::milliseconds timeout) const;

 private:
  enum class Kind { kTopic, kFilteredTopic, kPublisher, kSubscriber, kWriter, kReader };
  struct Entity {
    Kind kind;
    void* ptr;
    void* parent;  // publisher of a writer, subscriber of a reader
  };

  void DeleteEntity(const Entity& entity);
  void Forget(void* ptr, Kind kind, const char* call);
  dds::DataReader* CreateReaderOn(dds::Subscriber* subscriber, dds::TopicDescription* topic,
                                  const std::string& topic_name, const std::string& profile,
                                  const std::function<void(dds::DataReaderQos&)>& adjust);

  class DiscoveryListener;

  int domain_id_ = 0;
  // With security on: filled by the listener, which outlives the participant.
  std::unique_ptr<PeerRegistry> peers_;
  std::unique_ptr<DiscoveryListener> listener_;
  dds::DomainParticipant* participant_ = nullptr;
  std::vector<Entity> entities_;  // creation order
};

}  // namespace parasim::transport
