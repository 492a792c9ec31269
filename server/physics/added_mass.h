// Generalised (body + entrained fluid) mass of a rigid body in ideal flow and Kirchhoff's
// equations of motion, for SM2's 6-DOF parachutes; Lamb's added-mass coefficients of a spheroid.
// Sources: H. Lamb, "Hydrodynamics", 6th ed., ch. VI (Kirchhoff's equations, the impulse and its
// invariants) and ch. V (the ellipsoid); H. Lamb, "The Inertia-Coefficients of an Ellipsoid Moving
// in Fluid", Aeronautical Research Committee R&M 623, 1918 (the spheroid table); J. N. Newman,
// "Marine Hydrodynamics", ch. 4 (added-mass tensor, Munk moment); T. I. Fossen, "Handbook of Marine
// Craft Hydrodynamics and Motion Control", ch. 3 (rigid-body mass matrix about a point other than
// the CG).
//
// Conventions. A body frame (canopy frame C for a parachute, x along the symmetry axis) with a
// reference point O fixed in the body. The generalised velocity is nu = [v; w]: v the velocity of O
// relative to the undisturbed fluid, w the angular velocity, both in body axes (m/s, rad/s). A 6x6
// generalised mass M (kg, kg m, kg m^2 blocks) gives the impulse P = M.topRows<3>() nu (N s) and
// the angular impulse about O, H = M.bottomRows<3>() nu (N m s); the kinetic energy is
// T = 1/2 nu^T M nu. Kirchhoff's equations in body axes, about O (Lamb ch. VI):
//   dP/dt + w x P         = F      external force other than the ideal-fluid reaction
//   dH/dt + w x H + v x P = Mom    external moment about O, same exclusion
// When M is the sum of the rigid-body matrix and the added-mass tensor, the ideal fluid's whole
// reaction (added-mass inertia and the Munk moment) is contained in the left-hand side.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace parasim::physics {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Added mass of a body of revolution about its added-mass centre, in its own axes (x along the
/// symmetry axis). The tensor is diagonal there: a11 = axial, a22 = a33 = normal,
/// a55 = a66 = rotational, a44 = 0 (ideal flow exerts no roll inertia on a body of revolution).
struct AxisymmetricAddedMass {
  double axial_kg = 0;          ///< a11, translation along x
  double normal_kg = 0;         ///< a22 = a33, translation across x
  double rotational_kg_m2 = 0;  ///< a55 = a66, rotation about y and z
};

/// diag(a11, a22, a22, 0, a55, a55) about the added-mass centre, body axes.
Matrix6d AddedMassTensor(const AxisymmetricAddedMass& a);

/// Rigid-body generalised mass about a reference point O, with the CG at r = cg_from_reference_m
/// from O (body axes, m) and the inertia tensor about the CG (kg m^2):
///   [ m 1        -m S(r)             ]
///   [ m S(r)     I_cg - m S(r) S(r)  ]     S(r) x = r x x
/// (Fossen ch. 3; the lower-right block is the parallel-axis inertia about O). Symmetric.
Matrix6d RigidBodyMassMatrix(double mass_kg, const Eigen::Matrix3d& inertia_about_cg_kg_m2,
                             const Eigen::Vector3d& cg_from_reference_m);

/// The same tensor expressed in frame B, where x_B = R_BA x_A: M_B = T M_A T^T with
/// T = diag(R_BA, R_BA), so that nu_B = T nu_A keeps T = 1/2 nu^T M nu unchanged. The reference
/// point does not move.
Matrix6d RotateTensor(const Matrix6d& M_A, const Eigen::Matrix3d& R_BA);

/// The same tensor about a new reference point Q at r_OQ from O (same axes, m). Exact rigid
/// transformation from the velocity transform v_O = v_Q + w x r_QO, i.e. nu_O = T nu_Q with
/// T = [1, S(r_OQ); 0, 1], and M_Q = T^T M_O T (kinetic energy is the same whichever point is
/// used). Shifting the CG matrix diag(m 1, I_cg) to a point at -r from the CG gives
/// RigidBodyMassMatrix(m, I_cg, r).
Matrix6d ShiftReferencePoint(const Matrix6d& M_O, const Eigen::Vector3d& r_OQ);

