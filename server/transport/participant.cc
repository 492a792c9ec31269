#include "transport/participant.h"

#include <algorithm>
#include <array>
#include <condition_variable>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "transport/dds_error.h"
#include "transport/key_expr_filter.h"
#include "transport/qos.h"
#include "transport/reply_filter.h"

namespace parasim::transport {
namespace {

using eprosima::fastrtps::types::ReturnCode_t;

}  // namespace

const char* RetcodeName(const ReturnCode_t& rc) {
  switch (rc()) {
    case ReturnCode_t::RETCODE_OK:
      return "OK";
    case ReturnCode_t::RETCODE_ERROR:
      return "ERROR";
    case ReturnCode_t::RETCODE_UNSUPPORTED:
      return "UNSUPPORTED";
    case ReturnCode_t::RETCODE_BAD_PARAMETER:
      return "BAD_PARAMETER";
    case ReturnCode_t::RETCODE_PRECONDITION_NOT_MET:
      return "PRECONDITION_NOT_MET";
    case ReturnCode_t::RETCODE_OUT_OF_RESOURCES:
      return "OUT_OF_RESOURCES";
    case ReturnCode_t::RETCODE_NOT_ENABLED:
      return "NOT_ENABLED";
    case ReturnCode_t::RETCODE_IMMUTABLE_POLICY:
      return "IMMUTABLE_POLICY";
    case ReturnCode_t::RETCODE_INCONSISTENT_POLICY:
      return "INCONSISTENT_POLICY";
    case ReturnCode_t::RETCODE_ALREADY_DELETED:
      return "ALREADY_DELETED";
    case ReturnCode_t::RETCODE_TIMEOUT:
      return "TIMEOUT";
    case ReturnCode_t::RETCODE_NO_DATA:
      return "NO_DATA";
    case ReturnCode_t::RETCODE_ILLEGAL_OPERATION:
      return "ILLEGAL_OPERATION";
    default:
      return "UNKNOWN";
  }
}

namespace {

void Check(const ReturnCode_t& rc, const std::string& call) {
  if (rc != ReturnCode_t::RETCODE_OK) throw DdsError(call + " returned RETCODE_" + RetcodeName(rc));
}

template <typename T>
T* CheckCreated(T* entity, const std::string& call, const char* hint) {
  if (entity == nullptr) throw DdsError(call + " returned null: " + hint);
  return entity;
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) {
    if (!out.empty()) out += ", ";
    out += "'" + s + "'";
  }
  return out;
}

void CheckPartitions(const std::vector<std::string>& partitions, const char* call) {
  if (partitions.empty()) {
    throw DdsError(std::string(call) +
                   ": no partition given; an empty list would mean DDS' default partition \"\"");
  }
}

}  // namespace

// Remembers the participants discovered last (WaitForDiscoveryOf) and, with security on, keeps
// the registry of authenticated peers and reports refusals. Fast DDS 2.9 reports a secure
// participant's discovery before its authentication, and a refused one again at each handshake
// attempt (every second): the refusal is logged once per participant. Only discovery and
// authentication callbacks: the status mask is empty, so that no reader's or writer's status
// ever ends up here instead of in its own condition or listener.
class Participant::DiscoveryListener : public dds::DomainParticipantListener {
 public:
  // `peers` null: security off.
  DiscoveryListener(PeerRegistry* peers, SecurityLog log) : peers_(peers), log_(std::move(log)) {}

  void on_participant_discovery(
      dds::DomainParticipant* /*participant*/,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const GuidPrefix prefix = PrefixOf(info.info.m_guid);
    if (info.status == Status::DISCOVERED_PARTICIPANT) {
      {
        std::lock_guard<std::mutex> lock(discovered_mutex_);
        discovered_[discovered_next_++ % discovered_.size()] = prefix;
      }
      discovered_cv_.notify_all();
      if (peers_ == nullptr) return;
      const std::string* subject = eprosima::fastrtps::rtps::DataHolderHelper::find_property_value(
          info.info.identity_token_, "dds.cert.sn");
      std::lock_guard<std::mutex> lock(mutex_);
      names_[prefix] = info.info.m_participantName.to_string();
      peers_->Discovered(prefix, subject ? *subject : std::string());
    } else if (peers_ != nullptr && (info.status == Status::REMOVED_PARTICIPANT ||
                                     info.status == Status::DROPPED_PARTICIPANT)) {
      std::lock_guard<std::mutex> lock(mutex_);
      names_.erase(prefix);
      refused_.erase(prefix);
      peers_->Removed(prefix);
    }
  }

