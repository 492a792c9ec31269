// Earth models for a round Earth: geodetic <-> Earth-fixed (ECEF) coordinates on an ellipsoid,
// the local NED frame, gravitation with the J2 term and the Earth's rotation. Pure functions.
//
// Frames: F, Earth-centred Earth-fixed (x through latitude 0 / longitude 0, z through the north
// pole); N, local north-east-down at a geodetic position. The constants are WGS-84's (NIMA
// TR8350.2, "Department of Defense World Geodetic System 1984", table 3.1) with the J2 and the
// rotation rate used by NASA/TM-2015-218675, "Check-cases for verification of 6-Degree-of-
// Freedom flight vehicle simulations" (vol. I, section B.1), which differ from WGS-84's own in
// the seventh digit.
#pragma once

#include <Eigen/Core>

namespace parasim::physics {

struct Ellipsoid {
  double a_m = 6378137.0;          ///< equatorial radius
  double f = 1.0 / 298.257223563;  ///< flattening (0: a sphere of radius a)
};

/// What a round Earth is made of.
struct RoundEarth {
  Ellipsoid ellipsoid;
  double gm_m3_s2 = 3.986004418e14;     ///< WGS-84 GM
  double j2 = 1.08262982e-3;            ///< 0: point-mass gravitation
  double rotation_rad_s = 7.292115e-5;  ///< 0: not rotating
};

struct Geodetic {
  double latitude_rad = 0;
  double longitude_rad = 0;
  double altitude_m = 0;  ///< above the ellipsoid, along its normal
};

/// Position on the ellipsoid's normal: r = ((N + h) cos phi cos lambda, (N + h) cos phi sin
/// lambda, (N (1 - e^2) + h) sin phi), N = a / sqrt(1 - e^2 sin^2 phi) (TR8350.2, eq. 4-14).
Eigen::Vector3d GeodeticToEcef(const Geodetic& g, const Ellipsoid& e);

/// The inverse, by Newton iteration on the latitude (Bowring's start), to 1e-12 rad.
Geodetic EcefToGeodetic(const Eigen::Vector3d& r_F_m, const Ellipsoid& e);

/// Direction cosines from ECEF to the local NED frame at (latitude, longitude).
Eigen::Matrix3d EcefToNed(double latitude_rad, double longitude_rad);

/// Gravitation (no centrifugal term) of an oblate Earth to J2, in ECEF:
///   g = -GM / r^3 [x (1 + k (1 - 5 z^2 / r^2)), y (1 + k (1 - 5 z^2 / r^2)),
///                  z (1 + k (3 - 5 z^2 / r^2))],  k = 3/2 J2 (a / r)^2.
Eigen::Vector3d GravitationEcef(const Eigen::Vector3d& r_F_m, const RoundEarth& earth);

/// The Earth's angular velocity in ECEF, (0, 0, omega).
inline Eigen::Vector3d EarthRateEcef(const RoundEarth& earth) {
  return Eigen::Vector3d(0, 0, earth.rotation_rad_s);
}

}  // namespace parasim::physics