/// The velocity-dependent (gyroscopic) terms of Kirchhoff's equations, [w x P; w x H + v x P],
/// with P, H from M and nu as above; so that M nu' = [F; Mom] - KirchhoffCoupling(M, nu) for a
/// constant M. Units N and N m.
Vector6d KirchhoffCoupling(const Matrix6d& M, const Vector6d& nu);

/// The same terms from the generalised momentum [P; H] = M nu already formed (e.g. from a
/// diagonal M as M_diagonal .* nu, without the 6x6 product). Inline: the SM2 residual's hot path.
inline Vector6d KirchhoffCouplingFromImpulse(const Vector6d& impulse, const Vector6d& nu) {
  const Eigen::Vector3d p = impulse.head<3>(), h = impulse.tail<3>();
  const Eigen::Vector3d v = nu.head<3>(), w = nu.tail<3>();
  Vector6d out;
  out.head<3>() = w.cross(p);
  out.tail<3>() = w.cross(h) + v.cross(p);
  return out;
}

/// T = 1/2 nu^T M nu, in J: the kinetic energy of the body and, for added mass, of the fluid.
double KineticEnergy(const Matrix6d& M, const Vector6d& nu);

/// Munk moment on a body of revolution translating without rotation through ideal fluid, about
/// its added-mass centre in its axes (N m): -(v x (A11 v)), A11 = diag(a11, a22, a22), v the
/// velocity relative to the fluid in body axes (m/s). It is the w = 0 moment part of
/// -KirchhoffCoupling for the pure added-mass tensor. At angle of attack alpha in the x-z plane,
/// v = V (cos alpha, 0, sin alpha), its y component is (a22 - a11) V^2 sin alpha cos alpha:
/// it turns the body broadside to the flow, destabilising for a slender body (a22 > a11),
/// restoring for a flat one (a11 > a22, a disc-like canopy) (Newman ch. 4).
Eigen::Vector3d MunkMoment(const AxisymmetricAddedMass& a, const Eigen::Vector3d& v_C_m_s);

/// Lamb's inertia coefficients of a spheroid (ellipsoid of revolution) with semi-axis a along the
/// symmetry axis and b across it (Lamb ch. V and R&M 623; Newman ch. 4), for prolate (a > b) and
/// oblate (a < b) shapes:
///   axial       k1 = alpha0 / (2 - alpha0)        (added mass / displaced mass, along the axis)
///   transverse  k2 = beta0 / (2 - beta0)          (same, across the axis)
///   rotational  k' = (b^2 - a^2)^2 (alpha0 - beta0)
///                    / ((b^2 + a^2) (2 (b^2 - a^2) + (b^2 + a^2)(beta0 - alpha0)))
///                                                 (added / displaced-fluid moment of inertia,
///                                                  about a transverse axis)
/// with alpha0 = a b^2 Int_0^inf dl / ((a^2 + l)^(3/2) (b^2 + l)), beta0 = (2 - alpha0) / 2, in
/// closed form (s = 1 - b^2/a^2): prolate, e = sqrt(s),
///   alpha0 = 2 (1 - e^2) (artanh e - e) / e^3;
/// oblate, q = sqrt(-s) = sqrt(b^2/a^2 - 1), alpha0 = 2 (1 + q^2) (q - atan q) / q^3;
/// near the sphere (|s| < 0.1) by their power series in s, where the closed forms cancel.
/// Sphere: k1 = k2 = 1/2, k' = 0. Slender limit: k1 -> 0, k2 -> 1, k' -> 1. Thin-disc limit
/// (a -> 0): k1 m_f -> (8/3) rho b^3, k' I_f -> (16/45) rho b^5. Throws std::invalid_argument
/// unless both semi-axes are positive and finite.
struct SpheroidAddedMassCoefficients {
  double axial = 0;       ///< k1
  double transverse = 0;  ///< k2
  double rotational = 0;  ///< k'
};
SpheroidAddedMassCoefficients LambSpheroidCoefficients(double axial_semi_axis_m,
                                                       double transverse_semi_axis_m);

/// Added masses of that spheroid about its centre in fluid of density rho (kg/m^3):
/// axial = k1 m_f, normal = k2 m_f, rotational = k' I_f, with the displaced fluid's mass
/// m_f = rho 4/3 pi a b^2 and its moment of inertia about a transverse axis
/// I_f = m_f (a^2 + b^2) / 5.
AxisymmetricAddedMass SpheroidAddedMass(double axial_semi_axis_m, double transverse_semi_axis_m,
                                        double density_kg_m3);

}  // namespace parasim::physics
