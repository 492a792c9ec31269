#include "physics/added_mass.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>

namespace parasim::physics {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// Deterministic random draws, so that a failure reproduces.
class Draws {
 public:
  explicit Draws(unsigned seed) : engine_(seed) {}
  double Uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(engine_); }
  Vector3d Vector(double half_range) {
    return {Uniform(-half_range, half_range), Uniform(-half_range, half_range),
            Uniform(-half_range, half_range)};
  }
  Vector6d Nu() {
    Vector6d nu;
    nu << Vector(5), Vector(2);
    return nu;
  }
  Matrix3d Rotation() {
    Eigen::Quaterniond q{Uniform(-1, 1), Uniform(-1, 1), Uniform(-1, 1), Uniform(-1, 1)};
    return q.normalized().toRotationMatrix();
  }
  // A physical inertia tensor about the CG: R diag(principal) R^T, principal moments obeying the
  // triangle inequality.
  Matrix3d Inertia() {
    const Vector3d principal{Uniform(2, 3), Uniform(2, 3), Uniform(2, 3)};
    const Matrix3d r = Rotation();
    return r * principal.asDiagonal() * r.transpose();
  }

 private:
  std::mt19937 engine_;
};

double RelativeError(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected) {
  return (actual - expected).norm() / expected.norm();
}

// A generic, non-diagonal generalised mass about a reference point O: a rigid body with its CG
// offset from O plus a prolate spheroid's added mass whose centre is offset from O and whose
// axes are tilted from the body axes.
Matrix6d GenericMass(Draws& draws) {
  const Matrix6d rigid = RigidBodyMassMatrix(5.0, draws.Inertia(), draws.Vector(0.5));
  const Matrix6d added_about_centre = AddedMassTensor(SpheroidAddedMass(2.0, 1.0, 1.2));
  const Vector3d centre_from_o_m = draws.Vector(0.5);
  const Matrix6d added_about_o =
      ShiftReferencePoint(RotateTensor(added_about_centre, draws.Rotation()), -centre_from_o_m);
  return rigid + added_about_o;
}

// ---- 1. Kirchhoff's equations reduce to Newton-Euler for a rigid body -----------------------

TEST(KirchhoffTest, RigidBodyAboutOffsetPointIsNewtonEulerTransferredFromTheCg) {
  Draws draws(1);
  for (int trial = 0; trial < 20; ++trial) {
    const double m = draws.Uniform(1, 50);
    const Matrix3d inertia_cg = draws.Inertia();
    const Vector3d r = draws.Vector(2);  // CG from the reference point O
    const Vector6d nu = draws.Nu();
    const Vector3d v = nu.head<3>(), w = nu.tail<3>();

    // Newton-Euler at the CG with zero accelerations, transferred to O: the CG moves at
    // v_G = v + w x r, so F = m w x v_G and the moment about O is that about the CG plus r x F.
    const Vector3d force = m * w.cross(v + w.cross(r));
    const Vector3d moment_o = w.cross(inertia_cg * w) + r.cross(force);
    // The same, regrouped with the parallel-axis inertia I_O = I_cg + m (|r|^2 1 - r r^T).
    const Matrix3d inertia_o =
        inertia_cg + m * (r.squaredNorm() * Matrix3d::Identity() - r * r.transpose());
    const Vector3d moment_o_regrouped = r.cross(m * w.cross(v)) + w.cross(inertia_o * w);

    const Vector6d coupling = KirchhoffCoupling(RigidBodyMassMatrix(m, inertia_cg, r), nu);
    EXPECT_LT(RelativeError(coupling.head<3>(), force), 1e-13) << "trial " << trial;
    EXPECT_LT(RelativeError(coupling.tail<3>(), moment_o), 1e-13) << "trial " << trial;
    EXPECT_LT(RelativeError(coupling.tail<3>(), moment_o_regrouped), 1e-13) << "trial " << trial;
  }
}

