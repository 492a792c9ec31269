#include "transport/topics.h"

#include <memory>
#include <mutex>
#include <string>

#include "parasimPubSubTypes.h"
#include "parasimTypeObject.h"
#include "transport/type_support.h"

namespace parasim::transport {
namespace {

template <typename PubSubType>
dds::Topic* Add(Participant& participant, const TopicSpec& spec) {
  return participant.AddTopic(std::string(spec.topic),
                              std::make_unique<ParasimTypeSupport<PubSubType>>());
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
  topics.state_frame = Add<idl::StateFramePubSubType>(participant, kStateFrameTopic);
  topics.sensors = Add<idl::SensorSamplePubSubType>(participant, kSensorsTopic);
  topics.campaign_progress =
      Add<idl::CampaignProgressPubSubType>(participant, kCampaignProgressTopic);
  return topics;
}

}  // namespace parasim::transport
