#include "physics/parachute.h"

#include <gtest/gtest.h>

#include <cmath>

namespace parasim::physics {
namespace {

TEST(AddedMassTest, CoefficientAtThePapersPorosity) {
  // Guglieri 2012, eq. 11: k_a(0.2) = 0.7548.
  EXPECT_NEAR(AddedMassCoefficient(0.2), 0.7548, 5e-5);
  EXPECT_DOUBLE_EQ(AddedMassCoefficient(0.0), 1.068);
}

TEST(AddedMassTest, EllipsoidOfFluidTimesCoefficient) {
  // Three canopies, R = 7.7 m, h_c = 4.6 m, rho = 0.66 kg/m^3.
  const double expected = 3 * AddedMassCoefficient(0.2) * 0.66 * 4.0 / 3.0 * M_PI * 7.7 * 7.7 * 4.6;
  EXPECT_DOUBLE_EQ(AddedMassKg(3, 0.2, 0.66, 7.7, 4.6), expected);
  EXPECT_NEAR(AddedMassKg(1, 0.0, 1.0, 1.0, 1.0), 1.068 * 4.18879020, 1e-7);
}

TEST(ReefingTest, FirstStageFollowsEquation14) {
  StageFill s{2.0, 0.5, 0.0, 0.3, 2.0};
  EXPECT_DOUBLE_EQ(DragAreaFraction(s, 1.9), 0.0);
  EXPECT_DOUBLE_EQ(DragAreaFraction(s, 2.25), 0.3 * 0.25);  // (0.25/0.5)^2
  EXPECT_DOUBLE_EQ(DragAreaFraction(s, 2.5), 0.3);
  EXPECT_DOUBLE_EQ(DragAreaFraction(s, 9.0), 0.3);
  EXPECT_NEAR(DragAreaFractionRate(s, 2.25), 0.3 * 2 * 0.5 / 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(DragAreaFractionRate(s, 3.0), 0.0);
}

TEST(ReefingTest, LaterStageAddsItsFractionWithItsExponent) {
  // Stage 2 of 0.3 + 0.7 after a complete stage 1, n = 2.5: eq. 14 exactly.
  StageFill s{10.0, 2.0, 0.3, 1.0, 2.5};
  const double t = 11.2;
  EXPECT_NEAR(DragAreaFraction(s, t), 0.3 + 0.7 * std::pow(0.6, 2.5), 1e-15);
}

TEST(ReefingTest, EarlyStageStartsFromTheAreaReachedNoJump) {
  StageFill first{0.0, 1.0, 0.0, 0.3, 2.0};
  const double t_switch = 0.5;  // the next stage starts half way through the first fill
  const double reached = DragAreaFraction(first, t_switch);
  StageFill second{t_switch, 1.0, reached, 1.0, 2.0};
  EXPECT_DOUBLE_EQ(DragAreaFraction(second, t_switch), reached);
  EXPECT_NEAR(DragAreaFraction(second, t_switch + 1e-9), reached, 1e-12);
  EXPECT_DOUBLE_EQ(DragAreaFraction(second, t_switch + 1.0), 1.0);
}

TEST(KnackeTest, FillTimeRule) {
  // t_f = 8 D / V^0.9
  EXPECT_NEAR(KnackeFillTimeS(5.8, 100.0), 8 * 5.8 / std::pow(100.0, 0.9), 1e-12);
  EXPECT_TRUE(KnackeRuleInRange(5.8, 100));
  EXPECT_FALSE(KnackeRuleInRange(5.8, 400));
  EXPECT_FALSE(KnackeRuleInRange(0.5, 100));
}

}  // namespace
}  // namespace parasim::physics
