// Participant's discovery record (transport/participant.h): what the server's discovery probe
// relies on, with two real participants on a loopback domain of the test's own.
#include "transport/participant.h"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <string>

#include "test_utilities/test_domain.h"
#include "transport/qos.h"

namespace parasim::transport {
namespace {

using namespace std::chrono_literals;

ParticipantOptions Loopback(const std::string& name) {
  ParticipantOptions o;
  o.domain_id = testing::ClaimTestDomain();
  o.profile = kLoopbackParticipantProfile;
  o.name = name;
  return o;
}

TEST(ParticipantTest, ADomainIdOutsideTheRtpsRangeIsRefusedByName) {
  for (const int domain : {-1, kMaxDomainId + 1}) {
    ParticipantOptions o = Loopback("parasim-test bad domain");
    o.domain_id = domain;
    try {
      Participant p(o);
      ADD_FAILURE() << "domain " << domain << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()),
                "domain id " + std::to_string(domain) + ": allowed 0 to 232");
    }
  }
  ParticipantOptions o = Loopback("parasim-test last domain");
  o.domain_id = kMaxDomainId;  // the largest is a working domain (outside the tests' 1..200)
  EXPECT_NO_THROW(Participant p(o));
}

TEST(ParticipantTest, DiscoveryOfANewParticipantIsSeenAndAStrangerIsNot) {
  Participant server(Loopback("parasim-test server"));
  const GuidPrefix own = server.guid_prefix();
  {
    Participant probe(Loopback("parasim-test probe"));
    EXPECT_NE(probe.guid_prefix(), own);
    EXPECT_TRUE(server.WaitForDiscoveryOf(probe.guid_prefix(), 10s));
    EXPECT_TRUE(probe.WaitForDiscoveryOf(own, 10s));  // both ways
  }
  // A prefix no participant has: the wait ends at its timeout, not before.
  GuidPrefix stranger = own;
  stranger[11] ^= 0xff;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(server.WaitForDiscoveryOf(stranger, 300ms));
  EXPECT_GE(std::chrono::steady_clock::now() - start, 300ms);
  // A second probe is a new participant, discovered again.
  Participant again(Loopback("parasim-test probe"));
  EXPECT_TRUE(server.WaitForDiscoveryOf(again.guid_prefix(), 10s));
}

}  // namespace
}  // namespace parasim::transport
