// Attitude kinematics with the unit quaternion e = (e0, e1, e2, e3), scalar first
// (MODEL.md, "Frames and conventions"; the form of Stevens & Lewis, "Aircraft Control and
// Simulation", with C_BE the Earth-to-body direction cosine matrix).
#pragma once

#include <Eigen/Core>

namespace parasim::physics {

using Quaternion = Eigen::Vector4d;  ///< (e0, e1, e2, e3), scalar first

/// C_BE, rotating Earth-frame (NED) components into body components: v_B = C_BE v_E.
Eigen::Matrix3d EarthToBody(const Quaternion& e);

/// e' = 1/2 Omega(w) e + k (1 - |e|^2) e, with w = (p, q, r) body rates in rad/s. The second
/// term (gain k, 1/s) pulls the norm back to 1 without changing the attitude it encodes.
Quaternion QuaternionRate(const Quaternion& e, const Eigen::Vector3d& w_B_rad_s,
                          double norm_gain_1_s);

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
