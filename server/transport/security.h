// DDS Security in the transport (docs/security.md): the builtin plugins' dds.sec.* properties of
// a participant, and what the application learns of the peers that DDS Security authenticated.
//
// Fast DDS 2.9 gives the application no authenticated certificate of a peer. It gives two things:
//   - the peer's GUID prefix, whose first 47 bits PKI-DH derives from the SHA-256 of the DER
//     encoding of the subject of the certificate that the handshake verified (Fast DDS checks
//     them in every handshake: "Bad participant_key's 47bits");
//   - the subject the peer announces in its identity token (property dds.cert.sn, the subject as
//     OpenSSL's X509_NAME_oneline writes it). Fast DDS does not check that one.
// So a peer's subject is taken as verified only when the DER encoding rebuilt from the announced
// text hashes to the GUID's 47 bits (SubjectMatchesGuidPrefix); a peer whose subject cannot be
// verified has no role. The 47 bits alone name an identity (SubjectKeyOf): the server keys the
// ownership of sessions by them.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "common/security_files.h"

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
}  // namespace eprosima::fastdds::dds

namespace parasim::transport {

/// Adds to `qos` the properties that load Fast DDS' builtin plugins with `files`: PKI-DH
/// authentication (identity_ca, identity_certificate, private_key, identity_crl if given),
/// Access-Permissions access control (permissions_ca, governance, permissions) and AES-GCM-GMAC
/// cryptography. Paths become absolute file:// URIs. Nothing is added if `files` is not enabled.
void AddSecurityProperties(const SecurityFiles& files,
                           eprosima::fastdds::dds::DomainParticipantQos& qos);

using GuidPrefix = std::array<std::uint8_t, 12>;

/// True if `subject` (X509_NAME_oneline text, "/O=parasim demo/OU=hil/CN=hil") encoded as
/// OpenSSL encodes a subject by default (countryName a PrintableString, every other attribute a
/// UTF8String, one attribute per RDN) hashes to the 47 bits PKI-DH put in `prefix`.
bool SubjectMatchesGuidPrefix(const std::string& subject, const GuidPrefix& prefix);

/// The 47 subject-hash bits of an authenticated participant's GUID prefix, as 12 hex digits:
/// equal for every participant of one certificate subject.
std::string SubjectKeyOf(const GuidPrefix& prefix);

/// The value of attribute `name` ("OU", "CN") in an X509_NAME_oneline subject; "" if absent.
std::string SubjectAttribute(const std::string& subject, const std::string& name);

/// "01.0f.2a...." for messages.
std::string FormatGuidPrefix(const GuidPrefix& prefix);

/// A remote participant as DDS Security authenticated it.
struct PeerIdentity {
  bool authenticated = false;  ///< DDS Security authorized it
  std::string subject;         ///< as announced (dds.cert.sn); meaningful only if `verified`
  bool verified = false;       ///< authenticated, and `subject` hashes to the GUID's subject bits
  std::string role;            ///< the subject's OU if verified, else ""
  std::string subject_key;     ///< SubjectKeyOf(the GUID prefix)
};

/// Messages about peers: authenticated (info) or refused (warning). Called on Fast DDS' threads.
using SecurityLog = std::function<void(bool warning, const std::string& message)>;

/// The peers of one participant, filled from its discovery and authentication callbacks.
/// Thread-safe.
class PeerRegistry {
 public:
  /// Discovery comes before authentication: the subject is kept, not yet trusted.
  void Discovered(const GuidPrefix& prefix, const std::string& announced_subject);
  void Authorized(const GuidPrefix& prefix);
  void Removed(const GuidPrefix& prefix);
  /// The peer's identity. One not authenticated (never discovered, or not yet authorized) has
  /// its subject key only: no subject, no role.
  PeerIdentity Find(const GuidPrefix& prefix) const;

 private:
  mutable std::mutex mutex_;
  std::map<GuidPrefix, PeerIdentity> peers_;
};

}  // namespace parasim::transport
