// The reply filter reads client_id straight from the CDR encoding: checked against Fast CDR's own
// serialisation of real Reply samples (strings of every length modulo 4, both byte orders), and
// against payloads cut short anywhere, which it must refuse without reading past their end.
#include "transport/reply_filter.h"

#include <cstdint>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>
#include <fastdds/dds/core/StackAllocatedSequence.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

#include "parasimPubSubTypes.h"

namespace parasim::transport {
namespace {

namespace idl = parasim::idl;
namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

std::vector<std::uint8_t> Serialize(const std::string& request_id, const std::string& client_id,
                                    const std::string& message = "") {
  idl::Reply reply;
  reply.request_id(request_id);
  reply.client_id(client_id);
  reply.server_id("srv1");
  reply.session_id("s1");
  reply.message(message);
  idl::ReplyPubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&reply)());
  EXPECT_TRUE(type.serialize(&reply, &payload));
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

bool Accepts(const std::vector<std::uint8_t>& bytes, const std::string& client_id) {
  return ReplyIsForClient(bytes.data(), bytes.size(), client_id);
}

TEST(ReplyFilterTest, ReadsTheClientIdOfRealRepliesWhateverTheRequestIdLength) {
  // Request ids of length 0..8 put client_id at every alignment.
  for (int n = 0; n <= 8; ++n) {
    const std::string request_id(static_cast<std::size_t>(n), 'r');
    const auto bytes = Serialize(request_id, "ctl-42", "a message after the ids");
    EXPECT_TRUE(Accepts(bytes, "ctl-42")) << "request id length " << n;
    EXPECT_FALSE(Accepts(bytes, "ctl-4")) << "a prefix is another client";
    EXPECT_FALSE(Accepts(bytes, "ctl-420")) << "an extension is another client";
    EXPECT_FALSE(Accepts(bytes, "r")) << "the request id is not the client id";
    EXPECT_FALSE(Accepts(bytes, "")) << "no client has the empty id";
  }
  // The longest ids the IDL bounds allow.
  const std::string request_id(64, 'q');
  const std::string client_id(64, 'c');
  EXPECT_TRUE(Accepts(Serialize(request_id, client_id), client_id));
}

TEST(ReplyFilterTest, ReadsBigEndianCdr) {
  // The reply of client "ab" with request "x", written by a big-endian peer by hand.
  const std::vector<std::uint8_t> bytes = {0x00, 0x00, 0x00, 0x00,  // CDR_BE, options
                                           0x00, 0x00, 0x00, 0x02, 'x', 0x00, 0x00, 0x00,
                                           0x00, 0x00, 0x00, 0x03, 'a', 'b',  0x00, 0x00};
  EXPECT_TRUE(Accepts(bytes, "ab"));
  EXPECT_FALSE(Accepts(bytes, "x"));
  std::vector<std::uint8_t> little = bytes;
  little[1] = 0x01;  // the same bytes read as little-endian give absurd lengths: refused
  EXPECT_FALSE(Accepts(little, "ab"));
}

TEST(ReplyFilterTest, RefusesPayloadsCutShortOrOfAnotherEncoding) {
  const auto bytes = Serialize("req-1", "monitor");
  ASSERT_TRUE(Accepts(bytes, "monitor"));
  // Cut anywhere before the end of client_id: refused (and never read past the cut: the
  // copies are exactly as long as the cut, so a sanitizer build would see an overread).
  const std::size_t client_id_end = 4 + 4 + 6 + 2 + 4 + 8;  // header, "req-1\0" + pad, "monitor\0"
  for (std::size_t cut = 0; cut < client_id_end; ++cut) {
    const std::vector<std::uint8_t> shorter(bytes.begin(), bytes.begin() + cut);
    EXPECT_FALSE(ReplyIsForClient(shorter.data(), shorter.size(), "monitor")) << "cut " << cut;
  }
  const std::vector<std::uint8_t> exact(bytes.begin(), bytes.begin() + client_id_end);
  EXPECT_TRUE(ReplyIsForClient(exact.data(), exact.size(), "monitor"));
  EXPECT_FALSE(ReplyIsForClient(nullptr, 0, "monitor"));

  std::vector<std::uint8_t> parameter_list = bytes;
  parameter_list[1] = 0x03;  // PL_CDR_LE: not how a @final Reply is encoded
  EXPECT_FALSE(Accepts(parameter_list, "monitor"));
}

TEST(ReplyFilterTest, FactoryTakesOnlyItsExpressionAndOneClientId) {
  dds::IContentFilterFactory& factory = ClientIdFilterFactory();
  idl::ReplyPubSubType type;
  const char* quoted[] = {"'ctl-1'"};
  dds::StackAllocatedSequence<const char*, 1> parameters;
  parameters.length(1);
  parameters[0] = quoted[0];

  dds::IContentFilter* filter = nullptr;
  ASSERT_EQ(factory.create_content_filter(kClientIdFilterClass, type.getName(), &type,
                                          kClientIdFilterExpression, parameters, filter),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  ASSERT_NE(filter, nullptr);

  const auto mine = Serialize("r1", "ctl-1");
  const auto other = Serialize("r1", "ctl-2");
  SerializedPayload_t payload(static_cast<std::uint32_t>(mine.size()));
  std::copy(mine.begin(), mine.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(mine.size());
  const dds::IContentFilter::FilterSampleInfo info{};
  const eprosima::fastrtps::rtps::GUID_t reader{};
  EXPECT_TRUE(filter->evaluate(payload, info, reader));
  std::copy(other.begin(), other.end(), payload.data);
  EXPECT_FALSE(filter->evaluate(payload, info, reader));

  // Updating the parameter (expression null) retargets the same filter.
  const char* unquoted = "ctl-2";
  parameters[0] = unquoted;
  ASSERT_EQ(factory.create_content_filter(kClientIdFilterClass, type.getName(), &type, nullptr,
                                          parameters, filter),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  EXPECT_TRUE(filter->evaluate(payload, info, reader));
  EXPECT_EQ(factory.delete_content_filter(kClientIdFilterClass, filter),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);

  // Another expression, no parameter, or an empty id: refused, nothing created.
  dds::IContentFilter* none = nullptr;
  EXPECT_NE(factory.create_content_filter(kClientIdFilterClass, type.getName(), &type,
                                          "server_id = %0", parameters, none),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  const char* empty = "''";
  parameters[0] = empty;
  EXPECT_NE(factory.create_content_filter(kClientIdFilterClass, type.getName(), &type,
                                          kClientIdFilterExpression, parameters, none),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  parameters.length(0);
  EXPECT_NE(factory.create_content_filter(kClientIdFilterClass, type.getName(), &type,
                                          kClientIdFilterExpression, parameters, none),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(none, nullptr);
}

}  // namespace
}  // namespace parasim::transport
