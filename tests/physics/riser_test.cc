#include "physics/riser.h"

#include <gtest/gtest.h>

#include <cmath>

namespace parasim::physics {
namespace {

TEST(RiserTest, SeriesStiffnessOfRiserAndParallelBridles) {
  // eq. 2: k = n_b k_r k_b / (k_r + n_b k_b); 1/k = 1/k_r + 1/(n_b k_b).
  const double k = SeriesStiffnessN_m(1e5, 2e5, 3);
  EXPECT_NEAR(1 / k, 1 / 1e5 + 1 / 6e5, 1e-18);
  EXPECT_NEAR(SeriesStiffnessN_m(1e5, 2e5, 1), 2e10 / 3e5, 1e-6);
  EXPECT_EQ(SeriesStiffnessN_m(1e5, 2e5, 0), 0.0);
}

TEST(RiserTest, DampingFromRatio) {
  // eq. 3: c = 2 zeta sqrt(k m_P); zeta = 1 is critical damping of m_P on k.
  EXPECT_NEAR(DampingFromRatioN_s_m(1.0, 400.0, 4.0), 2 * 40.0, 1e-12);
  EXPECT_NEAR(DampingFromRatioN_s_m(0.3, 8.57e4, 20.0), 0.6 * std::sqrt(8.57e4 * 20), 1e-9);
}

TEST(RiserTest, TautForceIsSpringPlusDamper) {
  EXPECT_DOUBLE_EQ(RiserForceN(true, 1000, 50, 0.2, 1.0), 250.0);
  EXPECT_DOUBLE_EQ(RiserForceN(true, 1000, 50, 0.2, -1.0), 150.0);
}

TEST(RiserTest, NeverPushes) {
  // Recoil: stretched but closing fast, the linear force would be negative.
  EXPECT_DOUBLE_EQ(RiserForceN(true, 1000, 50, 0.2, -10.0), 0.0);
  // Shorter than its rest length.
  EXPECT_DOUBLE_EQ(RiserForceN(true, 1000, 50, -0.1, 0.0), 0.0);
  // Slack carries nothing whatever the stretch.
  EXPECT_DOUBLE_EQ(RiserForceN(false, 1000, 50, 0.2, 1.0), 0.0);
}

TEST(RiserTest, SwitchFunctionIsTheSmallerOfStretchAndForce) {
  // Positive only when both the stretch and the linear force are positive.
  EXPECT_GT(RiserSwitchFunction(1000, 50, 0.2, 1.0), 0);
  EXPECT_LT(RiserSwitchFunction(1000, 50, 0.2, -10.0), 0);           // recoil: force negative
  EXPECT_LT(RiserSwitchFunction(1000, 50, -0.1, 5.0), 0);            // short, though opening
  EXPECT_DOUBLE_EQ(RiserSwitchFunction(1000, 50, 0.2, 1.0), 0.2);    // the stretch is smaller
  EXPECT_DOUBLE_EQ(RiserSwitchFunction(1000, 50, 0.2, -3.0), 0.05);  // force / k is smaller
}

}  // namespace
}  // namespace parasim::physics
