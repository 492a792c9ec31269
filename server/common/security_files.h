// The files of one DDS Security identity (docs/security.md): what a participant needs to join a
// domain whose governance requires authentication, access control and encryption. Plain paths,
// no DDS: the server's configuration, the client library's options and the tools all carry them,
// and only the transport turns them into Fast DDS' dds.sec.* properties.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"

namespace parasim {

struct SecurityFiles {
  std::string identity_ca;     ///< CA certificate (PEM) that signed every participant's identity
  std::string certificate;     ///< this participant's identity certificate (PEM)
  std::string private_key;     ///< its private key (PEM, unencrypted)
  std::string permissions_ca;  ///< CA certificate (PEM) that signed governance and permissions
  std::string governance;      ///< the domain's governance document, signed (S/MIME)
  std::string permissions;     ///< this identity's permissions document, signed (S/MIME)
  /// Optional: revoked identity certificates (PEM CRL of the identity CA), checked when a peer
  /// authenticates. Empty: no revocation list.
  std::string identity_crl;

  /// Security is on when any file is named; Check then wants all six required ones.
  bool enabled() const;
  bool operator==(const SecurityFiles& other) const;
  bool operator!=(const SecurityFiles& other) const { return !(*this == other); }
};

/// The key of each file in configuration files and messages, with a pointer to its field:
/// identity_ca, certificate, private_key, permissions_ca, governance, permissions, identity_crl.
struct SecurityFileField {
  const char* key;
  std::string SecurityFiles::*path;
  bool required;
};
const std::vector<SecurityFileField>& SecurityFileFields();

/// The files of one identity folder as scripts/make-security-demo.sh writes them (and
/// --security-dir reads them): identity_ca.pem, cert.pem, key.pem, permissions_ca.pem,
/// governance.p7s, permissions.p7s, and identity_crl.pem if that file exists. Paths are `dir`
/// joined with the names; nothing else is checked here (Check does).
SecurityFiles SecurityFilesInDir(const std::string& dir);

/// OK if security is off (no file named), or if every required file is named and each named file
/// is a regular file that exists. Otherwise INVALID_ARGUMENT naming the key (with `key_prefix`,
/// e.g. "security.") and the path, and what to do.
Status CheckSecurityFiles(const SecurityFiles& files, const std::string& key_prefix);

}  // namespace parasim