TEST(KirchhoffTest, RigidBodyAboutTheCgIsEulersEquations) {
  Draws draws(2);
  const double m = 7.5;
  const Matrix3d inertia = draws.Inertia();
  const Vector6d nu = draws.Nu();
  const Vector3d v = nu.head<3>(), w = nu.tail<3>();
  const Vector6d coupling =
      KirchhoffCoupling(RigidBodyMassMatrix(m, inertia, Vector3d::Zero()), nu);
  EXPECT_LT(RelativeError(coupling.head<3>(), m * w.cross(v)), 1e-14);
  EXPECT_LT(RelativeError(coupling.tail<3>(), w.cross(inertia * w)), 1e-14);
}

TEST(KirchhoffTest, RigidBodyMatrixIsTheCgMatrixShiftedAndGivesTheImpulse) {
  Draws draws(3);
  const double m = 12.0;
  const Matrix3d inertia_cg = draws.Inertia();
  const Vector3d r = draws.Vector(1);
  Matrix6d at_cg = Matrix6d::Zero();
  at_cg.topLeftCorner<3, 3>() = m * Matrix3d::Identity();
  at_cg.bottomRightCorner<3, 3>() = inertia_cg;
  const Matrix6d rigid = RigidBodyMassMatrix(m, inertia_cg, r);
  // O lies at -r from the CG.
  EXPECT_LT(RelativeError(ShiftReferencePoint(at_cg, -r), rigid), 1e-14);
  EXPECT_LT(RelativeError(rigid, rigid.transpose()), 1e-16);

  // Impulse of the body: P = m v_G, H_O = I_cg w + r x m v_G.
  const Vector6d nu = draws.Nu();
  const Vector3d v_cg = nu.head<3>() + nu.tail<3>().cross(r);
  const Vector6d impulse = rigid * nu;
  EXPECT_LT(RelativeError(impulse.head<3>(), m * v_cg), 1e-14);
  EXPECT_LT(RelativeError(impulse.tail<3>(), inertia_cg * nu.tail<3>() + r.cross(m * v_cg)), 1e-14);
}

// ---- 2. Frame and reference-point transforms ----------------------------------------------

TEST(TensorTransformTest, RotationKeepsKineticEnergyAndRotatesTheImpulse) {
  Draws draws(4);
  for (int trial = 0; trial < 10; ++trial) {
    const Matrix6d m_a = GenericMass(draws);
    const Matrix3d r_ba = draws.Rotation();
    const Vector6d nu_a = draws.Nu();
    Vector6d nu_b;
    nu_b << r_ba * nu_a.head<3>(), r_ba * nu_a.tail<3>();
    const Matrix6d m_b = RotateTensor(m_a, r_ba);
    EXPECT_NEAR(KineticEnergy(m_b, nu_b), KineticEnergy(m_a, nu_a),
                1e-13 * KineticEnergy(m_a, nu_a));
    const Vector6d impulse_a = m_a * nu_a, impulse_b = m_b * nu_b;
    EXPECT_LT(RelativeError(impulse_b.head<3>(), r_ba * impulse_a.head<3>()), 1e-13);
    EXPECT_LT(RelativeError(impulse_b.tail<3>(), r_ba * impulse_a.tail<3>()), 1e-13);
  }
}

TEST(TensorTransformTest, ShiftKeepsKineticEnergyAndTransfersTheAngularImpulse) {
  Draws draws(5);
  for (int trial = 0; trial < 10; ++trial) {
    const Matrix6d m_o = GenericMass(draws);
    const Vector3d r_oq = draws.Vector(3);
    const Vector6d nu_o = draws.Nu();
    const Vector3d w = nu_o.tail<3>();
    Vector6d nu_q;
    nu_q << nu_o.head<3>() + w.cross(r_oq), w;  // velocity of the point Q of the body
    const Matrix6d m_q = ShiftReferencePoint(m_o, r_oq);
    EXPECT_NEAR(KineticEnergy(m_q, nu_q), KineticEnergy(m_o, nu_o),
                1e-13 * KineticEnergy(m_o, nu_o));
    // Same impulse; its moment about Q is H_Q = H_O + r_QO x P.
    const Vector6d impulse_o = m_o * nu_o, impulse_q = m_q * nu_q;
    EXPECT_LT(RelativeError(impulse_q.head<3>(), impulse_o.head<3>()), 1e-13);
    EXPECT_LT(RelativeError(impulse_q.tail<3>(),
                            impulse_o.tail<3>() - r_oq.cross(Vector3d(impulse_o.head<3>()))),
              1e-13);
    // There and back.
    EXPECT_LT(RelativeError(ShiftReferencePoint(m_q, -r_oq), m_o), 1e-14);
  }
}