  bool WaitForDiscoveryOf(const GuidPrefix& prefix, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(discovered_mutex_);
    return discovered_cv_.wait_for(lock, timeout, [&] {
      return std::find(discovered_.begin(), discovered_.end(), prefix) != discovered_.end();
    });
  }

  void onParticipantAuthentication(
      dds::DomainParticipant* /*participant*/,
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    if (peers_ == nullptr) return;
    const GuidPrefix prefix = PrefixOf(info.guid);
    std::string name;
    bool probe = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (const auto it = names_.find(prefix); it != names_.end()) {
        name = " ('" + it->second + "')";
        probe = it->second.rfind(kProbeNamePrefix, 0) == 0;
      }
      if (info.status ==
          eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
        peers_->Authorized(prefix);
      } else if (!refused_.insert(prefix).second) {
        return;  // said already
      }
    }
    if (info.status ==
        eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
      if (probe) return;  // the server's own discovery probe, every few seconds
      const PeerIdentity peer = peers_->Find(prefix);
      Log(false, "participant " + FormatGuidPrefix(prefix) + name + " authenticated: " +
                     (peer.verified ? "'" + peer.subject + "', role '" + peer.role + "'"
                                    : "its announced subject '" + peer.subject +
                                          "' does not match its GUID, so it has no role"));
      return;
    }
    Log(true, "participant " + FormatGuidPrefix(prefix) + name +
                  " refused: it has no identity of this domain's identity CA (security off, "
                  "another CA, an expired or revoked certificate) or no permissions signed by "
                  "its permissions CA; Fast DDS' log says which. It sees nothing of this server");
  }

 private:
  static GuidPrefix PrefixOf(const eprosima::fastrtps::rtps::GUID_t& guid) {
    GuidPrefix prefix;
    std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), prefix.begin());
    return prefix;
  }
  void Log(bool warning, const std::string& message) {
    if (log_) log_(warning, "DDS Security: " + message);
  }
  PeerRegistry* peers_;
  SecurityLog log_;
  std::mutex mutex_;
  std::map<GuidPrefix, std::string> names_;  // participant names, for messages
  std::set<GuidPrefix> refused_;             // refusals logged
  std::mutex discovered_mutex_;
  std::condition_variable discovered_cv_;
  std::array<GuidPrefix, 64> discovered_{};  // the last discovered, a ring
  std::size_t discovered_next_ = 0;
};

namespace {

// The builtin transports' listening sockets and every UDPv4 user transport of the profile. The
// profile's descriptors are shared with every participant made from it: each is copied before
// it is changed.
void SetReceiveBuffer(uint32_t bytes, dds::DomainParticipantQos* qos) {
  qos->transport().listen_socket_buffer_size = bytes;
  for (auto& descriptor : qos->transport().user_transports) {
    const auto* udp =
        dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(descriptor.get());
    if (udp == nullptr) continue;
    auto copy = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(*udp);
    copy->receiveBufferSize = bytes;
    descriptor = std::move(copy);
  }
}

}  // namespace

