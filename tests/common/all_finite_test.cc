#include "common/all_finite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace parasim {
namespace {

TEST(AllFinite, FindsANonFiniteValueAtAnyPositionAndNothingElse) {
  // Finite values of every kind: zeros of both signs, subnormals, the extremes.
  const std::vector<double> finite = {0.0,
                                      -0.0,
                                      1.0,
                                      -3.5e-300,
                                      std::numeric_limits<double>::denorm_min(),
                                      -std::numeric_limits<double>::denorm_min(),
                                      std::numeric_limits<double>::min(),
                                      std::numeric_limits<double>::max(),
                                      -std::numeric_limits<double>::max(),
                                      std::nextafter(std::numeric_limits<double>::infinity(), 0.0)};
  EXPECT_TRUE(AllFinite(finite.data(), static_cast<int>(finite.size())));
  EXPECT_TRUE(AllFinite(finite.data(), 0));
  const double bad[] = {
      std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::signaling_NaN(), std::numeric_limits<double>::infinity(),
      -std::numeric_limits<double>::infinity()};
  for (int n : {1, 7, 46, 101}) {
    for (int at = 0; at < n; ++at) {
      for (double b : bad) {
        std::vector<double> v(static_cast<size_t>(n));
        for (int i = 0; i < n; ++i)
          v[static_cast<size_t>(i)] = finite[static_cast<size_t>(i) % finite.size()];
        EXPECT_TRUE(AllFinite(v.data(), n));
        v[static_cast<size_t>(at)] = b;
        EXPECT_FALSE(AllFinite(v.data(), n)) << "n " << n << ", at " << at << ", " << b;
        // Only the first `count` values are read.
        if (at > 0) {
          EXPECT_TRUE(AllFinite(v.data(), at));
        }
      }
    }
  }
}

}  // namespace
}  // namespace parasim
