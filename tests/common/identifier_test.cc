#include "common/identifier.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace parasim {
namespace {

using namespace std::string_literals;

// The message names the field, shows the id and states the allowed form.
void ExpectRefused(const std::string& id, const std::string& why) {
  const Status s = ValidateIdentifier(id, "session id");
  ASSERT_FALSE(s.ok()) << PrintableExcerpt(id);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("invalid session id '", 0), 0u) << s.message();
  EXPECT_NE(s.message().find(why), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(std::string("allowed: ") + kIdentifierRule), std::string::npos)
      << s.message();
  EXPECT_FALSE(IsIdentifier(id));
}

TEST(IdentifierTest, AcceptsTheAllowedAlphabetUpToSixtyFourCharacters) {
  for (const std::string& id :
       std::vector<std::string>{"s1", "S", "0", "_", "-", "ard_2026-12-21", "run.1", "v2.", "a..b",
                                "ctl-host-1234", std::string(64, 'z')}) {
    EXPECT_TRUE(ValidateIdentifier(id, "session id").ok()) << id;
    EXPECT_TRUE(IsIdentifier(id)) << id;
  }
}

TEST(IdentifierTest, RefusesDotOnlyAndHiddenNames) {
  ExpectRefused(".", "dots only");
  ExpectRefused("..", "dots only");
  ExpectRefused("...", "dots only");
  ExpectRefused(".ssh", "starts with '.'");
  ExpectRefused(".s1", "starts with '.'");
}

TEST(IdentifierTest, RefusesSeparatorsControlBytesAndNonAscii) {
  ExpectRefused("a/b", "'/' (a path separator) at character 2");
  ExpectRefused("../x", "'/'");
  ExpectRefused("a\\b", "'\\' (a path separator on Windows) at character 2");
  ExpectRefused("a\0b"s, "a NUL byte at character 2");
  ExpectRefused("a b", "a space at character 2");
  ExpectRefused("a\nb", "the control character \\x0a");
  ExpectRefused("s\xc3\xa9", "the non-ASCII byte \\xc3 at character 2");  // "sé" in UTF-8
  ExpectRefused("*", "'*' at character 1");
  ExpectRefused("a:b", "':'");
}

TEST(IdentifierTest, RefusesEmptyAndTooLong) {
  ExpectRefused("", "it is empty");
  ExpectRefused(std::string(65, 'a'), "65 characters long");
}

TEST(IdentifierTest, TheMessageNeverCarriesRawControlBytes) {
  const Status s = ValidateIdentifier("x\0\x1b[2J"s, "server id");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message().find('\0'), std::string::npos);
  EXPECT_EQ(s.message().find('\x1b'), std::string::npos);
  EXPECT_NE(s.message().find("invalid server id 'x\\x00\\x1b[2J'"), std::string::npos)
      << s.message();
}

// Independent of the rule's own code: every accepted id, used as one path component under a
// folder, stays one component that names a child of that folder.
TEST(IdentifierTest, EveryAcceptedIdIsOneChildComponentOfItsFolder) {
  namespace fs = std::filesystem;
  const std::string alphabet = "abcXYZ019_-./\\ \t\n*?:"s + '\0' + "\xc3\xa9";
  std::vector<std::string> candidates = {"", "."};
  // Every string of up to 3 characters from the alphabet.
  for (int length = 1; length <= 3; ++length) {
    std::vector<std::string> next;
    for (const std::string& prefix : candidates) {
      if (static_cast<int>(prefix.size()) != length - 1) continue;
      for (char c : alphabet) next.push_back(prefix + c);
    }
    candidates.insert(candidates.end(), next.begin(), next.end());
  }
  const fs::path root = "/srv/data";
  int accepted = 0;
  for (const std::string& id : candidates) {
    if (!IsIdentifier(id)) continue;
    ++accepted;
    const fs::path joined = (root / id).lexically_normal();
    EXPECT_EQ(joined.parent_path(), root) << PrintableExcerpt(id);
    EXPECT_EQ(joined.filename().string(), id) << PrintableExcerpt(id);
    EXPECT_NE(id.front(), '.') << id;
  }
  EXPECT_GT(accepted, 1000);
}

TEST(IdentifierTest, PrintableExcerptEscapesAndCuts) {
  EXPECT_EQ(PrintableExcerpt("ab\x01"), "ab\\x01");
  EXPECT_EQ(PrintableExcerpt(std::string(100, 'a'), 10), std::string(10, 'a') + "...");
}

}  // namespace
}  // namespace parasim
