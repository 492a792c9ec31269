// The topic table agrees with the generated type support, and the types round-trip through CDR
// (unbounded strings and sequences included).
#include "transport/topics.h"

#include <string>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include "parasimPubSubTypes.h"

namespace parasim::transport {
namespace {

namespace idl = parasim::idl;

template <typename PubSubType, typename T>
T RoundTrip(const T& in) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      type.getSerializedSizeProvider(const_cast<T*>(&in))());
  EXPECT_TRUE(type.serialize(const_cast<T*>(&in), &payload));
  T out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

TEST(TopicsTest, TypeNamesAreTheFullyQualifiedIdlNames) {
  EXPECT_EQ(idl::StatePubSubType().getName(), kStateTopic.type_name);
  EXPECT_EQ(idl::EventPubSubType().getName(), kEventsTopic.type_name);
  EXPECT_EQ(idl::SessionInfoPubSubType().getName(), kSessionInfoTopic.type_name);
  EXPECT_EQ(idl::ServerInfoPubSubType().getName(), kServerInfoTopic.type_name);
  EXPECT_EQ(idl::CommandPubSubType().getName(), kCommandTopic.type_name);
  EXPECT_EQ(idl::ReplyPubSubType().getName(), kReplyTopic.type_name);
}

TEST(TopicsTest, StreamsAreTheKeyExpressionStreams) {
  EXPECT_EQ(kStateTopic.stream, kStateStream);
  EXPECT_EQ(kEventsTopic.stream, kEventsStream);
  EXPECT_EQ(kSessionInfoTopic.stream, kInfoStream);
  EXPECT_EQ(kServerInfoTopic.stream, kServerInfoStream);
  EXPECT_EQ(kCommandTopic.stream, kCommandStream);
  EXPECT_EQ(kReplyTopic.stream, kReplyStream);
  for (const TopicSpec& spec : kAllTopics) {
    for (char c : spec.topic) EXPECT_TRUE((c >= 'a' && c <= 'z') || c == '_') << spec.topic;
    EXPECT_TRUE(ValidateChunk(spec.stream, "stream").ok()) << spec.stream;
  }
}

TEST(TopicsTest, TopicMayMatchPicksTheTopicsAPatternNeeds) {
  auto topics_for = [](const char* pattern) {
    std::string out;
    for (const TopicSpec& spec : kAllTopics) {
      if (TopicMayMatch(KeyExpr(pattern), spec)) out += std::string(spec.stream) + " ";
    }
    return out;
  };
  EXPECT_EQ(topics_for("parasim/srv1/*/state"), "state ");
  EXPECT_EQ(topics_for("parasim/srv1/s1/*"), "state events info ");
  EXPECT_EQ(topics_for("parasim/srv1/*"), "server command reply ");
  EXPECT_EQ(topics_for("parasim/**"), "state events info server command reply ");
  EXPECT_EQ(topics_for("parasim/**/info"), "info ");
  EXPECT_EQ(topics_for("parasim/*/state"), "");  // 3 levels: no session stream is that short
  EXPECT_EQ(topics_for("other/**"), "");
}

TEST(TopicsTest, KeyedTypesHaveKeys) {
  EXPECT_TRUE(idl::State::isKeyDefined());
  EXPECT_TRUE(idl::Event::isKeyDefined());
  EXPECT_TRUE(idl::SessionInfo::isKeyDefined());
  EXPECT_TRUE(idl::ServerInfo::isKeyDefined());
  EXPECT_TRUE(idl::ServerHealth::isKeyDefined());
  // Commands and replies are messages, not states: no key, so that no reader or writer keeps an
  // instance per request (idl/parasim.idl).
  EXPECT_FALSE(idl::Command::isKeyDefined());
  EXPECT_FALSE(idl::Reply::isKeyDefined());
}

TEST(TopicsTest, InstanceKeyIsServerAndSession) {
  idl::StatePubSubType type;
  auto handle_of = [&](const std::string& server, const std::string& session, unsigned seq) {
    idl::State s;
    s.server_id(server);
    s.session_id(session);
    s.seq(seq);
    eprosima::fastrtps::rtps::InstanceHandle_t handle;
    EXPECT_TRUE(type.getKey(&s, &handle, false));
    return handle;
  };
  EXPECT_EQ(handle_of("srv1", "s1", 1), handle_of("srv1", "s1", 2));  // seq is not in the key
  EXPECT_NE(handle_of("srv1", "s1", 1), handle_of("srv2", "s1", 1));  // same session id, 2 servers
  EXPECT_NE(handle_of("srv1", "s1", 1), handle_of("srv1", "s2", 1));
}

TEST(TopicsTest, CommandWithLargeMissionRoundTrips) {
  idl::Command c;
  c.request_id("req-1");
  c.client_id("ctl.42");
  c.server_id("srv1");
  c.kind(idl::CREATE);
  c.mission_name("ard");
  std::string yaml;
  while (yaml.size() < 300000) yaml += "parachutes:\n  - name: drogue\n    cd0: 0.55\n";
  c.mission_yaml(yaml);
  c.clock_mode(idl::LOCKSTEP);
  c.time_scale(2.5);
  c.until_kind(idl::UNTIL_EVENT);
  c.until_event("main_line_stretch");
  c.set_key("wind.speed_m_s");
  c.set_value("7.5");
  c.bridle_count(3);
  const idl::Command out = RoundTrip<idl::CommandPubSubType>(c);
  EXPECT_EQ(out.mission_yaml(), yaml);
  EXPECT_EQ(out.kind(), idl::CREATE);
  EXPECT_EQ(out.clock_mode(), idl::LOCKSTEP);
  EXPECT_EQ(out.until_event().to_string(), "main_line_stretch");
  EXPECT_EQ(out.bridle_count(), 3);
  EXPECT_TRUE(out == c);
}

TEST(TopicsTest, ReplyWithStateAndManySessionsRoundTrips) {
  idl::Reply r;
  r.request_id("req-2");
  r.code(idl::FAILED_PRECONDITION);
  r.message(std::string(5000, 'm'));
  idl::State s;
  s.server_id("srv1");
  s.session_id("s1");
  s.seq(7);
  s.altitude_m(1000.5);
  s.parachutes().resize(8);
  r.result_state().push_back(s);
  for (int i = 0; i < 250; ++i) {
    idl::SessionInfo info;
    info.session_id("s" + std::to_string(i));
    info.status(idl::RUNNING);
    info.key_expr_prefix("parasim/srv1/s" + std::to_string(i));
    r.sessions().push_back(info);
  }
  const idl::Reply out = RoundTrip<idl::ReplyPubSubType>(r);
  EXPECT_TRUE(out == r);
  ASSERT_EQ(out.sessions().size(), 250u);
  EXPECT_EQ(out.sessions()[249].key_expr_prefix().to_string(), "parasim/srv1/s249");
  EXPECT_EQ(static_cast<int>(idl::DEADLINE_EXCEEDED), 8);  // same order as parasim::StatusCode
}

}  // namespace
}  // namespace parasim::transport
