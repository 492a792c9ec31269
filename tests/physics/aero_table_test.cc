// Tests of server/physics/aero_table.cc: piecewise linear in alpha, ends held, angle wrapping.
#include "physics/aero_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace parasim::physics {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Rad(double deg) { return deg * kPi / 180.0; }

LongitudinalCoefficients Coefficients(double base) {
  return {base, base + 1, base + 2, base + 3, base + 4, base + 5, base + 6};
}

void ExpectNear(const LongitudinalCoefficients& a, const LongitudinalCoefficients& b, double tol) {
  EXPECT_NEAR(a.cx, b.cx, tol);
  EXPECT_NEAR(a.cz, b.cz, tol);
  EXPECT_NEAR(a.cm, b.cm, tol);
  EXPECT_NEAR(a.cxq, b.cxq, tol);
  EXPECT_NEAR(a.czq, b.czq, tol);
  EXPECT_NEAR(a.cmq, b.cmq, tol);
  EXPECT_NEAR(a.clp, b.clp, tol);
}

// Rows at 90, 180, 270 deg with every coefficient 0, 10, -20 (+ its offset).
AeroTable ThreeRows() {
  return AeroTable({{90, Coefficients(0)}, {180, Coefficients(10)}, {270, Coefficients(-20)}});
}

TEST(AeroTable, ReproducesItsRows) {
  const AeroTable table = ThreeRows();
  for (const AeroTableRow& row : table.rows()) {
    ExpectNear(table.Evaluate(Rad(row.alpha_deg)), row.c, 1e-12);
  }
}

TEST(AeroTable, InterpolatesLinearlyBetweenRows) {
  const AeroTable table = ThreeRows();
  ExpectNear(table.Evaluate(Rad(112.5)), Coefficients(2.5), 1e-12);  // a quarter of 90..180
  ExpectNear(table.Evaluate(Rad(240)), Coefficients(-10), 1e-12);    // two thirds of 180..270
}

TEST(AeroTable, HoldsTheEndRowsOutsideItsRange) {
  const AeroTable table = ThreeRows();
  ExpectNear(table.Evaluate(Rad(10)), Coefficients(0), 0);
  ExpectNear(table.Evaluate(Rad(300)), Coefficients(-20), 0);
}

TEST(AeroTable, WrapsAnyAngleIntoZeroTo360Degrees) {
  const AeroTable table = ThreeRows();
  // -120 deg is 240 deg; 360 + 112.5 deg is 112.5 deg; -720 + 180 deg is 180 deg.
  ExpectNear(table.Evaluate(Rad(-120)), Coefficients(-10), 1e-10);
  ExpectNear(table.Evaluate(Rad(360 + 112.5)), Coefficients(2.5), 1e-10);
  ExpectNear(table.Evaluate(Rad(-720 + 180)), Coefficients(10), 1e-10);
  ExpectNear(table.Evaluate(Rad(3600 + 240)), Coefficients(-10), 1e-9);
  // A tiny negative angle whose wrap would round to 360 deg is taken as 0 deg (the same angle).
  ExpectNear(table.Evaluate(-1e-300), Coefficients(0), 0);
}

TEST(AeroTable, ConstantHoldsAtEveryAngle) {
  const AeroTable table = AeroTable::Constant(Coefficients(0.5));
  for (double deg = -400; deg <= 800; deg += 37) {
    ExpectNear(table.Evaluate(Rad(deg)), Coefficients(0.5), 0);
  }
  ExpectNear(AeroTable().Evaluate(1.0), LongitudinalCoefficients{}, 0);
  // Even at a NaN angle (a one-row table has no segment to search).
  ExpectNear(table.Evaluate(std::numeric_limits<double>::quiet_NaN()), Coefficients(0.5), 0);
}

// A NaN angle in a table of several rows gives NaN coefficients, which the residual's finite
// check turns into a recoverable failure (sim/simulation.cc), as before the grid lookup.
TEST(AeroTable, NanAngleGivesNanCoefficients) {
  const AeroTable table(
      {{0.0, Coefficients(0.1)}, {10.0, Coefficients(0.2)}, {20.0, Coefficients(0.4)}});
  EXPECT_TRUE(std::isnan(table.Evaluate(std::numeric_limits<double>::quiet_NaN()).cx));
}

TEST(AeroTable, CoversExactlyItsRowsRangeAfterTheWrap) {
  const AeroTable table = ThreeRows();
  EXPECT_TRUE(table.Covers(Rad(90)));
  EXPECT_TRUE(table.Covers(Rad(180)));
  EXPECT_TRUE(table.Covers(Rad(270)));
  EXPECT_TRUE(table.Covers(Rad(-100)));  // 260 deg
  EXPECT_FALSE(table.Covers(Rad(60)));
  EXPECT_FALSE(table.Covers(Rad(-10)));  // 350 deg
  EXPECT_FALSE(table.Covers(Rad(0)));
  EXPECT_EQ(table.first_alpha_deg(), 90);
  EXPECT_EQ(table.last_alpha_deg(), 270);
  EXPECT_TRUE(AeroTable::Constant(Coefficients(1)).Covers(Rad(0)));  // the same at every angle
}

TEST(AeroTableDeathTest, AbortsOnBrokenInvariants) {
  EXPECT_DEATH(AeroTable(std::vector<AeroTableRow>{}), "at least one row");
  EXPECT_DEATH(AeroTable({{100, {}}, {90, {}}}), "increase strictly");
}

}  // namespace
}  // namespace parasim::physics