Participant::Participant(const ParticipantOptions& options) : domain_id_(options.domain_id) {
  // Refused before Fast DDS sees it: it would log a port overflow for a large id and accept a
  // negative one, whose participant then never meets anyone.
  if (options.domain_id < 0 || options.domain_id > kMaxDomainId) {
    throw std::invalid_argument("domain id " + std::to_string(options.domain_id) +
                                ": allowed 0 to " + std::to_string(kMaxDomainId));
  }
  LoadQosProfiles(options.qos_file.empty() ? DefaultQosFile() : options.qos_file);

  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos;
  Check(factory->get_participant_qos_from_profile(options.profile, qos),
        "DomainParticipantFactory::get_participant_qos_from_profile('" + options.profile +
            "') (is the profile in the QoS file?)");
  if (!options.name.empty()) qos.name(options.name);
  if (options.receive_buffer_bytes > 0) SetReceiveBuffer(options.receive_buffer_bytes, &qos);
  const bool secure = options.security.enabled();
  if (secure) {
    AddSecurityProperties(options.security, qos);
    peers_ = std::make_unique<PeerRegistry>();
  }
  listener_ = std::make_unique<DiscoveryListener>(peers_.get(), options.security_log);
  const std::string call = "DomainParticipantFactory::create_participant(domain " +
                           std::to_string(options.domain_id) + ", profile '" + options.profile +
                           "'" + (secure ? ", DDS Security" : "") + ")";
  participant_ = CheckCreated(
      factory->create_participant(options.domain_id, qos, listener_.get(), dds::StatusMask::none()),
      call,
      secure ? "DDS Security refused this participant's own files: a certificate not signed by "
               "identity_ca, expired or revoked, a private key of another certificate, or a "
               "governance or permissions document not signed by permissions_ca (or one that "
               "does not allow this domain); Fast DDS' log says which"
             : "Fast DDS' log says which transport failed");
  // Every parasim participant knows the reply filter and the key-expression filter, so that its
  // writers filter replies and per-session streams on their side (transport/reply_filter.h,
  // transport/key_expr_filter.h).
  Check(
      participant_->register_content_filter_factory(kClientIdFilterClass, &ClientIdFilterFactory()),
      std::string("DomainParticipant::register_content_filter_factory('") + kClientIdFilterClass +
          "')");
  Check(participant_->register_content_filter_factory(kKeyExprFilterClass, &KeyExprFilterFactory()),
        std::string("DomainParticipant::register_content_filter_factory('") + kKeyExprFilterClass +
            "')");
}

void Participant::TurnOffIntraprocessDelivery() {
  eprosima::fastrtps::LibrarySettingsAttributes settings =
      eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings();
  settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);
}

GuidPrefix Participant::guid_prefix() const {
  const eprosima::fastrtps::rtps::GuidPrefix_t& own = participant_->guid().guidPrefix;
  GuidPrefix prefix;
  std::copy(std::begin(own.value), std::end(own.value), prefix.begin());
  return prefix;
}

bool Participant::WaitForDiscoveryOf(const GuidPrefix& prefix,
                                     std::chrono::milliseconds timeout) const {
  return listener_->WaitForDiscoveryOf(prefix, timeout);
}

Participant::~Participant() {
  while (!entities_.empty()) {
    const Entity entity = entities_.back();
    entities_.pop_back();
    try {
      DeleteEntity(entity);
    } catch (const DdsError& e) {
      // A destructor cannot throw; delete_contained_entities below still cleans up.
      std::fprintf(stderr, "parasim transport teardown: %s\n", e.what());
    }
  }
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  participant_->unregister_content_filter_factory(kClientIdFilterClass);
  participant_->unregister_content_filter_factory(kKeyExprFilterClass);
  const ReturnCode_t rc =
      dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  if (rc != ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "parasim transport teardown: delete_participant returned RETCODE_%s\n",
                 RetcodeName(rc));
  }
}

dds::Topic* Participant::AddTopic(const std::string& topic_name,
                                  std::unique_ptr<dds::TopicDataType> type) {
  if (type == nullptr) throw DdsError("AddTopic('" + topic_name + "'): type is null");
  dds::TypeSupport support(type.release());
  // Interop with Cyclone DDS: no TYPE_INFORMATION / TYPE_OBJECT in discovery. Must be set before
  // register_type.
  support->auto_fill_type_information(false);
  support->auto_fill_type_object(false);
  const std::string type_name = support.get_type_name();

  if (participant_->find_type(type_name).empty()) {
    Check(support.register_type(participant_),
          "DomainParticipant::register_type('" + type_name + "')");
  }
  for (const Entity& entity : entities_) {
    if (entity.kind != Kind::kTopic) continue;
    auto* topic = static_cast<dds::Topic*>(entity.ptr);
    if (topic->get_name() != topic_name) continue;
    if (topic->get_type_name() != type_name) {
      throw DdsError("AddTopic('" + topic_name + "', '" + type_name +
                     "'): the topic exists with type '" + topic->get_type_name() + "'");
    }
    return topic;
  }
  dds::Topic* topic =
      CheckCreated(participant_->create_topic(topic_name, type_name, dds::TOPIC_QOS_DEFAULT),
                   "DomainParticipant::create_topic('" + topic_name + "', '" + type_name + "')",
                   "the topic name may be in use with another type");
  entities_.push_back({Kind::kTopic, topic, nullptr});
  return topic;
}

