// Tests of server/app/stall_watch.h on a clock the test moves: the stall rule of `parasim run`
// (less than 1e-3 simulated s per wall s, sustained over 10 wall s) without waiting 10 s.
#include "app/stall_watch.h"

#include <gtest/gtest.h>

#include <chrono>
#include <string>

namespace parasim::app {
namespace {

struct FakeClock {
  using duration = std::chrono::nanoseconds;
  using rep = duration::rep;
  using period = duration::period;
  using time_point = std::chrono::time_point<FakeClock>;
  static constexpr bool is_steady = true;
  static time_point now() { return time_point(duration(now_ns)); }
  static inline rep now_ns = 0;
};

void AdvanceWall(double s) { FakeClock::now_ns += static_cast<FakeClock::rep>(s * 1e9); }

TEST(StallWatch, ARunMakingProgressIsNeverStopped) {
  FakeClock::now_ns = 0;
  StallWatch<FakeClock> watch;
  double t = 0;
  for (int i = 0; i < 1000; ++i) {  // 100 wall s at 0.002 simulated s per wall s
    ASSERT_TRUE(watch.Check(t).ok()) << i;
    AdvanceWall(0.1);
    t += 0.0002;
  }
}

TEST(StallWatch, ACollapsedRateEndsTheRunAfterTheWindow) {
  FakeClock::now_ns = 0;
  StallWatch<FakeClock> watch;
  ASSERT_TRUE(watch.Check(12.0).ok());
  // 0.0005 simulated s per wall s: below the floor, but only a full window says so.
  AdvanceWall(9.9);
  ASSERT_TRUE(watch.Check(12.0 + 9.9 * 0.0005).ok());
  AdvanceWall(0.2);
  const Status s = watch.Check(12.0 + 10.1 * 0.0005);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  for (const char* fragment : {"no progress", "in the last 10.1 s of wall time", "from t = 12 s",
                               "at least 0.001 simulated s per wall s"}) {
    EXPECT_NE(s.message().find(fragment), std::string::npos)
        << fragment << " not in " << s.message();
  }
}

TEST(StallWatch, ASlowStretchAfterAFastOneIsJudgedOnItsOwnWindow) {
  FakeClock::now_ns = 0;
  StallWatch<FakeClock> watch;
  ASSERT_TRUE(watch.Check(0).ok());
  AdvanceWall(10);
  ASSERT_TRUE(watch.Check(1000).ok());  // fast: the window restarts here
  AdvanceWall(10);
  EXPECT_FALSE(watch.Check(1000).ok());  // then no progress at all for 10 s
}

}  // namespace
}  // namespace parasim::app
