#include "transport/security.h"

#include <openssl/evp.h>
#include <openssl/objects.h>
#include <openssl/sha.h>
#include <openssl/x509.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace parasim::transport {

void AddSecurityProperties(const SecurityFiles& files,
                           eprosima::fastdds::dds::DomainParticipantQos& qos) {
  if (!files.enabled()) return;
  auto uri = [](const std::string& path) {
    return "file://" + std::filesystem::absolute(path).lexically_normal().string();
  };
  auto& p = qos.properties().properties();
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(files.identity_ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(files.certificate));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(files.private_key));
  if (!files.identity_crl.empty()) {
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_crl", uri(files.identity_crl));
  }
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                 uri(files.permissions_ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(files.governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(files.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

namespace {

struct NameFree {
  void operator()(X509_NAME* name) const { X509_NAME_free(name); }
};

// The attributes of an X509_NAME_oneline text, in order; false if it is not of that form.
bool SplitSubject(const std::string& subject,
                  std::vector<std::pair<std::string, std::string>>* out) {
  if (subject.empty() || subject[0] != '/') return false;
  size_t at = 1;
  while (at <= subject.size()) {
    size_t end = subject.find('/', at);
    if (end == std::string::npos) end = subject.size();
    const std::string part = subject.substr(at, end - at);
    const size_t eq = part.find('=');
    if (eq == std::string::npos || eq == 0) return false;
    out->emplace_back(part.substr(0, eq), part.substr(eq + 1));
    at = end + 1;
  }
  return !out->empty();
}

}  // namespace

bool SubjectMatchesGuidPrefix(const std::string& subject, const GuidPrefix& prefix) {
  std::vector<std::pair<std::string, std::string>> attributes;
  // A value with '/' or an escape (\xNN) cannot be told apart from the text: not verified.
  if (subject.find('\\') != std::string::npos || !SplitSubject(subject, &attributes)) {
    return false;
  }
  std::unique_ptr<X509_NAME, NameFree> name(X509_NAME_new());
  if (!name) return false;
  for (const auto& [field, value] : attributes) {
    // MBSTRING_UTF8 under OpenSSL's default string mask: UTF8String, except the attributes
    // whose type is fixed (countryName: PrintableString), as `openssl req` encodes them.
    if (X509_NAME_add_entry_by_txt(name.get(), field.c_str(), MBSTRING_UTF8,
                                   reinterpret_cast<const unsigned char*>(value.data()),
                                   static_cast<int>(value.size()), -1, 0) != 1) {
      return false;
    }
  }
  unsigned char md[SHA256_DIGEST_LENGTH];
  unsigned int length = 0;
  if (X509_NAME_digest(name.get(), EVP_sha256(), md, &length) != 1 ||
      length != SHA256_DIGEST_LENGTH) {
    return false;
  }
  // PKI-DH: prefix bit 0 is 1, bits 1..47 are the digest's bits 0..46.
  if ((prefix[0] & 0x80) == 0) return false;
  for (int bit = 0; bit < 47; ++bit) {
    const int from_md = (md[bit / 8] >> (7 - bit % 8)) & 1;
    const int in_prefix = (prefix[(bit + 1) / 8] >> (7 - (bit + 1) % 8)) & 1;
    if (from_md != in_prefix) return false;
  }
  return true;
}

std::string SubjectKeyOf(const GuidPrefix& prefix) {
  char out[13];
  for (int i = 0; i < 6; ++i) {
    // Byte 0's first bit is PKI-DH's marker; the other 47 bits of bytes 0..5 are the hash's.
    const unsigned v = i == 0 ? (prefix[0] & 0x7F) : prefix[i];
    std::snprintf(out + 2 * i, 3, "%02x", v);
  }
  return std::string(out, 12);
}

std::string SubjectAttribute(const std::string& subject, const std::string& name) {
  std::vector<std::pair<std::string, std::string>> attributes;
  if (!SplitSubject(subject, &attributes)) return "";
  for (const auto& [field, value] : attributes) {
    if (field == name) return value;
  }
  return "";
}

std::string FormatGuidPrefix(const GuidPrefix& prefix) {
  std::string out;
  char byte[4];
  for (size_t i = 0; i < prefix.size(); ++i) {
    std::snprintf(byte, sizeof byte, i == 0 ? "%02x" : ".%02x", prefix[i]);
    out += byte;
  }
  return out;
}

namespace {

void Verify(const GuidPrefix& prefix, PeerIdentity* peer) {
  peer->subject_key = SubjectKeyOf(prefix);
  peer->verified = peer->authenticated && SubjectMatchesGuidPrefix(peer->subject, prefix);
  peer->role = peer->verified ? SubjectAttribute(peer->subject, "OU") : "";
}

}  // namespace

void PeerRegistry::Discovered(const GuidPrefix& prefix, const std::string& announced_subject) {
  std::lock_guard<std::mutex> lock(mutex_);
  PeerIdentity& peer = peers_[prefix];
  peer.subject = announced_subject;
  Verify(prefix, &peer);
}

void PeerRegistry::Authorized(const GuidPrefix& prefix) {
  std::lock_guard<std::mutex> lock(mutex_);
  PeerIdentity& peer = peers_[prefix];
  peer.authenticated = true;
  Verify(prefix, &peer);
}

void PeerRegistry::Removed(const GuidPrefix& prefix) {
  std::lock_guard<std::mutex> lock(mutex_);
  peers_.erase(prefix);
}

PeerIdentity PeerRegistry::Find(const GuidPrefix& prefix) const {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = peers_.find(prefix);
    if (it != peers_.end() && it->second.authenticated) return it->second;
  }
  PeerIdentity unknown;
  unknown.subject_key = SubjectKeyOf(prefix);
  return unknown;
}

}  // namespace parasim::transport