dds::ContentFilteredTopic* Participant::AddContentFilteredTopic(
    const std::string& name, dds::Topic* topic, const std::string& filter_expression,
    const std::vector<std::string>& parameters, const std::string& filter_class) {
  if (topic == nullptr) throw DdsError("AddContentFilteredTopic('" + name + "'): topic is null");
  dds::ContentFilteredTopic* filtered = CheckCreated(
      filter_class.empty()
          ? participant_->create_contentfilteredtopic(name, topic, filter_expression, parameters)
          : participant_->create_contentfilteredtopic(name, topic, filter_expression, parameters,
                                                      filter_class.c_str()),
      "DomainParticipant::create_contentfilteredtopic('" + name + "', topic '" + topic->get_name() +
          "', filter \"" + filter_expression + "\", parameters " + Join(parameters) +
          (filter_class.empty() ? std::string() : ", class " + filter_class) + ")",
      "the name may be in use, or the filter does not parse (string parameters need single "
      "quotes); Fast DDS' log says which");
  entities_.push_back({Kind::kFilteredTopic, filtered, nullptr});
  return filtered;
}

dds::Publisher* Participant::CreatePublisher(const std::vector<std::string>& partitions) {
  CheckPartitions(partitions, "CreatePublisher");
  dds::PublisherQos qos = participant_->get_default_publisher_qos();
  for (const std::string& p : partitions) qos.partition().push_back(p.c_str());
  dds::Publisher* publisher =
      CheckCreated(participant_->create_publisher(qos),
                   "DomainParticipant::create_publisher(partitions " + Join(partitions) + ")",
                   "Fast DDS' log says why");
  entities_.push_back({Kind::kPublisher, publisher, nullptr});
  return publisher;
}

dds::Subscriber* Participant::CreateSubscriber(const std::vector<std::string>& partitions) {
  CheckPartitions(partitions, "CreateSubscriber");
  dds::SubscriberQos qos = participant_->get_default_subscriber_qos();
  for (const std::string& p : partitions) qos.partition().push_back(p.c_str());
  dds::Subscriber* subscriber =
      CheckCreated(participant_->create_subscriber(qos),
                   "DomainParticipant::create_subscriber(partitions " + Join(partitions) + ")",
                   "Fast DDS' log says why");
  entities_.push_back({Kind::kSubscriber, subscriber, nullptr});
  return subscriber;
}

dds::DataWriter* Participant::CreateWriter(dds::Publisher* publisher, dds::Topic* topic,
                                           const std::string& profile,
                                           const std::function<void(dds::DataWriterQos&)>& adjust,
                                           dds::DataWriterListener* listener) {
  if (publisher == nullptr || topic == nullptr)
    throw DdsError("CreateWriter: null publisher or topic");
  dds::DataWriterQos qos;
  Check(publisher->get_datawriter_qos_from_profile(profile, qos),
        "Publisher::get_datawriter_qos_from_profile('" + profile +
            "') (is the profile in the QoS file?)");
  if (adjust) adjust(qos);
  dds::DataWriter* writer = CheckCreated(
      publisher->create_datawriter(
          topic, qos, listener,
          listener != nullptr ? dds::StatusMask::publication_matched() : dds::StatusMask::all()),
      "Publisher::create_datawriter(topic '" + topic->get_name() + "', profile '" + profile + "')",
      "the QoS is inconsistent (e.g. resource limits below the history depth) or, with DDS "
      "Security on, the permissions do not grant the topic; Fast DDS' log says which");
  entities_.push_back({Kind::kWriter, writer, publisher});
  return writer;
}

dds::DataReader* Participant::CreateReader(dds::Subscriber* subscriber, dds::Topic* topic,
                                           const std::string& profile,
                                           const std::function<void(dds::DataReaderQos&)>& adjust) {
  if (subscriber == nullptr || topic == nullptr)
    throw DdsError("CreateReader: null subscriber or topic");
  return CreateReaderOn(subscriber, topic, topic->get_name(), profile, adjust);
}

