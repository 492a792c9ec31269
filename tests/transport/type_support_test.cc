// The type support parasim registers (transport/type_support.h): a payload that is not the
// type's CDR gives false and an empty sample, never an exception; a good one reads as the
// generated support reads it.
#include "transport/type_support.h"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "parasimPubSubTypes.h"

namespace parasim::transport {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

idl::Command Get(const std::string& session) {
  idl::Command c;
  c.request_id("r1");
  c.client_id("c1");
  c.server_id("local");
  c.session_id(session);
  c.kind(idl::GET);
  return c;
}

std::vector<uint8_t> Serialized(idl::Command c) {
  idl::CommandPubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&c)());
  EXPECT_TRUE(type.serialize(&c, &payload));
  return std::vector<uint8_t>(payload.data, payload.data + payload.length);
}

// Deserializes `bytes` into `out` with parasim's type support.
bool Read(const std::vector<uint8_t>& bytes, idl::Command* out) {
  SerializedPayload_t payload(static_cast<uint32_t>(bytes.size()));
  if (!bytes.empty()) std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<uint32_t>(bytes.size());
  ParasimTypeSupport<idl::CommandPubSubType> type;
  return type.deserialize(&payload, out);
}

TEST(TypeSupportTest, AGoodPayloadReadsAsWritten) {
  idl::Command out;
  ASSERT_TRUE(Read(Serialized(Get("s7")), &out));
  EXPECT_EQ(out.session_id().to_string(), "s7");
  EXPECT_EQ(out.server_id().to_string(), "local");
  EXPECT_EQ(out.kind(), idl::GET);
}

TEST(TypeSupportTest, AnEncapsulationThatIsNotCdrIsFalseNotAnException) {
  std::vector<uint8_t> bytes = Serialized(Get("s1"));
  bytes[0] = 0x01;  // Fast CDR throws BadParamException from read_encapsulation
  idl::CommandPubSubType generated;
  SerializedPayload_t payload(static_cast<uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<uint32_t>(bytes.size());
  idl::Command scratch;
  EXPECT_ANY_THROW(generated.deserialize(&payload, &scratch));  // why the wrapper exists
  idl::Command out = Get("earlier");
  EXPECT_FALSE(Read(bytes, &out));
  EXPECT_EQ(out.server_id().to_string(), "") << "reset: no server is addressed";
  EXPECT_EQ(out.session_id().to_string(), "");
}

TEST(TypeSupportTest, ASampleCutShortLeavesNothingOfAnEarlierOne) {
  const std::vector<uint8_t> whole = Serialized(Get("s2"));
  for (size_t n : {size_t{0}, size_t{3}, size_t{4}, whole.size() / 2, whole.size() - 1}) {
    idl::Command out = Get("earlier");  // a reused sample, as a take loop reuses one
    EXPECT_FALSE(Read(std::vector<uint8_t>(whole.begin(), whole.begin() + n), &out)) << n;
    EXPECT_EQ(out.request_id().to_string(), "") << n;
    EXPECT_EQ(out.session_id().to_string(), "") << n;
    EXPECT_EQ(out.server_id().to_string(), "") << n;
  }
}

}  // namespace
}  // namespace parasim::transport
