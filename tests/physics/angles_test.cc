#include "physics/angles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace parasim::physics {
namespace {

// WrapTwoPi skips fmod for angles below 2 pi in magnitude: the same bits as the fmod form for
// every angle, in range or not, the boundaries included.
TEST(WrapTwoPi, SameAsTheFmodFormEverywhere) {
  auto fmod_form = [](double a) {
    double r = std::fmod(a, 2 * M_PI);
    if (r < 0) r += 2 * M_PI;
    return r;
  };
  std::vector<double> angles = {0.0,
                                -0.0,
                                1e-300,
                                -1e-300,
                                M_PI,
                                -M_PI,
                                2 * M_PI,
                                -2 * M_PI,
                                7 * M_PI,
                                -7 * M_PI,
                                1e6,
                                -1e6,
                                std::nextafter(2 * M_PI, 0.0),
                                std::nextafter(-2 * M_PI, 0.0)};
  for (int k = -2000; k <= 2000; ++k) angles.push_back(k * 0.01);
  for (double a : angles) {
    const double expected = fmod_form(a), got = WrapTwoPi(a);
    EXPECT_EQ(std::memcmp(&expected, &got, sizeof got), 0) << a;
  }
  EXPECT_DOUBLE_EQ(WrapTwoPi(-M_PI / 2), 1.5 * M_PI);
}

}  // namespace
}  // namespace parasim::physics
