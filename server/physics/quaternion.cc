#include "physics/quaternion.h"

#include <Eigen/Geometry>

#include <cmath>

#include "physics/inverse_trig.h"

namespace parasim::physics {

Quaternion QuaternionFromEuler(double roll_rad, double pitch_rad, double yaw_rad) {
  const double cr = std::cos(roll_rad / 2), sr = std::sin(roll_rad / 2);
  const double cp = std::cos(pitch_rad / 2), sp = std::sin(pitch_rad / 2);
  const double cy = std::cos(yaw_rad / 2), sy = std::sin(yaw_rad / 2);
  return Quaternion(cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                    cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy);
}

Quaternion QuaternionFromEarthToBody(const Eigen::Matrix3d& C_BE) {
  // C_BE is the transpose of the body-to-Earth rotation that Eigen's quaternion represents.
  const Eigen::Quaterniond q(Eigen::Matrix3d(C_BE.transpose()));
  Quaternion e(q.w(), q.x(), q.y(), q.z());
  if (e[0] < 0) e = -e;
  return e.normalized();
}

Eigen::Vector3d EulerFromQuaternion(const Quaternion& e) {
  return EulerFromEarthToBody(EarthToBody(e));
}

Eigen::Vector3d EulerFromEarthToBody(const Eigen::Matrix3d& c) {
  // pitch = asin(-c02) as atan2(-c02, sqrt(c12^2 + c22^2)) (the two are cos(pitch) times the
  // roll's sine and cosine): the same angle, accurate near +-90 deg, where asin is not.
  const double pitch = FastAtan2(-c(0, 2), std::sqrt(c(1, 2) * c(1, 2) + c(2, 2) * c(2, 2)));
  const double roll = FastAtan2(c(1, 2), c(2, 2));
  const double yaw = FastAtan2(c(0, 1), c(0, 0));
  return Eigen::Vector3d(roll, pitch, yaw);
}

}  // namespace parasim::physics
