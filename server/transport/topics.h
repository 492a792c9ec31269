// The parasim topics: names, IDL types and the stream level of the key expressions they carry.
//
//   key expression                          topic                  type                  role
//   parasim/<server>/<session>/state        parasim_state          parasim::idl::State kState
//   parasim/<server>/<session>/events       parasim_events         parasim::idl::Event kEvents
//   parasim/<server>/<session>/info         parasim_session_info   parasim::idl::SessionInfo  kInfo
//   parasim/<server>/server                 parasim_server_info    parasim::idl::ServerInfo   kInfo
//   parasim/<server>/health                 parasim_server_health  parasim::idl::ServerHealth kInfo
//   parasim/<server>/command                parasim_command        parasim::idl::Command kCommand
//   parasim/<server>/reply                  parasim_reply          parasim::idl::Reply kReply
//   (parasim/<server>/*/state, in batches)  parasim_state_frame    parasim::idl::StateFrame
//   kStateFrame parasim/<server>/<session>/progress     parasim_campaign_progress
//   parasim::idl::CampaignProgress kInfo
//
// The partition of a sample is its key's first two levels, the server's parasim/<server>
// (WriterPartition in key_expr.h); the instance is (server_id, session_id) for the per-session
// streams, server_id for ServerInfo (commands and replies have no key: they are messages). Topic
// names use only [a-z_] so that every DDS vendor accepts them.
#pragma once

#include <string_view>

#include "common/key_expr.h"
#include "transport/participant.h"
#include "transport/qos.h"

namespace parasim::transport {

struct TopicSpec {
  std::string_view stream;     // last level of the key expression
  std::string_view topic;      // DDS topic name
  std::string_view type_name;  // registered (fully qualified IDL) type name
  Role role;
  bool per_session;  // parasim/<server>/<session>/<stream> rather than parasim/<server>/<stream>
};

inline constexpr TopicSpec kStateTopic{kStateStream, "parasim_state", "parasim::idl::State",
                                       Role::kState, true};
inline constexpr TopicSpec kEventsTopic{kEventsStream, "parasim_events", "parasim::idl::Event",
                                        Role::kEvents, true};
inline constexpr TopicSpec kSessionInfoTopic{kInfoStream, "parasim_session_info",
                                             "parasim::idl::SessionInfo", Role::kInfo, true};
inline constexpr TopicSpec kServerInfoTopic{kServerInfoStream, "parasim_server_info",
                                            "parasim::idl::ServerInfo", Role::kInfo, false};
inline constexpr TopicSpec kCommandTopic{kCommandStream, "parasim_command", "parasim::idl::Command",
                                         Role::kCommand, false};
inline constexpr TopicSpec kReplyTopic{kReplyStream, "parasim_reply", "parasim::idl::Reply",
                                       Role::kReply, false};

// The server's health: not among kAllTopics, which are the topics a client library
// subscription may need.
inline constexpr TopicSpec kHealthTopic{kHealthStream, "parasim_server_health",
                                        "parasim::idl::ServerHealth", Role::kInfo, false};

// The state stream of a server's sessions in batches (idl::StateFrame): a transport of
// parasim/<server>/*/state for subscribers that ask for it (SubscribeOptions::state_frames), not a
// key expression of its own, so not among kAllTopics either.
inline constexpr TopicSpec kStateFrameTopic{kStateStream, "parasim_state_frame",
                                            "parasim::idl::StateFrame", Role::kStateFrame, false};
// Sensors (docs/hil.md): parasim/<server>/<session>/sensors/<sensor>, one level more than the
// other per-session streams; not among kAllTopics (the client library reads it with a reader of
// its own, SensorReader) nor filtered by key expression on the writer's side.
inline constexpr TopicSpec kSensorsTopic{"sensors", "parasim_sensors", "parasim::idl::SensorSample",
                                         Role::kSensors, true};

// A campaign session's progress (docs/campaign.md, "In the server"): parasim/<server>/<session>/
// progress; not among kAllTopics (the client library reads it with a reader of its own,
// CampaignProgressReader).
inline constexpr TopicSpec kCampaignProgressTopic{
    "progress", "parasim_campaign_progress", "parasim::idl::CampaignProgress", Role::kInfo, true};

inline constexpr TopicSpec kAllTopics[] = {kStateTopic,      kEventsTopic,  kSessionInfoTopic,
                                           kServerInfoTopic, kCommandTopic, kReplyTopic};

/// True if some key of `pattern` lies on `spec`'s topic, i.e. if a reader of `pattern` needs this
/// topic: `pattern` intersects parasim/*/*/<stream> (per-session streams) or
/// parasim/*/<stream> (server-level streams).
bool TopicMayMatch(const KeyExpr& pattern, const TopicSpec& spec);

/// The topics of one participant.
struct ParasimTopics {
  dds::Topic* state = nullptr;
  dds::Topic* events = nullptr;
  dds::Topic* session_info = nullptr;
  dds::Topic* server_info = nullptr;
  dds::Topic* health = nullptr;
  dds::Topic* command = nullptr;
  dds::Topic* reply = nullptr;
  dds::Topic* state_frame = nullptr;
  dds::Topic* sensors = nullptr;
  dds::Topic* campaign_progress = nullptr;
};

/// Registers the IDL types and creates all eight topics (the six of kAllTopics, health and state
/// frames). Also registers the generated type objects
/// once per process, which content-filtered topics need (they stay out of discovery, see
/// Participant::AddTopic).
ParasimTopics AddParasimTopics(Participant& participant);

}  // namespace parasim::transport
