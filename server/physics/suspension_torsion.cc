#include "physics/suspension_torsion.h"

#include <Eigen/Geometry>
#include <cmath>

namespace parasim::physics {

SuspensionTwist SuspensionTwistMoment(const Eigen::Vector3d& axis_E,
                                      const Eigen::Vector3d& canopy_y_E,
                                      const Eigen::Vector3d& payload_y_E,
                                      const Eigen::Vector3d& w_canopy_E_rad_s,
                                      const Eigen::Vector3d& w_payload_E_rad_s,
                                      double stiffness_N_m_rad, double damping_N_m_s_rad) {
  SuspensionTwist out;
  // Both reference axes projected on the plane normal to the riser axis.
  const Eigen::Vector3d c = canopy_y_E - canopy_y_E.dot(axis_E) * axis_E;
  const Eigen::Vector3d p = payload_y_E - payload_y_E.dot(axis_E) * axis_E;
  const double norms = c.norm() * p.norm();
  if (norms > 1e-12) {
    out.sin_twist = axis_E.dot(p.cross(c)) / norms;
    out.cos_twist = p.dot(c) / norms;
  }
  out.twist_rate_rad_s = axis_E.dot(w_canopy_E_rad_s - w_payload_E_rad_s);
  out.moment_on_canopy_E_Nm =
      -(stiffness_N_m_rad * out.sin_twist + damping_N_m_s_rad * out.twist_rate_rad_s) * axis_E;
  return out;
}

double TensionTorsionalStiffnessN_m_rad(double tension_N, double radius_of_gyration_m,
                                        double length_m) {
  return tension_N * radius_of_gyration_m * radius_of_gyration_m / length_m;
}

}  // namespace parasim::physics