dds::DataReader* Participant::CreateReader(dds::Subscriber* subscriber,
                                           dds::ContentFilteredTopic* topic,
                                           const std::string& profile,
                                           const std::function<void(dds::DataReaderQos&)>& adjust) {
  if (subscriber == nullptr || topic == nullptr)
    throw DdsError("CreateReader: null subscriber or content-filtered topic");
  return CreateReaderOn(subscriber, topic, topic->get_name(), profile, adjust);
}

dds::DataReader* Participant::CreateReaderOn(
    dds::Subscriber* subscriber, dds::TopicDescription* topic, const std::string& topic_name,
    const std::string& profile, const std::function<void(dds::DataReaderQos&)>& adjust) {
  dds::DataReaderQos qos;
  Check(subscriber->get_datareader_qos_from_profile(profile, qos),
        "Subscriber::get_datareader_qos_from_profile('" + profile +
            "') (is the profile in the QoS file?)");
  if (adjust) adjust(qos);
  dds::DataReader* reader = CheckCreated(
      subscriber->create_datareader(topic, qos),
      "Subscriber::create_datareader(topic '" + topic_name + "', profile '" + profile + "')",
      "the QoS is inconsistent (e.g. resource limits below the history depth) or, with DDS "
      "Security on, the permissions do not grant the topic; Fast DDS' log says which");
  entities_.push_back({Kind::kReader, reader, subscriber});
  return reader;
}

void Participant::DeleteEntity(const Entity& entity) {
  switch (entity.kind) {
    case Kind::kWriter:
      Check(static_cast<dds::Publisher*>(entity.parent)
                ->delete_datawriter(static_cast<dds::DataWriter*>(entity.ptr)),
            "Publisher::delete_datawriter");
      return;
    case Kind::kReader:
      Check(static_cast<dds::Subscriber*>(entity.parent)
                ->delete_datareader(static_cast<dds::DataReader*>(entity.ptr)),
            "Subscriber::delete_datareader");
      return;
    case Kind::kPublisher:
      Check(participant_->delete_publisher(static_cast<dds::Publisher*>(entity.ptr)),
            "DomainParticipant::delete_publisher");
      return;
    case Kind::kSubscriber:
      Check(participant_->delete_subscriber(static_cast<dds::Subscriber*>(entity.ptr)),
            "DomainParticipant::delete_subscriber");
      return;
    case Kind::kTopic:
      Check(participant_->delete_topic(static_cast<dds::Topic*>(entity.ptr)),
            "DomainParticipant::delete_topic");
      return;
    case Kind::kFilteredTopic:
      Check(participant_->delete_contentfilteredtopic(
                static_cast<dds::ContentFilteredTopic*>(entity.ptr)),
            "DomainParticipant::delete_contentfilteredtopic");
      return;
  }
}

void Participant::Forget(void* ptr, Kind kind, const char* call) {
  const auto it = std::find_if(entities_.begin(), entities_.end(),
                               [&](const Entity& e) { return e.ptr == ptr && e.kind == kind; });
  if (it == entities_.end()) {
    throw DdsError(std::string(call) + ": the entity was not created by this Participant");
  }
  const Entity entity = *it;
  // Children first, newest first: writers of a publisher, readers of a subscriber.
  for (auto child = entities_.end(); child != entities_.begin();) {
    --child;
    if (child->parent == ptr) {
      const Entity c = *child;
      child = entities_.erase(child);
      DeleteEntity(c);
    }
  }
  entities_.erase(std::find_if(entities_.begin(), entities_.end(),
                               [&](const Entity& e) { return e.ptr == ptr && e.kind == kind; }));
  DeleteEntity(entity);
}

void Participant::DestroyWriter(dds::DataWriter* writer) {
  Forget(writer, Kind::kWriter, "DestroyWriter");
}

void Participant::DestroyReader(dds::DataReader* reader) {
  Forget(reader, Kind::kReader, "DestroyReader");
}

void Participant::DestroyPublisher(dds::Publisher* publisher) {
  Forget(publisher, Kind::kPublisher, "DestroyPublisher");
}

void Participant::DestroySubscriber(dds::Subscriber* subscriber) {
  Forget(subscriber, Kind::kSubscriber, "DestroySubscriber");
}

void Participant::DestroyContentFilteredTopic(dds::ContentFilteredTopic* topic) {
  Forget(topic, Kind::kFilteredTopic, "DestroyContentFilteredTopic");
}

}  // namespace parasim::transport
