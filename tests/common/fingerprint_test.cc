// common/fingerprint.h: 64-bit FNV-1a, against the published test vectors of its authors
// (http://www.isthe.com/chongo/tech/comp/fnv/, "FNV-1a 64 bit" of "", "a", "foobar").
#include "common/fingerprint.h"

#include <gtest/gtest.h>

namespace parasim {
namespace {

TEST(FingerprintTest, Fnv1a64OfTheReferenceStrings) {
  EXPECT_EQ(Fingerprint().value(), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fingerprint().Add("a").value(), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fingerprint().Add("foobar").value(), 0x85944171f73967e8ULL);
  EXPECT_EQ(Fingerprint().Add("foo").Add("bar").value(), 0x85944171f73967e8ULL);  // a stream
  EXPECT_EQ(Fingerprint().Add("foobar").Text(), "fnv1a64:85944171f73967e8");
}

TEST(FingerprintTest, PartsAreFramedByTheirLength) {
  EXPECT_NE(Fingerprint().AddPart("ab").AddPart("c").value(),
            Fingerprint().AddPart("a").AddPart("bc").value());
  EXPECT_NE(Fingerprint().AddPart("").value(), Fingerprint().value());
  EXPECT_EQ(Fingerprint().AddPart("ab").AddPart("c").value(),
            Fingerprint().AddPart("ab").AddPart("c").value());
}

}  // namespace
}  // namespace parasim
