#include "physics/added_mass.h"

#include <Eigen/Geometry>  // cross(); Core only declares it
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace parasim::physics {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d s;
  s << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return s;
}

// The spheroid's integrals in terms of s = 1 - b^2/a^2 (s = e^2 > 0 prolate, s < 0 oblate):
// alpha0, 2 - alpha0 (computed without cancellation in the thin-disc limit) and
// d = (beta0 - alpha0) / s, which stays finite at the sphere.
struct SpheroidIntegrals {
  double alpha0 = 2.0 / 3.0;
  double two_minus_alpha0 = 4.0 / 3.0;
  double d = 0.4;
};

SpheroidIntegrals Integrals(double s) {
  SpheroidIntegrals out;
  if (std::abs(s) < 0.1) {
    // alpha0 = 2 (1 - s) f(s), f(s) = sum_n s^n / (2n + 3) = 1/3 + s h(s), h = sum_n s^n / (2n + 5)
    // (the Taylor series of (artanh e - e) / e^3 in s = e^2); 24 terms reach 1e-24 at |s| = 0.1.
    double h = 0, s_n = 1;
    for (int n = 0; n < 24; ++n, s_n *= s) h += s_n / (2 * n + 5);
    out.alpha0 = 2 * (1 - s) * (1.0 / 3.0 + s * h);
    out.two_minus_alpha0 = 2 - out.alpha0;
    out.d = 1 - 3 * (1 - s) * h;  // beta0 - alpha0 = 1 - 3/2 alpha0 = s (1 - 3 (1 - s) h)
    return out;
  }
  if (s > 0) {
    const double e = std::sqrt(s);
    out.alpha0 = 2 * (1 - s) * (std::atanh(e) - e) / (e * e * e);
    out.two_minus_alpha0 = 2 - out.alpha0;
  } else {
    const double q2 = -s, q = std::sqrt(q2), q3 = q2 * q, atan_q = std::atan(q);
    out.alpha0 = 2 * (1 + q2) * (q - atan_q) / q3;
    out.two_minus_alpha0 = 2 * ((1 + q2) * atan_q - q) / q3;
  }
  const double beta0 = out.two_minus_alpha0 / 2;
  out.d = (beta0 - out.alpha0) / s;
  return out;
}

}  // namespace

Matrix6d AddedMassTensor(const AxisymmetricAddedMass& a) {
  Vector6d diagonal;
  diagonal << a.axial_kg, a.normal_kg, a.normal_kg, 0, a.rotational_kg_m2, a.rotational_kg_m2;
  return diagonal.asDiagonal();
}

Matrix6d RigidBodyMassMatrix(double mass_kg, const Eigen::Matrix3d& inertia_about_cg_kg_m2,
                             const Eigen::Vector3d& cg_from_reference_m) {
  const Eigen::Matrix3d s = Skew(cg_from_reference_m);
  Matrix6d m;
  m.topLeftCorner<3, 3>() = mass_kg * Eigen::Matrix3d::Identity();
  m.topRightCorner<3, 3>() = -mass_kg * s;
  m.bottomLeftCorner<3, 3>() = mass_kg * s;
  m.bottomRightCorner<3, 3>() = inertia_about_cg_kg_m2 - mass_kg * s * s;
  return m;
}

Matrix6d RotateTensor(const Matrix6d& M_A, const Eigen::Matrix3d& R_BA) {
  Matrix6d t = Matrix6d::Zero();
  t.topLeftCorner<3, 3>() = R_BA;
  t.bottomRightCorner<3, 3>() = R_BA;
  return t * M_A * t.transpose();
}

Matrix6d ShiftReferencePoint(const Matrix6d& M_O, const Eigen::Vector3d& r_OQ) {
  Matrix6d t = Matrix6d::Identity();
  t.topRightCorner<3, 3>() = Skew(r_OQ);  // v_O = v_Q + r_OQ x w
  return t.transpose() * M_O * t;
}

Vector6d KirchhoffCoupling(const Matrix6d& M, const Vector6d& nu) {
  return KirchhoffCouplingFromImpulse(M * nu, nu);
}

double KineticEnergy(const Matrix6d& M, const Vector6d& nu) { return 0.5 * nu.dot(M * nu); }

Eigen::Vector3d MunkMoment(const AxisymmetricAddedMass& a, const Eigen::Vector3d& v_C_m_s) {
  const Eigen::Vector3d p(a.axial_kg * v_C_m_s.x(), a.normal_kg * v_C_m_s.y(),
                          a.normal_kg * v_C_m_s.z());
  return -v_C_m_s.cross(p);
}

SpheroidAddedMassCoefficients LambSpheroidCoefficients(double axial_semi_axis_m,
                                                       double transverse_semi_axis_m) {
  const double a = axial_semi_axis_m, b = transverse_semi_axis_m;
  if (!(a > 0 && b > 0 && std::isfinite(a) && std::isfinite(b))) {
    std::ostringstream message;
    message << "LambSpheroidCoefficients: semi-axes must be positive and finite, got axial " << a
            << " m and transverse " << b << " m; give the spheroid's half-length along its axis "
            << "and its radius";
    throw std::invalid_argument(message.str());
  }
  const double s = 1 - (b / a) * (b / a);
  const SpheroidIntegrals i = Integrals(s);
  const double beta0 = i.two_minus_alpha0 / 2;
  SpheroidAddedMassCoefficients k;
  k.axial = i.alpha0 / i.two_minus_alpha0;
  k.transverse = beta0 / (2 - beta0);
  // Lamb's k' divided through by a^4 s: with b^2 - a^2 = -a^2 s and beta0 - alpha0 = s d,
  // k' = s^2 d / ((2 - s)(2 - (2 - s) d)), finite and -> 0 at the sphere.
  k.rotational = s * s * i.d / ((2 - s) * (2 - (2 - s) * i.d));
  return k;
}

AxisymmetricAddedMass SpheroidAddedMass(double axial_semi_axis_m, double transverse_semi_axis_m,
                                        double density_kg_m3) {
  const double a = axial_semi_axis_m, b = transverse_semi_axis_m;
  const SpheroidAddedMassCoefficients k = LambSpheroidCoefficients(a, b);
  const double fluid_mass_kg = density_kg_m3 * 4.0 / 3.0 * M_PI * a * b * b;
  const double fluid_inertia_kg_m2 = fluid_mass_kg * (a * a + b * b) / 5.0;
  return {k.axial * fluid_mass_kg, k.transverse * fluid_mass_kg,
          k.rotational * fluid_inertia_kg_m2};
}

}  // namespace parasim::physics
