// Tests of server/common/security_files.cc: a security set is all six files or none, each a
// readable regular file, and errors name the key and the path.
#include "common/security_files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace parasim {
namespace {

namespace fs = std::filesystem;

// A folder laid out as scripts/make-security-demo.sh lays out one identity (empty files: only
// their presence is checked here).
std::string IdentityFolder(const std::string& name, bool with_crl) {
  const std::string dir = ::testing::TempDir() + "/security_files_test_" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* file : {"identity_ca.pem", "cert.pem", "key.pem", "permissions_ca.pem",
                           "governance.p7s", "permissions.p7s"}) {
    std::ofstream(dir + "/" + file) << "x";
  }
  if (with_crl) std::ofstream(dir + "/identity_crl.pem") << "x";
  return dir;
}

TEST(SecurityFilesTest, NoFileIsSecurityOff) {
  const SecurityFiles none;
  EXPECT_FALSE(none.enabled());
  EXPECT_TRUE(CheckSecurityFiles(none, "security.").ok());
}

TEST(SecurityFilesTest, AFolderGivesItsSixFilesAndItsCrlIfThereIsOne) {
  const std::string dir = IdentityFolder("folder", false);
  const SecurityFiles files = SecurityFilesInDir(dir);
  EXPECT_TRUE(files.enabled());
  EXPECT_EQ(files.identity_ca, dir + "/identity_ca.pem");
  EXPECT_EQ(files.certificate, dir + "/cert.pem");
  EXPECT_EQ(files.private_key, dir + "/key.pem");
  EXPECT_EQ(files.permissions_ca, dir + "/permissions_ca.pem");
  EXPECT_EQ(files.governance, dir + "/governance.p7s");
  EXPECT_EQ(files.permissions, dir + "/permissions.p7s");
  EXPECT_EQ(files.identity_crl, "");
  EXPECT_TRUE(CheckSecurityFiles(files, "security.").ok());
  EXPECT_EQ(SecurityFilesInDir(IdentityFolder("crl", true)).identity_crl,
            ::testing::TempDir() + "/security_files_test_crl/identity_crl.pem");
}

TEST(SecurityFilesTest, APartialSetNamesTheMissingKey) {
  SecurityFiles files = SecurityFilesInDir(IdentityFolder("partial", false));
  files.governance.clear();
  const Status s = CheckSecurityFiles(files, "security.");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("security.governance: missing", 0), 0u) << s.message();
  // A CRL alone turns security on and wants the rest.
  SecurityFiles crl_only;
  crl_only.identity_crl = "x";
  EXPECT_TRUE(crl_only.enabled());
  EXPECT_EQ(CheckSecurityFiles(crl_only, "").message().rfind("identity_ca: missing", 0), 0u);
}

TEST(SecurityFilesTest, EachFileMustExistAndBeARegularReadableFile) {
  const std::string dir = IdentityFolder("kinds", false);
  SecurityFiles files = SecurityFilesInDir(dir);
  files.certificate = dir + "/nope.pem";
  Status s = CheckSecurityFiles(files, "security.");
  EXPECT_EQ(s.message(), "security.certificate: '" + dir +
                             "/nope.pem' does not exist (scripts/make-security-demo.sh makes a "
                             "demo set; docs/security.md)");
  files = SecurityFilesInDir(dir);
  files.private_key = dir;
  s = CheckSecurityFiles(files, "security.");
  EXPECT_EQ(s.message(),
            "security.private_key: '" + dir + "' is a folder; allowed: a regular file");
  files = SecurityFilesInDir(dir);
  files.identity_crl = "/dev/null";
  s = CheckSecurityFiles(files, "");
  EXPECT_EQ(s.message().rfind("identity_crl: '/dev/null' is a character device", 0), 0u)
      << s.message();
  if (::geteuid() != 0) {  // root reads every file
    ::chmod((dir + "/key.pem").c_str(), 0);
    EXPECT_EQ(CheckSecurityFiles(SecurityFilesInDir(dir), "").message(),
              "private_key: '" + dir + "/key.pem' is not readable by this user");
  }
}

}  // namespace
}  // namespace parasim
