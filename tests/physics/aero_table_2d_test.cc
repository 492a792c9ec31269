// Tests of server/physics/aero_table_2d.cc: bilinear interpolation against values computed by
// hand, clamping outside the grid, the wrap of alpha, and the range test.
#include "physics/aero_table_2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace parasim::physics {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Rad(double deg) { return deg * kPi / 180.0; }

CoupledCoefficients Node(double cx, double cn) {
  CoupledCoefficients c;
  c.cx = cx;
  c.cn = cn;
  return c;
}

// alpha 170, 190 (a 20 deg step); beta -5, 0, 15 (unequal steps).
AeroTable2D Grid() {
  return AeroTable2D({170, 190}, {-5, 0, 15},
                     {Node(1.0, 0.0), Node(2.0, 1.0), Node(5.0, 4.0),  //
                      Node(3.0, 0.5), Node(6.0, 1.5), Node(9.0, 2.5)});
}

TEST(AeroTable2D, NodesAreReproduced) {
  const AeroTable2D t = Grid();
  EXPECT_NEAR(t.Evaluate(Rad(170), Rad(0)).cx, 2.0, 1e-12);
  EXPECT_NEAR(t.Evaluate(Rad(190), Rad(15)).cx, 9.0, 1e-12);
  EXPECT_NEAR(t.Evaluate(Rad(190), Rad(-5)).cn, 0.5, 1e-12);
}

TEST(AeroTable2D, BilinearAgainstAHandComputedValue) {
  // (175, 6): t_alpha = 5/20 = 0.25, in the beta cell [0, 15] t_beta = 6/15 = 0.4.
  // CX = 0.75 0.6 2 + 0.75 0.4 5 + 0.25 0.6 6 + 0.25 0.4 9 = 0.9 + 1.5 + 0.9 + 0.9 = 4.2.
  // Cn = 0.75 0.6 1 + 0.75 0.4 4 + 0.25 0.6 1.5 + 0.25 0.4 2.5 = 0.45 + 1.2 + 0.225 + 0.25.
  const CoupledCoefficients c = Grid().Evaluate(Rad(175), Rad(6));
  EXPECT_NEAR(c.cx, 4.2, 1e-12);
  EXPECT_NEAR(c.cn, 2.125, 1e-12);
  EXPECT_EQ(c.cy, 0.0);
}

TEST(AeroTable2D, ClampsOutsideTheGridAndSaysSo) {
  const AeroTable2D t = Grid();
  // beta beyond 15 deg: held at 15; alpha below 170: held at 170 (each axis on its own).
  EXPECT_NEAR(t.Evaluate(Rad(180), Rad(40)).cx, 7.0, 1e-12);
  EXPECT_NEAR(t.Evaluate(Rad(90), Rad(-30)).cx, 1.0, 1e-12);
  EXPECT_TRUE(t.Covers(Rad(180), Rad(0)));
  EXPECT_TRUE(t.Covers(Rad(190), Rad(15)));
  EXPECT_FALSE(t.Covers(Rad(180), Rad(16)));
  EXPECT_FALSE(t.Covers(Rad(160), Rad(0)));
  // alpha is wrapped into [0, 360): -180 deg is 180 deg.
  EXPECT_NEAR(t.Evaluate(Rad(-180), Rad(0)).cx, 4.0, 1e-12);
  EXPECT_TRUE(t.Covers(Rad(-180), Rad(0)));
}

TEST(AeroTable2DDeathTest, AbortsOnBrokenInvariants) {
  EXPECT_DEATH(AeroTable2D({170}, {0, 1}, {Node(0, 0), Node(0, 0)}), "two values or more");
  EXPECT_DEATH(AeroTable2D({170, 160}, {0, 1}, std::vector<CoupledCoefficients>(4)),
               "strictly increasing");
  EXPECT_DEATH(AeroTable2D({170, 190}, {0, 1}, std::vector<CoupledCoefficients>(3)),
               "one node per");
}

}  // namespace
}  // namespace parasim::physics
