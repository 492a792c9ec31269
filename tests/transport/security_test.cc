// Tests of server/transport/security.cc: the dds.sec.* properties, and the binding of a peer's
// announced subject to its GUID, checked against the GUIDs Fast DDS' own PKI-DH plugin derives
// from the demo certificates (scripts/make-security-demo.sh).
#include "transport/security.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "test_utilities/test_domain.h"
#include "transport/participant.h"
#include "transport/qos.h"

namespace parasim::transport {
namespace {

namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;

const std::string kDemoDir = PARASIM_SECURITY_DEMO_DIR;

// The demo set (made by the SecurityDemoSetup fixture, or here).
std::string Demo(const std::string& identity) {
  if (!fs::exists(kDemoDir + "/.complete")) {
    const int rc = std::system((std::string(PARASIM_SOURCE_DIR) +
                                "/scripts/make-security-demo.sh " + kDemoDir + " > /dev/null")
                                   .c_str());
    EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
  }
  return kDemoDir + "/" + identity;
}

std::map<std::string, std::string> Properties(const fdds::DomainParticipantQos& qos) {
  std::map<std::string, std::string> out;
  for (const auto& p : qos.properties().properties()) out[p.name()] = p.value();
  return out;
}

GuidPrefix PrefixOf(const Participant& participant) {
  GuidPrefix prefix;
  const auto& value = participant.get()->guid().guidPrefix.value;
  std::copy(std::begin(value), std::end(value), prefix.begin());
  return prefix;
}

ParticipantOptions Secure(const std::string& identity) {
  ParticipantOptions o;
  o.domain_id = parasim::testing::ClaimTestDomain();
  o.profile = kLoopbackParticipantProfile;
  o.security = SecurityFilesInDir(Demo(identity));
  return o;
}

TEST(TransportSecurityTest, SecurityOffAddsNoProperty) {
  fdds::DomainParticipantQos qos;
  const auto before = Properties(qos);
  AddSecurityProperties(SecurityFiles(), qos);
  EXPECT_EQ(Properties(qos), before);
  ParticipantOptions o;
  o.domain_id = parasim::testing::ClaimTestDomain();
  o.profile = kLoopbackParticipantProfile;
  Participant plain(o);
  EXPECT_EQ(plain.peers(), nullptr);
  for (const auto& [name, value] : Properties(plain.get()->get_qos())) {
    EXPECT_EQ(name.rfind("dds.sec.", 0), std::string::npos) << name;
  }
}

TEST(TransportSecurityTest, TheBuiltinPluginsGetAbsoluteFileUris) {
  SecurityFiles files;
  files.identity_ca = "ca.pem";
  files.certificate = "/abs/cert.pem";
  files.private_key = "k/../key.pem";
  files.permissions_ca = "pca.pem";
  files.governance = "gov.p7s";
  files.permissions = "perm.p7s";
  fdds::DomainParticipantQos qos;
  AddSecurityProperties(files, qos);
  auto p = Properties(qos);
  const std::string cwd = fs::current_path().string();
  EXPECT_EQ(p["dds.sec.auth.plugin"], "builtin.PKI-DH");
  EXPECT_EQ(p["dds.sec.access.plugin"], "builtin.Access-Permissions");
  EXPECT_EQ(p["dds.sec.crypto.plugin"], "builtin.AES-GCM-GMAC");
  EXPECT_EQ(p["dds.sec.auth.builtin.PKI-DH.identity_ca"], "file://" + cwd + "/ca.pem");
  EXPECT_EQ(p["dds.sec.auth.builtin.PKI-DH.identity_certificate"], "file:///abs/cert.pem");
  EXPECT_EQ(p["dds.sec.auth.builtin.PKI-DH.private_key"], "file://" + cwd + "/key.pem");
  EXPECT_EQ(p["dds.sec.access.builtin.Access-Permissions.permissions_ca"],
            "file://" + cwd + "/pca.pem");
  EXPECT_EQ(p["dds.sec.access.builtin.Access-Permissions.governance"],
            "file://" + cwd + "/gov.p7s");
  EXPECT_EQ(p["dds.sec.access.builtin.Access-Permissions.permissions"],
            "file://" + cwd + "/perm.p7s");
  EXPECT_EQ(p.count("dds.sec.auth.builtin.PKI-DH.identity_crl"), 0u);
  size_t security_properties = 0;
  for (const auto& [name, value] : p) security_properties += name.rfind("dds.sec.", 0) == 0;
  EXPECT_EQ(security_properties, 9u);
  files.identity_crl = "/abs/crl.pem";
  fdds::DomainParticipantQos with_crl;
  AddSecurityProperties(files, with_crl);
  EXPECT_EQ(Properties(with_crl)["dds.sec.auth.builtin.PKI-DH.identity_crl"],
            "file:///abs/crl.pem");
}

// Fast DDS derives a secure participant's GUID from its certificate's subject: the announced
// subject that was really certified matches it, any other does not.
TEST(TransportSecurityTest, AnAnnouncedSubjectMatchesOnlyTheGuidOfItsCertificate) {
  Participant op(Secure("operator"));
  Participant op2(Secure("operator"));
  Participant hil(Secure("hil"));
  ASSERT_NE(op.peers(), nullptr);
  const GuidPrefix a = PrefixOf(op), b = PrefixOf(op2), h = PrefixOf(hil);
  EXPECT_NE(a, b);                              // two participants...
  EXPECT_EQ(SubjectKeyOf(a), SubjectKeyOf(b));  // ...of one subject
  EXPECT_NE(SubjectKeyOf(a), SubjectKeyOf(h));
  EXPECT_EQ(SubjectKeyOf(a).size(), 12u);
  EXPECT_TRUE(SubjectMatchesGuidPrefix("/O=parasim demo/OU=operator/CN=operator", a));
  EXPECT_TRUE(SubjectMatchesGuidPrefix("/O=parasim demo/OU=operator/CN=operator", b));
  EXPECT_TRUE(SubjectMatchesGuidPrefix("/O=parasim demo/OU=hil/CN=hil", h));
  EXPECT_FALSE(SubjectMatchesGuidPrefix("/O=parasim demo/OU=hil/CN=hil", a));
  EXPECT_FALSE(SubjectMatchesGuidPrefix("/O=parasim demo/OU=operator/CN=hil", h));
  EXPECT_FALSE(SubjectMatchesGuidPrefix("/O=parasim demo/OU=hil/CN=operator", a));
  EXPECT_FALSE(SubjectMatchesGuidPrefix("/OU=operator/CN=operator", a));
  EXPECT_FALSE(SubjectMatchesGuidPrefix("", a));
  EXPECT_FALSE(SubjectMatchesGuidPrefix("O=parasim demo", a));
  EXPECT_FALSE(SubjectMatchesGuidPrefix("/O=parasim demo/OU=operator/CN=operator\\x00", a));
  GuidPrefix unmarked = a;
  unmarked[0] &= 0x7F;  // not a PKI-DH GUID
  EXPECT_FALSE(SubjectMatchesGuidPrefix("/O=parasim demo/OU=operator/CN=operator", unmarked));
  GuidPrefix flipped = a;
  flipped[5] ^= 0x01;  // the last of the 47 subject bits
  EXPECT_FALSE(SubjectMatchesGuidPrefix("/O=parasim demo/OU=operator/CN=operator", flipped));
  flipped = a;
  flipped[6] ^= 0x01;  // the participant's own part: not the subject's
  EXPECT_TRUE(SubjectMatchesGuidPrefix("/O=parasim demo/OU=operator/CN=operator", flipped));
}

TEST(TransportSecurityTest, SubjectAttributesAndPrefixText) {
  EXPECT_EQ(SubjectAttribute("/O=parasim demo/OU=hil/CN=rig 2", "OU"), "hil");
  EXPECT_EQ(SubjectAttribute("/O=parasim demo/OU=hil/CN=rig 2", "CN"), "rig 2");
  EXPECT_EQ(SubjectAttribute("/O=parasim demo/CN=x", "OU"), "");
  EXPECT_EQ(SubjectAttribute("not a subject", "OU"), "");
  GuidPrefix p{};
  p[0] = 0x81;
  p[11] = 0xff;
  EXPECT_EQ(FormatGuidPrefix(p), "81.00.00.00.00.00.00.00.00.00.00.ff");
  EXPECT_EQ(SubjectKeyOf(p), "010000000000");  // the marker bit is not the subject's
}

// Discovery (with the announced subject) and authorization come in either order; only an
// authorized peer has a subject and a role.
TEST(TransportSecurityTest, APeerHasARoleOnceAuthorizedAndItsSubjectVerified) {
  Participant hil(Secure("hil"));
  const GuidPrefix h = PrefixOf(hil);
  const std::string subject = "/O=parasim demo/OU=hil/CN=hil";
  PeerRegistry peers;
  EXPECT_FALSE(peers.Find(h).authenticated);
  EXPECT_EQ(peers.Find(h).subject_key, SubjectKeyOf(h));
  peers.Discovered(h, subject);
  EXPECT_FALSE(peers.Find(h).authenticated);
  EXPECT_EQ(peers.Find(h).role, "");
  peers.Authorized(h);
  PeerIdentity id = peers.Find(h);
  EXPECT_TRUE(id.authenticated);
  EXPECT_TRUE(id.verified);
  EXPECT_EQ(id.role, "hil");
  EXPECT_EQ(id.subject, subject);
  peers.Removed(h);
  EXPECT_FALSE(peers.Find(h).authenticated);
  // Authorized first, then discovered.
  peers.Authorized(h);
  EXPECT_FALSE(peers.Find(h).verified);  // no subject yet
  peers.Discovered(h, subject);
  EXPECT_EQ(peers.Find(h).role, "hil");
  // A peer announcing another subject than its certificate's: authenticated, but no role.
  PeerRegistry liars;
  liars.Discovered(h, "/O=parasim demo/OU=operator/CN=operator");
  liars.Authorized(h);
  id = liars.Find(h);
  EXPECT_TRUE(id.authenticated);
  EXPECT_FALSE(id.verified);
  EXPECT_EQ(id.role, "");
}

}  // namespace
}  // namespace parasim::transport
