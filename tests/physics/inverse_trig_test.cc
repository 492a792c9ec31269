// Tests of server/physics/inverse_trig.h against glibc's (nearly always correctly rounded)
// atan2: the distance in units in the last place of the reference, over every
// quadrant and magnitude, and the special values.
#include "physics/inverse_trig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

namespace parasim::physics {
namespace {

// Units in the last place of `reference` between the two (0 for the same bits).
double UlpDistance(double value, double reference) {
  if (value == reference) return 0;
  const double ulp = std::abs(std::nextafter(reference, INFINITY) - reference);
  return std::abs(value - reference) / (ulp > 0 ? ulp : std::numeric_limits<double>::denorm_min());
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(FastAtan2, WithinTwoUlpOfTheLibraryInEveryQuadrantAndMagnitude) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::uniform_int_distribution<int> exponent(-40, 40);
  double worst = 0;
  double worst_y = 0, worst_x = 0;
  long differing = 0;
  const long n = 3000000;
  for (long k = 0; k < n; ++k) {
    // Unit-scale pairs (the angles of the models) and pairs of very different magnitudes.
    double y = unit(rng), x = unit(rng);
    if (k % 2 == 1) y = std::ldexp(y, exponent(rng)), x = std::ldexp(x, exponent(rng));
    const double d = UlpDistance(FastAtan2(y, x), std::atan2(y, x));
    differing += d > 0;
    if (d > worst) worst = d, worst_y = y, worst_x = x;
  }
  EXPECT_LE(worst, 2.0) << "at atan2(" << worst_y << ", " << worst_x << ")";
  std::printf("atan2: %ld of %ld differ from the library's, by at most %.0f ulp\n", differing, n,
              worst);
}

TEST(FastAtan2, AccurateAtTheBranchPointsAndTheAxes) {
  // The reduction at t = 0.66, the octant boundary t = 1, and angles near the axes.
  for (double t : {0.66, std::nextafter(0.66, 1.0), std::nextafter(0.66, 0.0), 1.0,
                   std::nextafter(1.0, 0.0), 1e-8, 1e-300}) {
    for (double sy : {1.0, -1.0}) {
      for (double sx : {1.0, -1.0}) {
        SCOPED_TRACE(t);
        EXPECT_LE(UlpDistance(FastAtan2(sy * t, sx), std::atan2(sy * t, sx)), 2.0);
        EXPECT_LE(UlpDistance(FastAtan2(sy, sx * t), std::atan2(sy, sx * t)), 2.0);
      }
    }
  }
}

TEST(FastAtan2, SpecialValuesAreTheLibrarys) {
  const double inf = std::numeric_limits<double>::infinity();
  const double values[] = {0.0, -0.0, 1.0, -1.0, inf, -inf, 5e-324};
  for (double y : values) {
    for (double x : values) {
      SCOPED_TRACE(testing::Message() << "atan2(" << y << ", " << x << ")");
      const double expected = std::atan2(y, x);
      const double got = FastAtan2(y, x);
      if (y == 0 || std::isinf(x) || std::isinf(y)) {
        EXPECT_TRUE(SameBits(got, expected)) << got << " against " << expected;
      } else {
        EXPECT_LE(UlpDistance(got, expected), 2.0);
      }
    }
  }
  EXPECT_TRUE(std::isnan(FastAtan2(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(FastAtan2(1.0, std::nan(""))));
}

}  // namespace
}  // namespace parasim::physics
