#include "physics/earth.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>

namespace parasim::physics {
namespace {

constexpr double kDeg = M_PI / 180;
const Ellipsoid kWgs84;
const RoundEarth kEarth;

TEST(EarthTest, EquatorAndPoleLieOnTheWgs84Axes) {
  // a = 6378137 m, b = a (1 - f) = 6356752.3142 m (NIMA TR8350.2, table 3.1 and 3.3).
  const Eigen::Vector3d equator = GeodeticToEcef({0, 0, 0}, kWgs84);
  EXPECT_NEAR(equator[0], 6378137.0, 1e-6);
  EXPECT_NEAR(equator[1], 0.0, 1e-6);
  EXPECT_NEAR(equator[2], 0.0, 1e-6);
  const Eigen::Vector3d pole = GeodeticToEcef({90 * kDeg, 0, 0}, kWgs84);
  EXPECT_NEAR(pole.head<2>().norm(), 0.0, 1e-6);
  EXPECT_NEAR(pole[2], 6356752.3142, 1e-4);
  const Eigen::Vector3d east = GeodeticToEcef({0, 90 * kDeg, 1000}, kWgs84);
  EXPECT_NEAR(east[1], 6379137.0, 1e-6);
}

TEST(EarthTest, HandComputedPointAt45Degrees) {
  // phi = lambda = 45 deg, h = 1000 m, by hand in 40-digit decimal arithmetic:
  // N = a / sqrt(1 - e^2 / 2) = 6388838.2901211 m, x = y = (N + h) / 2 = 3194919.1450606 m,
  // z = (N (1 - e^2) + h) / sqrt(2) = 4488055.5156471 m.
  const Eigen::Vector3d r = GeodeticToEcef({45 * kDeg, 45 * kDeg, 1000}, kWgs84);
  EXPECT_NEAR(r[0], 3194919.1450606, 1e-6);
  EXPECT_NEAR(r[1], 3194919.1450606, 1e-6);
  EXPECT_NEAR(r[2], 4488055.5156471, 1e-6);
  const Geodetic g =
      EcefToGeodetic(Eigen::Vector3d(3194919.1450606, 3194919.1450606, 4488055.5156471), kWgs84);
  EXPECT_NEAR(g.latitude_rad, 45 * kDeg, 1e-12);
  EXPECT_NEAR(g.longitude_rad, 45 * kDeg, 1e-14);
  EXPECT_NEAR(g.altitude_m, 1000, 1e-6);
}

TEST(EarthTest, GeodeticOfAxisPointsAndRoundTrips) {
  Geodetic g = EcefToGeodetic(Eigen::Vector3d(6378137.0 + 9144, 0, 0), kWgs84);
  EXPECT_NEAR(g.latitude_rad, 0, 1e-14);
  EXPECT_NEAR(g.altitude_m, 9144, 1e-8);
  g = EcefToGeodetic(Eigen::Vector3d(0, 0, -(6356752.314245 + 500)), kWgs84);
  EXPECT_NEAR(g.latitude_rad, -90 * kDeg, 1e-12);
  EXPECT_NEAR(g.altitude_m, 500, 1e-5);
  for (double lat : {-89.9, -60.0, -10.0, 0.0, 30.0, 45.0, 75.0, 89.99}) {
    for (double h : {-100.0, 0.0, 9144.0, 40000.0}) {
      const Geodetic in{lat * kDeg, -120 * kDeg, h};
      const Geodetic out = EcefToGeodetic(GeodeticToEcef(in, kWgs84), kWgs84);
      EXPECT_NEAR(out.latitude_rad, in.latitude_rad, 1e-12) << lat << " " << h;
      EXPECT_NEAR(out.longitude_rad, in.longitude_rad, 1e-14) << lat << " " << h;
      EXPECT_NEAR(out.altitude_m, h, 1e-6) << lat << " " << h;
    }
  }
}

TEST(EarthTest, NedAxesAtTheEquatorAndPrimeMeridian) {
  // North is +z, east +y, down -x of ECEF there.
  const Eigen::Matrix3d C = EcefToNed(0, 0);
  EXPECT_TRUE(C.row(0).isApprox(Eigen::RowVector3d(0, 0, 1)));
  EXPECT_TRUE(C.row(1).isApprox(Eigen::RowVector3d(0, 1, 0)));
  EXPECT_TRUE(C.row(2).isApprox(Eigen::RowVector3d(-1, 0, 0)));
  // Down is along minus the ellipsoid normal at any latitude (orthogonal, right-handed).
  const Eigen::Matrix3d D = EcefToNed(37 * kDeg, -122 * kDeg);
  EXPECT_TRUE((D * D.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-14));
  EXPECT_NEAR(D.determinant(), 1.0, 1e-14);
}

/// Gravitation plus the centrifugal term, as a body at rest on the Earth feels it.
Eigen::Vector3d EffectiveGravity(const Geodetic& g) {
  const Eigen::Vector3d r = GeodeticToEcef(g, kWgs84);
  const Eigen::Vector3d w = EarthRateEcef(kEarth);
  return GravitationEcef(r, kEarth) - w.cross(w.cross(r));
}

TEST(EarthTest, SurfaceGravityMatchesWgs84NormalGravityToTheJ2Truncation) {
  // WGS-84 normal gravity (TR8350.2, table 3.4): 9.7803253359 m/s^2 at the equator,
  // 9.8321849378 m/s^2 at the poles. J2 alone leaves ~1e-4 m/s^2 of the higher zonal terms.
  EXPECT_NEAR(EffectiveGravity({0, 0, 0}).norm(), 9.7803253359, 1e-4);
  EXPECT_NEAR(EffectiveGravity({90 * kDeg, 0, 0}).norm(), 9.8321849378, 2e-4);
  // The normal gravity is along the ellipsoid normal (to the same truncation): no north
  // component at 45 deg beyond ~1e-5 g.
  const Geodetic mid{45 * kDeg, 10 * kDeg, 0};
  const Eigen::Vector3d g_N =
      EcefToNed(mid.latitude_rad, mid.longitude_rad) * EffectiveGravity(mid);
  EXPECT_NEAR(g_N[0] / g_N[2], 0.0, 1e-4);
  EXPECT_NEAR(g_N[1], 0.0, 1e-12);
}

TEST(EarthTest, LocalGravitationOfNasaCheckCaseOne) {
  // NASA/TM-2015-218675 check case 1 at t = 0 (equator, 30 000 ft): localGravity_ft_s2 =
  // 32.1065364063 in the tools' output, i.e. 9.78607229664 m/s^2, the J2 gravitation alone (the
  // centrifugal omega^2 r = 0.034 m/s^2 is not in that column).
  const Eigen::Vector3d r = GeodeticToEcef({0, 0, 9144}, kWgs84);
  EXPECT_NEAR(GravitationEcef(r, kEarth).norm(), 32.1065364063 * 0.3048, 2e-6);
}

}  // namespace
}  // namespace parasim::physics