TEST(TensorTransformTest, SphereIsIsotropicAndSpheroidAxisymmetric) {
  Draws draws(6);
  const Matrix6d sphere = AddedMassTensor(SpheroidAddedMass(0.8, 0.8, 1.225));
  const Matrix6d spheroid = AddedMassTensor(SpheroidAddedMass(0.6, 1.4, 1.225));
  for (int trial = 0; trial < 5; ++trial) {
    EXPECT_LT(RelativeError(RotateTensor(sphere, draws.Rotation()), sphere), 1e-15);
    const Matrix3d roll =
        Eigen::AngleAxisd(draws.Uniform(-M_PI, M_PI), Vector3d::UnitX()).toRotationMatrix();
    EXPECT_LT(RelativeError(RotateTensor(spheroid, roll), spheroid), 1e-15);
  }
  // Not isotropic: a pitch rotation does change the spheroid's tensor.
  const Matrix3d pitch = Eigen::AngleAxisd(0.3, Vector3d::UnitY()).toRotationMatrix();
  EXPECT_GT(RelativeError(RotateTensor(spheroid, pitch), spheroid), 1e-2);
}

// ---- 3. Munk moment ------------------------------------------------------------------------

// Angle of attack alpha = atan2(v_z, v_x) of the body-axis velocity; with the inertial velocity
// fixed, v_C' = -w x v_C, so alpha' = q (pitch rate): a positive pitching moment raises alpha.
double AlphaRate(const Vector3d& v, const Vector3d& w) {
  const Vector3d v_dot = -w.cross(v);
  return (v.x() * v_dot.z() - v.z() * v_dot.x()) / (v.x() * v.x() + v.z() * v.z());
}

TEST(MunkMomentTest, ProlateBodyIsTurnedBroadsideDestabilising) {
  const AxisymmetricAddedMass prolate = SpheroidAddedMass(3.0, 1.0, 1.225);
  ASSERT_GT(prolate.normal_kg, prolate.axial_kg);
  const double speed = 40.0, alpha = 0.05;
  const Vector3d v = speed * Vector3d(std::cos(alpha), 0, std::sin(alpha));
  const Vector3d munk = MunkMoment(prolate, v);
  EXPECT_GT(munk.y(), 0);
  EXPECT_NEAR(
      munk.y(),
      (prolate.normal_kg - prolate.axial_kg) * speed * speed * std::sin(alpha) * std::cos(alpha),
      1e-12 * std::abs(munk.y()));
  EXPECT_NEAR(munk.x(), 0, 1e-12);
  EXPECT_NEAR(munk.z(), 0, 1e-12);
  // The pitch rate it builds up (q' = M_y / I_yy > 0) increases alpha.
  EXPECT_GT(AlphaRate(v, Vector3d(0, 1e-3, 0)), 0);
}

TEST(MunkMomentTest, OblateCanopyIsRestoring) {
  const AxisymmetricAddedMass disc_like = SpheroidAddedMass(0.4, 1.0, 1.225);
  ASSERT_GT(disc_like.axial_kg, disc_like.normal_kg);
  const double speed = 40.0;
  for (double alpha : {0.05, -0.05, 0.3}) {
    const Vector3d v = speed * Vector3d(std::cos(alpha), 0, std::sin(alpha));
    const double m_y = MunkMoment(disc_like, v).y();
    EXPECT_LT(m_y * alpha, 0) << "alpha " << alpha;  // opposes the angle
    EXPECT_NEAR(m_y,
                (disc_like.normal_kg - disc_like.axial_kg) * speed * speed * std::sin(alpha) *
                    std::cos(alpha),
                1e-12 * std::abs(m_y));
  }
}

