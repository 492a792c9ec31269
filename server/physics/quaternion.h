// Attitude kinematics with the unit quaternion e = (e0, e1, e2, e3), scalar first
// (MODEL.md, "Frames and conventions"; the form of Stevens & Lewis, "Aircraft Control and
// Simulation", with C_BE the Earth-to-body direction cosine matrix).
#pragma once

#include <Eigen/Core>

namespace parasim::physics {

using Quaternion = Eigen::Vector4d;  ///< (e0, e1, e2, e3), scalar first

// EarthToBody and QuaternionRate are defined here, inline: every residual evaluation calls
// them for each body.

/// C_BE, rotating Earth-frame (NED) components into body components: v_B = C_BE v_E.
inline Eigen::Matrix3d EarthToBody(const Quaternion& e) {
  const double e0 = e[0], e1 = e[1], e2 = e[2], e3 = e[3];
  Eigen::Matrix3d c;
  c << e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3, 2 * (e1 * e2 + e0 * e3), 2 * (e1 * e3 - e0 * e2),
      2 * (e1 * e2 - e0 * e3), e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3, 2 * (e2 * e3 + e0 * e1),
      2 * (e0 * e2 + e1 * e3), 2 * (e2 * e3 - e0 * e1), e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3;
  return c;
}

/// C_BE of the unit quaternion q / |q| for any q != 0. EarthToBody is a quadratic form in e, so
/// C(q / |q|) = C(q) / |q|^2: no square root, and one division that runs beside the products
/// (the models' states drift off the unit norm between restarts; this keeps a drift from ever
/// scaling a force).
inline Eigen::Matrix3d EarthToBodyNormalised(const Quaternion& q) {
  const double inverse_norm2 = 1.0 / q.squaredNorm();
  return EarthToBody(q) * inverse_norm2;
}

/// e' = 1/2 Omega(w) e + k (1 - |e|^2) e, with w = (p, q, r) body rates in rad/s. The second
/// term (gain k, 1/s) pulls the norm back to 1 without changing the attitude it encodes.
inline Quaternion QuaternionRate(const Quaternion& e, const Eigen::Vector3d& w_B_rad_s,
                                 double norm_gain_1_s) {
  const double p = w_B_rad_s[0], q = w_B_rad_s[1], r = w_B_rad_s[2];
  Quaternion rate;
  rate << -p * e[1] - q * e[2] - r * e[3],  //
      p * e[0] + r * e[2] - q * e[3],       //
      q * e[0] - r * e[1] + p * e[3],       //
      r * e[0] + q * e[1] - p * e[2];
  rate *= 0.5;
  rate += norm_gain_1_s * (1.0 - e.squaredNorm()) * e;
  return rate;
}

/// From Euler angles (roll phi, pitch theta, yaw psi), rotation sequence 3-2-1, radians.
Quaternion QuaternionFromEuler(double roll_rad, double pitch_rad, double yaw_rad);

/// The unit quaternion (e0 >= 0) of a direction cosine matrix C_BE (Earth to body), by
/// Shepperd's method (Eigen), well conditioned at every attitude, pitch +-90 deg included.
Quaternion QuaternionFromEarthToBody(const Eigen::Matrix3d& C_BE);

/// (roll, pitch, yaw) in radians, 3-2-1; pitch in [-pi/2, pi/2].
Eigen::Vector3d EulerFromQuaternion(const Quaternion& e);
/// The same angles from the Earth-to-body matrix (EarthToBody(e) gives the same bits as
/// EulerFromQuaternion(e)).
Eigen::Vector3d EulerFromEarthToBody(const Eigen::Matrix3d& c);

}  // namespace parasim::physics
