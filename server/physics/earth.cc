// Earth models for a round Earth (earth.h).
#include "physics/earth.h"

#include <cmath>

namespace parasim::physics {

Eigen::Vector3d GeodeticToEcef(const Geodetic& g, const Ellipsoid& e) {
  const double e2 = e.f * (2 - e.f);
  const double s = std::sin(g.latitude_rad), c = std::cos(g.latitude_rad);
  const double N = e.a_m / std::sqrt(1 - e2 * s * s);
  return Eigen::Vector3d((N + g.altitude_m) * c * std::cos(g.longitude_rad),
                         (N + g.altitude_m) * c * std::sin(g.longitude_rad),
                         (N * (1 - e2) + g.altitude_m) * s);
}

Geodetic EcefToGeodetic(const Eigen::Vector3d& r, const Ellipsoid& e) {
  const double e2 = e.f * (2 - e.f);
  const double b = e.a_m * (1 - e.f);
  const double p = std::hypot(r[0], r[1]);
  Geodetic g;
  g.longitude_rad = std::atan2(r[1], r[0]);
  // Bowring's parametric start, then Newton-like fixed-point steps on
  // tan(phi) = (z + e^2 N sin(phi)) / p, which converge to rounding in 2-3 steps near the Earth.
  const double ep2 = e2 / (1 - e2);
  const double beta = std::atan2(r[2] * e.a_m, p * b);
  double phi = std::atan2(r[2] + ep2 * b * std::pow(std::sin(beta), 3),
                          p - e2 * e.a_m * std::pow(std::cos(beta), 3));
  for (int i = 0; i < 5; ++i) {
    const double s = std::sin(phi);
    const double N = e.a_m / std::sqrt(1 - e2 * s * s);
    const double next = std::atan2(r[2] + e2 * N * s, p);
    const bool done = std::abs(next - phi) < 1e-14;
    phi = next;
    if (done) break;
  }
  const double s = std::sin(phi), c = std::cos(phi);
  const double N = e.a_m / std::sqrt(1 - e2 * s * s);
  g.latitude_rad = phi;
  // h from whichever of p and z carries it better (p / cos phi - N loses digits near the poles).
  g.altitude_m = std::abs(c) > 0.5 ? p / c - N : r[2] / s - N * (1 - e2);
  return g;
}

Eigen::Matrix3d EcefToNed(double latitude_rad, double longitude_rad) {
  const double sp = std::sin(latitude_rad), cp = std::cos(latitude_rad);
  const double sl = std::sin(longitude_rad), cl = std::cos(longitude_rad);
  Eigen::Matrix3d C;
  C << -sp * cl, -sp * sl, cp,  //
      -sl, cl, 0,               //
      -cp * cl, -cp * sl, -sp;
  return C;
}

Eigen::Vector3d GravitationEcef(const Eigen::Vector3d& r, const RoundEarth& earth) {
  const double r2 = r.squaredNorm();
  const double rn = std::sqrt(r2);
  const double a = earth.ellipsoid.a_m;
  const double k = 1.5 * earth.j2 * a * a / r2;
  const double z2 = r[2] * r[2] / r2;
  const double scale = -earth.gm_m3_s2 / (r2 * rn);
  return scale * Eigen::Vector3d(r[0] * (1 + k * (1 - 5 * z2)), r[1] * (1 + k * (1 - 5 * z2)),
                                 r[2] * (1 + k * (3 - 5 * z2)));
}

}  // namespace parasim::physics