TEST(MunkMomentTest, IsTheMomentPartOfKirchhoffForPureTranslation) {
  Draws draws(7);
  const AxisymmetricAddedMass a{3.0, 11.0, 2.5};
  for (int trial = 0; trial < 10; ++trial) {
    Vector6d nu;
    nu << draws.Vector(30), Vector3d::Zero();
    const Vector6d coupling = KirchhoffCoupling(AddedMassTensor(a), nu);
    EXPECT_LT(RelativeError(MunkMoment(a, nu.head<3>()), -coupling.tail<3>()), 1e-14);
    EXPECT_LT(coupling.head<3>().norm(), 1e-12);  // no force from steady translation
  }
}

// ---- 4. Torque-free motion in ideal flow conserves Kirchhoff's integrals -----------------

struct Invariants {
  double energy_j, impulse_squared, impulse_dot_angular;
};

Invariants Evaluate(const Matrix6d& m, const Vector6d& nu) {
  const Vector6d impulse = m * nu;
  return {KineticEnergy(m, nu), impulse.head<3>().squaredNorm(),
          impulse.head<3>().dot(impulse.tail<3>())};
}

using Rate = std::function<Vector6d(const Vector6d&)>;

Vector6d Rk4Step(const Rate& f, const Vector6d& y, double h) {
  const Vector6d k1 = f(y), k2 = f(y + 0.5 * h * k1), k3 = f(y + 0.5 * h * k2), k4 = f(y + h * k3);
  return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

// Largest relative change of the three invariants over the run; P.H is scaled by |P| |H|.
double MaxDrift(const Matrix6d& m, const Rate& f, Vector6d nu, double step_s, double duration_s,
                bool euler) {
  const Invariants start = Evaluate(m, nu);
  const Vector6d impulse0 = m * nu;
  const double ph_scale = impulse0.head<3>().norm() * impulse0.tail<3>().norm();
  double drift = 0;
  const int steps = static_cast<int>(std::lround(duration_s / step_s));
  for (int i = 0; i < steps; ++i) {
    nu = euler ? Vector6d(nu + step_s * f(nu)) : Rk4Step(f, nu, step_s);
    const Invariants now = Evaluate(m, nu);
    drift = std::max({drift, std::abs(now.energy_j / start.energy_j - 1),
                      std::abs(now.impulse_squared / start.impulse_squared - 1),
                      std::abs(now.impulse_dot_angular - start.impulse_dot_angular) / ph_scale});
  }
  return drift;
}

TEST(IdealFlowTest, TorqueFreeMotionConservesEnergyImpulseAndImpulseMoment) {
  Draws draws(8);
  const Matrix6d m = GenericMass(draws);
  ASSERT_GT(RelativeError(m, Matrix6d(m.diagonal().asDiagonal())), 0.1);  // really coupled
  const Eigen::LDLT<Matrix6d> solve(m);
  const Rate kirchhoff = [&](const Vector6d& nu) -> Vector6d {
    return solve.solve(-KirchhoffCoupling(m, nu));
  };
  Vector6d nu0;
  nu0 << 3.0, 0.5, -0.8, 0.4, -0.7, 1.1;

  // The motion must not be trivial: the velocity changes by order one over the run.
  Vector6d nu = nu0;
  for (int i = 0; i < 20000; ++i) nu = Rk4Step(kirchhoff, nu, 1e-3);
  ASSERT_GT((nu - nu0).norm(), 0.3 * nu0.norm());

  // RK4 does not conserve the invariants exactly: its error is O(T w (w h)^4) with rates w of
  // order 1 rad/s, measured 6e-13 at h = 1 ms and 9e-12 at h = 2 ms (the factor 16 of a fourth-
  // order method, so truncation, not round-off). 1e-8 leaves a wide margin over both yet is far
  // below what a wrong coupling term or a first-order integrator gives (about 1 and 0.1, below).
  EXPECT_LT(MaxDrift(m, kirchhoff, nu0, 1e-3, 20.0, false), 1e-8);

  // Teeth: the same check fails for a first-order integrator ...
  EXPECT_GT(MaxDrift(m, kirchhoff, nu0, 1e-3, 20.0, true), 1e-4);
  // ... and for equations that drop the v x P term of the moment equation.
  const Rate without_v_cross_p = [&](const Vector6d& y) -> Vector6d {
    Vector6d coupling = KirchhoffCoupling(m, y);
    const Vector6d impulse = m * y;
    coupling.tail<3>() -= y.head<3>().cross(Vector3d(impulse.head<3>()));
    return solve.solve(-coupling);
  };
  EXPECT_GT(MaxDrift(m, without_v_cross_p, nu0, 1e-3, 20.0, false), 1e-3);
}

// ---- 5. Lamb's spheroid coefficients ------------------------------------------------------

// Lamb's defining integrals by composite Simpson on l = c^2 (1/(1 - x)^2 - 1), c = min(a, b),
// x in [0, 1), which maps the algebraic tail onto a smooth integrand; independent of the closed
// forms. 4000 intervals give about 1e-15.
double Quadrature(const std::function<double(double)>& integrand_of_l, double c) {
  const int n = 4000;
  const double h = 1.0 / n;
  double sum = 0;
  for (int i = 0; i < n; ++i) {  // x = 1 contributes zero
    const double x = i * h;
    const double l = c * c * (1 / ((1 - x) * (1 - x)) - 1);
    const double dl_dx = 2 * c * c / ((1 - x) * (1 - x) * (1 - x));
    sum += (i == 0 ? 1 : (i % 2 ? 4 : 2)) * integrand_of_l(l) * dl_dx;
  }
  return sum * h / 3;
}

SpheroidAddedMassCoefficients ByQuadrature(double a, double b) {
  const double c = std::min(a, b);
  const double alpha0 =
      a * b * b *
      Quadrature([&](double l) { return 1 / (std::pow(a * a + l, 1.5) * (b * b + l)); }, c);
  const double beta0 =
      a * b * b *
      Quadrature([&](double l) { return 1 / (std::sqrt(a * a + l) * (b * b + l) * (b * b + l)); },
                 c);
  const double a2 = a * a, b2 = b * b;
  return {alpha0 / (2 - alpha0), beta0 / (2 - beta0),
          (b2 - a2) * (b2 - a2) * (alpha0 - beta0) /
              ((b2 + a2) * (2 * (b2 - a2) + (b2 + a2) * (beta0 - alpha0)))};
}

TEST(LambSpheroidTest, Sphere) {
  const SpheroidAddedMassCoefficients k = LambSpheroidCoefficients(0.7, 0.7);
  EXPECT_NEAR(k.axial, 0.5, 1e-15);
  EXPECT_NEAR(k.transverse, 0.5, 1e-15);
  EXPECT_NEAR(k.rotational, 0.0, 1e-15);
  // Added mass of a sphere: half the displaced fluid, 2/3 pi rho R^3.
  const AxisymmetricAddedMass m = SpheroidAddedMass(0.7, 0.7, 1000.0);
  EXPECT_NEAR(m.axial_kg, 2.0 / 3.0 * M_PI * 1000.0 * std::pow(0.7, 3), 1e-10);
}

TEST(LambSpheroidTest, ClosedFormsMatchTheDefiningIntegrals) {
  // Prolate and oblate, on both sides of the switch between series and closed forms (|s| = 0.1).
  for (double ratio : {20.0, 3.99, 2.0, 1.2, 1.0540925, 1.0540926, 1.03, 0.97, 0.953462589,
                       0.953462590, 0.8, 0.5, 0.2, 0.05}) {
    const SpheroidAddedMassCoefficients k = LambSpheroidCoefficients(ratio * 1.3, 1.3);
    const SpheroidAddedMassCoefficients q = ByQuadrature(ratio * 1.3, 1.3);
    EXPECT_NEAR(k.axial, q.axial, 1e-10 * q.axial) << "a/b " << ratio;
    EXPECT_NEAR(k.transverse, q.transverse, 1e-10 * q.transverse) << "a/b " << ratio;
    // k' -> 0 like (a/b - 1)^2 near the sphere, where the quadrature formula itself cancels.
    EXPECT_NEAR(k.rotational, q.rotational, 1e-8 * q.rotational + 1e-12) << "a/b " << ratio;
  }
}

TEST(LambSpheroidTest, ProlateMatchesLambsTable) {
  // Lamb, "The Inertia-Coefficients of an Ellipsoid Moving in Fluid" (R&M 623, 1918), table for
  // the prolate spheroid (length/breadth c/a, as printed): k1 end-on, k2 broadside, k' rotation.
  // The table has three decimals and was computed by hand; the closed forms agree with every
  // entry to within 1.3e-3, hence the tolerance of 1.5e-3.
  struct Entry {
    double ratio, k;
  };
  for (const Entry& e :
       {Entry{1.50, 0.305}, Entry{2.00, 0.209}, Entry{2.51, 0.156}, Entry{2.99, 0.122},
        Entry{3.99, 0.082}, Entry{4.99, 0.059}, Entry{6.01, 0.045}, Entry{6.97, 0.036},
        Entry{8.01, 0.029}, Entry{9.02, 0.024}, Entry{9.97, 0.021}}) {
    EXPECT_NEAR(LambSpheroidCoefficients(e.ratio, 1).axial, e.k, 1.5e-3) << e.ratio;
  }
  for (const Entry& e : {Entry{3.99, 0.860}, Entry{9.02, 0.954}}) {
    EXPECT_NEAR(LambSpheroidCoefficients(e.ratio, 1).transverse, e.k, 1.5e-3) << e.ratio;
  }
  for (const Entry& e : {Entry{1.50, 0.094}, Entry{2.51, 0.367}, Entry{2.99, 0.465},
                         Entry{6.97, 0.805}, Entry{9.02, 0.865}}) {
    EXPECT_NEAR(LambSpheroidCoefficients(e.ratio, 1).rotational, e.k, 1.5e-3) << e.ratio;
  }
  // a/b = 2 to three decimals from the closed forms (Lamb prints 0.209, 0.702, 0.240).
  const SpheroidAddedMassCoefficients two = LambSpheroidCoefficients(2, 1);
  EXPECT_NEAR(two.axial, 0.210, 5e-4);
  EXPECT_NEAR(two.transverse, 0.704, 5e-4);
  EXPECT_NEAR(two.rotational, 0.239, 5e-4);
}

TEST(LambSpheroidTest, SlenderLimit) {
  const SpheroidAddedMassCoefficients k = LambSpheroidCoefficients(1000, 1);
  EXPECT_LT(k.axial, 1e-4);  // ~ (b/a)^2 ln(2a/b)
  EXPECT_NEAR(k.transverse, 1, 1e-4);
  EXPECT_NEAR(k.rotational, 1, 1e-4);
}

TEST(LambSpheroidTest, ThinDiscLimit) {
  // Disc of radius b moving broadside: (8/3) rho b^3 (Lamb, Hydrodynamics, ch. V); turning about a
  // diameter: (16/45) rho b^5 (Newman, Marine Hydrodynamics, ch. 4). The spheroid's corrections
  // are O(a/b).
  const double b = 1.7, rho = 1.1;
  for (double thickness : {1e-4, 1e-7}) {
    const AxisymmetricAddedMass m = SpheroidAddedMass(thickness * b, b, rho);
    EXPECT_NEAR(m.axial_kg / (8.0 / 3.0 * rho * std::pow(b, 3)), 1, 2 * thickness);
    EXPECT_NEAR(m.rotational_kg_m2 / (16.0 / 45.0 * rho * std::pow(b, 5)), 1, 2 * thickness);
    EXPECT_LT(m.normal_kg, 4 * thickness * rho * std::pow(b, 3));  // edgewise: vanishes
  }
}

TEST(LambSpheroidTest, RejectsDegenerateSemiAxes) {
  EXPECT_THROW(LambSpheroidCoefficients(0, 1), std::invalid_argument);
  EXPECT_THROW(LambSpheroidCoefficients(1, -1), std::invalid_argument);
  EXPECT_THROW(LambSpheroidCoefficients(std::nan(""), 1), std::invalid_argument);
}

}  // namespace
}  // namespace parasim::physics
