#include "transport/topics.h"

#include <memory>
#include <mutex>
#include <string>

#include "parasimPubSubTypes.h"
#include "parasimTypeObject.h"

namespace parasim::transport {
namespace {

// The generated getKey serializes the key into a buffer of the type object and hashes it with an
// MD5 object of the type object: one of each per registered type, shared by every writer and
// reader of that type in the participant. Fast DDS calls getKey under the one writer's (or
// reader's) lock, so two sessions' workers writing their State at once would mix their keys and
// write to the wrong instance. The lock makes each getKey whole.
template <typename PubSubType>
class KeyLockedType : public PubSubType {
 public:
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override {
    std::lock_guard<std::mutex> lock(key_mutex_);  // guards the base's key buffer and MD5
    return PubSubType::getKey(data, handle, force_md5);
  }

 private:
  std::mutex key_mutex_;
};

template <typename PubSubType>
dds::Topic* Add(Participant& participant, const TopicSpec& spec) {
  return participant.AddTopic(std::string(spec.topic),
                              std::make_unique<KeyLockedType<PubSubType>>());
}

}  // namespace

bool TopicMayMatch(const KeyExpr& pattern, const TopicSpec& spec) {
  std::string shape(kKeyRoot);
  shape += spec.per_session ? "/*/*/" : "/*/";
  shape += spec.stream;
  return Intersects(pattern, KeyExpr(shape));
}

ParasimTopics AddParasimTopics(Participant& participant) {
  static std::once_flag type_objects;
  std::call_once(type_objects, [] { registerparasimTypes(); });

  namespace idl = parasim::idl;
  ParasimTopics topics;
  topics.state = Add<idl::StatePubSubType>(participant, kStateTopic);
  topics.events = Add<idl::EventPubSubType>(participant, kEventsTopic);
  topics.session_info = Add<idl::SessionInfoPubSubType>(participant, kSessionInfoTopic);
  topics.server_info = Add<idl::ServerInfoPubSubType>(participant, kServerInfoTopic);
  topics.health = Add<idl::ServerHealthPubSubType>(participant, kHealthTopic);
  topics.command = Add<idl::CommandPubSubType>(participant, kCommandTopic);
  topics.reply = Add<idl::ReplyPubSubType>(participant, kReplyTopic);
  return topics;
}

}  // namespace parasim::transport
