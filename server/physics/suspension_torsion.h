// Torsion of a suspension about its riser axis (SM2): the twist moment between a canopy and its
// payload.
//
// The riser, the massless joint and the bridles of sm2.h carry tension only and meet at points
// (confluence, joint), so as modelled they transmit no moment about the riser's axis: the payload's
// roll relative to its canopy would be free. A real riser is a strap (or a bundle of lines) that
// resists twisting, and a swivel, where one is fitted, lets it turn with friction only. This adds
// a torsional spring-damper between the two bodies about the riser axis a (a unit vector from the
// canopy towards the payload):
//   twist angle    theta   from the payload's reference axis y_B to the canopy's y_C, both
//                          projected on the plane normal to a, positive about a;
//   twist rate     theta'  = a . (w_C - w_B)  (inertial angular velocities, Earth axes);
//   moment on the canopy   M_C = -(k_t sin theta + c_t theta') a,   on the payload M_B = -M_C.
// sin theta rather than theta keeps the moment smooth through every angle (theta = atan2 jumps at
// pi); it is k_t theta within 1 % up to 14 deg and the spring is a restoring one up to 90 deg.
// The potential is k_t (1 - cos theta): with a fixed axis the pair's mechanical energy changes at
// the rate -c_t theta'^2, never upwards (tests/physics/suspension_torsion_test.cc). Two pure
// couples, equal and opposite: no force, no change of the pair's angular momentum.
// A swivel: k_t = 0 with the damping of its bearing.
#pragma once

#include <Eigen/Core>

namespace parasim::physics {

struct SuspensionTwist {
  double sin_twist = 0;                                             ///< sin theta
  double cos_twist = 1;                                             ///< cos theta
  double twist_rate_rad_s = 0;                                      ///< theta'
  Eigen::Vector3d moment_on_canopy_E_Nm = Eigen::Vector3d::Zero();  ///< M_C, Earth axes
};

/// The twist of a suspension and its moment (see above). axis_E: unit riser axis, canopy towards
/// payload; canopy_y_E, payload_y_E: each body's reference axis (any vectors not along the axis);
/// w_*_E_rad_s: angular velocities, Earth axes; k_t in N m/rad, c_t in N m s/rad. A reference
/// axis along the riser axis leaves the angle undefined: then theta is taken as 0.
SuspensionTwist SuspensionTwistMoment(const Eigen::Vector3d& axis_E,
                                      const Eigen::Vector3d& canopy_y_E,
                                      const Eigen::Vector3d& payload_y_E,
                                      const Eigen::Vector3d& w_canopy_E_rad_s,
                                      const Eigen::Vector3d& w_payload_E_rad_s,
                                      double stiffness_N_m_rad, double damping_N_m_s_rad);

/// The torsional stiffness a taut riser gets from its tension: fibres at a radius of gyration r_g
/// of the cross-section about the axis become helices when it twists, and their tension gives
/// k_t = T r_g^2 / L (the tension-induced stiffness of a twisted strip or a multifilar suspension;
/// a flat strap of width b has r_g^2 = b^2 / 12). The strap's own shear stiffness G J / L is
/// orders of magnitude smaller for textile webbing and is neglected.
double TensionTorsionalStiffnessN_m_rad(double tension_N, double radius_of_gyration_m,
                                        double length_m);

}  // namespace parasim::physics
