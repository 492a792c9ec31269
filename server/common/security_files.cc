#include "common/security_files.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "common/text_file.h"

namespace parasim {

const std::vector<SecurityFileField>& SecurityFileFields() {
  static const std::vector<SecurityFileField> fields = {
      {"identity_ca", &SecurityFiles::identity_ca, true},
      {"certificate", &SecurityFiles::certificate, true},
      {"private_key", &SecurityFiles::private_key, true},
      {"permissions_ca", &SecurityFiles::permissions_ca, true},
      {"governance", &SecurityFiles::governance, true},
      {"permissions", &SecurityFiles::permissions, true},
      {"identity_crl", &SecurityFiles::identity_crl, false},
  };
  return fields;
}

bool SecurityFiles::enabled() const {
  for (const SecurityFileField& f : SecurityFileFields()) {
    if (!(this->*f.path).empty()) return true;
  }
  return false;
}

bool SecurityFiles::operator==(const SecurityFiles& other) const {
  for (const SecurityFileField& f : SecurityFileFields()) {
    if (this->*f.path != other.*f.path) return false;
  }
  return true;
}

SecurityFiles SecurityFilesInDir(const std::string& dir) {
  const std::filesystem::path root(dir);
  SecurityFiles files;
  files.identity_ca = (root / "identity_ca.pem").string();
  files.certificate = (root / "cert.pem").string();
  files.private_key = (root / "key.pem").string();
  files.permissions_ca = (root / "permissions_ca.pem").string();
  files.governance = (root / "governance.p7s").string();
  files.permissions = (root / "permissions.p7s").string();
  std::error_code ec;
  const std::filesystem::path crl = root / "identity_crl.pem";
  if (std::filesystem::exists(crl, ec)) files.identity_crl = crl.string();
  return files;
}

Status CheckSecurityFiles(const SecurityFiles& files, const std::string& key_prefix) {
  if (!files.enabled()) return OkStatus();
  for (const SecurityFileField& f : SecurityFileFields()) {
    const std::string& path = files.*f.path;
    const std::string key = key_prefix + f.key;
    if (path.empty()) {
      if (!f.required) continue;
      return InvalidArgumentError(
          key +
          ": missing; DDS Security needs identity_ca, certificate, private_key, "
          "permissions_ca, governance and permissions together (or none of them: security "
          "off)");
    }
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) {
      return InvalidArgumentError(key + ": '" + path +
                                  "' does not exist (scripts/make-security-demo.sh makes a demo "
                                  "set; docs/security.md)");
    }
    if (!std::filesystem::is_regular_file(status)) {
      return InvalidArgumentError(key + ": '" + path + "' is " + DescribeSpecialFile(path) +
                                  "; allowed: a regular file");
    }
    if (::access(path.c_str(), R_OK) != 0) {
      return InvalidArgumentError(key + ": '" + path + "' is not readable by this user");
    }
  }
  return OkStatus();
}

}  // namespace parasim
