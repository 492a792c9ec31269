// The key-expression filter reads server_id and session_id straight from the CDR encoding of the
// per-session types: checked against Fast CDR's own serialisation of real State, Event and
// SessionInfo samples, against Matches on the rebuilt key, and against payloads cut short.
#include "transport/key_expr_filter.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <fastdds/dds/core/StackAllocatedSequence.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include "parasimPubSubTypes.h"

namespace parasim::transport {
namespace {

namespace idl = parasim::idl;
namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using eprosima::fastrtps::types::ReturnCode_t;

template <typename PubSubType, typename Sample>
std::vector<std::uint8_t> Serialize(Sample sample) {
  PubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

std::vector<std::uint8_t> StateBytes(const std::string& server, const std::string& session) {
  idl::State s;
  s.server_id(server);
  s.session_id(session);
  s.seq(7);
  s.altitude_m(1234.5);
  return Serialize<idl::StatePubSubType>(s);
}

TEST(KeyExprFilterTest, MatchesTheKeyOfRealSamplesOfEveryPerSessionType) {
  const std::vector<std::string> patterns = {"parasim/srv1/*/state", "parasim/srv1/s1/state",
                                             "parasim/*/s1/*",       "parasim/**",
                                             "**/s12/events",        "parasim/srv2/**/info",
                                             "parasim/srv1/s1"};
  // Ids of lengths 1..6 put session_id at every alignment.
  const std::vector<std::pair<std::string, std::string>> ids = {
      {"srv1", "s1"}, {"srv1", "s12"}, {"srv2", "s1"}, {"s", "s123"}, {"srv1x", "s"}};
  int accepted = 0;
  for (const auto& [server, session] : ids) {
    idl::Event e;
    e.server_id(server);
    e.session_id(session);
    e.name("drogue_snatch");
    idl::SessionInfo i;
    i.server_id(server);
    i.session_id(session);
    i.mission_name("ard");
    const std::vector<std::pair<std::string_view, std::vector<std::uint8_t>>> samples = {
        {kStateStream, StateBytes(server, session)},
        {kEventsStream, Serialize<idl::EventPubSubType>(e)},
        {kInfoStream, Serialize<idl::SessionInfoPubSubType>(i)}};
    for (const std::string& text : patterns) {
      const KeyExpr pattern(text);
      for (const auto& [stream, bytes] : samples) {
        const bool expected = Matches(pattern, SessionKey(server, session, stream).value());
        EXPECT_EQ(SampleKeyMatches(bytes.data(), bytes.size(), pattern, stream), expected)
            << text << " vs " << server << "/" << session << "/" << stream;
        accepted += expected ? 1 : 0;
      }
    }
  }
  EXPECT_GT(accepted, 10);
}

TEST(KeyExprFilterTest, RefusesPayloadsCutShortAndIdsThatAreNoIdentifiers) {
  const KeyExpr all("parasim/**");
  const auto bytes = StateBytes("srv1", "s1");
  ASSERT_TRUE(SampleKeyMatches(bytes.data(), bytes.size(), all, kStateStream));
  // header, "srv1\0" + pad (4 + 8), "s1\0" (4 + 3)
  const std::size_t ids_end = 4 + 4 + 5 + 3 + 4 + 3;
  for (std::size_t cut = 0; cut < ids_end; ++cut) {
    const std::vector<std::uint8_t> shorter(bytes.begin(), bytes.begin() + cut);
    EXPECT_FALSE(SampleKeyMatches(shorter.data(), shorter.size(), all, kStateStream))
        << "cut " << cut;
  }
  const std::vector<std::uint8_t> exact(bytes.begin(), bytes.begin() + ids_end);
  EXPECT_TRUE(SampleKeyMatches(exact.data(), exact.size(), all, kStateStream));
  // An id that is no key level has no key: "**" does not match it.
  const auto dots = StateBytes("srv1", "..");
  EXPECT_FALSE(SampleKeyMatches(dots.data(), dots.size(), all, kStateStream));
  const auto empty = StateBytes("", "s1");
  EXPECT_FALSE(SampleKeyMatches(empty.data(), empty.size(), all, kStateStream));
}

TEST(KeyExprFilterTest, FactoryTakesItsExpressionAPatternAndAPerSessionTypeOnly) {
  dds::IContentFilterFactory& factory = KeyExprFilterFactory();
  idl::StatePubSubType type;
  dds::StackAllocatedSequence<const char*, 1> parameters;
  parameters.length(1);
  parameters[0] = "'parasim/srv1/s1/state'";

  dds::IContentFilter* filter = nullptr;
  ASSERT_EQ(factory.create_content_filter(kKeyExprFilterClass, type.getName(), &type,
                                          kKeyExprFilterExpression, parameters, filter),
            ReturnCode_t::RETCODE_OK);
  ASSERT_NE(filter, nullptr);
  const auto mine = StateBytes("srv1", "s1");
  const auto other = StateBytes("srv1", "s2");
  SerializedPayload_t payload(static_cast<std::uint32_t>(std::max(mine.size(), other.size())));
  auto evaluate = [&](const std::vector<std::uint8_t>& bytes) {
    std::copy(bytes.begin(), bytes.end(), payload.data);
    payload.length = static_cast<std::uint32_t>(bytes.size());
    return filter->evaluate(payload, dds::IContentFilter::FilterSampleInfo{},
                            eprosima::fastrtps::rtps::GUID_t{});
  };
  EXPECT_TRUE(evaluate(mine));
  EXPECT_FALSE(evaluate(other));
  // A dispose or an unregistration has no sample to read: it passes, whatever its instance.
  EXPECT_TRUE(evaluate({}));
  // A new parameter (expression null) retargets the same filter.
  parameters[0] = "parasim/srv1/s2/*";
  ASSERT_EQ(factory.create_content_filter(kKeyExprFilterClass, type.getName(), &type, nullptr,
                                          parameters, filter),
            ReturnCode_t::RETCODE_OK);
  EXPECT_FALSE(evaluate(mine));
  EXPECT_TRUE(evaluate(other));
  EXPECT_EQ(factory.delete_content_filter(kKeyExprFilterClass, filter), ReturnCode_t::RETCODE_OK);

  // Another expression, a bad key expression, a type that is not per session, no parameter.
  dds::IContentFilter* none = nullptr;
  EXPECT_NE(factory.create_content_filter(kKeyExprFilterClass, type.getName(), &type,
                                          "session_id = %0", parameters, none),
            ReturnCode_t::RETCODE_OK);
  parameters[0] = "'parasim//s1'";
  EXPECT_NE(factory.create_content_filter(kKeyExprFilterClass, type.getName(), &type,
                                          kKeyExprFilterExpression, parameters, none),
            ReturnCode_t::RETCODE_OK);
  parameters[0] = "'parasim/**'";
  idl::ReplyPubSubType reply;
  EXPECT_NE(factory.create_content_filter(kKeyExprFilterClass, reply.getName(), &reply,
                                          kKeyExprFilterExpression, parameters, none),
            ReturnCode_t::RETCODE_OK);
  parameters.length(0);
  EXPECT_NE(factory.create_content_filter(kKeyExprFilterClass, type.getName(), &type,
                                          kKeyExprFilterExpression, parameters, none),
            ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(none, nullptr);
  EXPECT_EQ(StreamOfTypeName("parasim::idl::Event"), kEventsStream);
  EXPECT_EQ(StreamOfTypeName("parasim::idl::SessionInfo"), kInfoStream);
  EXPECT_TRUE(StreamOfTypeName("parasim::idl::ServerInfo").empty());
}

}  // namespace
}  // namespace parasim::transport
