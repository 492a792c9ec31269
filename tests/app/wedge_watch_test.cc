#include "app/wedge_watch.h"

#include <gtest/gtest.h>

namespace parasim::app {
namespace {

TEST(WedgeWatch, ALoopThatPassesIsNeverWedged) {
  WedgeWatch watch(3);
  for (std::uint64_t passes = 0; passes < 100; ++passes) EXPECT_FALSE(watch.Check(passes));
}

TEST(WedgeWatch, ALoopThatStopsIsWedgedAfterTheLimitOfChecks) {
  WedgeWatch watch(3);
  EXPECT_FALSE(watch.Check(7));  // the first check only sees the count
  EXPECT_FALSE(watch.Check(7));
  EXPECT_FALSE(watch.Check(7));
  EXPECT_TRUE(watch.Check(7));  // three checks in a row without a pass
}

TEST(WedgeWatch, APassBetweenStillChecksStartsTheCountAgain) {
  WedgeWatch watch(3);
  EXPECT_FALSE(watch.Check(1));
  EXPECT_FALSE(watch.Check(1));
  EXPECT_FALSE(watch.Check(1));
  EXPECT_FALSE(watch.Check(2));  // a slow pass, then on
  EXPECT_FALSE(watch.Check(2));
  EXPECT_FALSE(watch.Check(2));
  EXPECT_TRUE(watch.Check(2));
}

}  // namespace
}  // namespace parasim::app
