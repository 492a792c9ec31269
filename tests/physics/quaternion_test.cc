#include "physics/quaternion.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace parasim::physics {
namespace {

// Hamilton product a * b, scalar first.
Quaternion Multiply(const Quaternion& a, const Quaternion& b) {
  return Quaternion(a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                    a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                    a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                    a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]);
}

Quaternion Rk4(Quaternion e, const Eigen::Vector3d& w, double gain, double t_end, int steps) {
  const double h = t_end / steps;
  for (int i = 0; i < steps; ++i) {
    const Quaternion k1 = QuaternionRate(e, w, gain);
    const Quaternion k2 = QuaternionRate(e + h / 2 * k1, w, gain);
    const Quaternion k3 = QuaternionRate(e + h / 2 * k2, w, gain);
    const Quaternion k4 = QuaternionRate(e + h * k3, w, gain);
    e += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return e;
}

TEST(QuaternionTest, ConstantBodyRateMatchesClosedForm) {
  // With constant body rates w, e(t) = e(0) * (cos(|w| t / 2), sin(|w| t / 2) w / |w|).
  const Eigen::Vector3d w(0.3, -0.7, 1.1);
  const Quaternion e0 = QuaternionFromEuler(0.2, -0.4, 1.3);
  const double t = 5.0;
  const double angle = w.norm() * t;
  Quaternion increment;
  increment << std::cos(angle / 2), std::sin(angle / 2) * w.normalized();
  const Quaternion exact = Multiply(e0, increment);
  const Quaternion integrated = Rk4(e0, w, 0.0, t, 2000);
  EXPECT_LT((integrated - exact).norm(), 1e-11);
}

TEST(QuaternionTest, BodyRateRotatesTheBodyAboutItsOwnAxis) {
  // A pure yaw rate r from level flight heading north turns the nose east: yaw = r t.
  const Quaternion e = Rk4(QuaternionFromEuler(0, 0, 0), Eigen::Vector3d(0, 0, 0.5), 0, 1.0, 500);
  const Eigen::Vector3d euler = EulerFromQuaternion(e);
  EXPECT_NEAR(euler[2], 0.5, 1e-10);
  EXPECT_NEAR(euler[0], 0.0, 1e-10);
  EXPECT_NEAR(euler[1], 0.0, 1e-10);
}

TEST(QuaternionTest, NormStabilisationPullsTheNormBackWithoutTurning) {
  const Eigen::Vector3d w(0.1, 0.2, 0.3);
  const Quaternion e0 = QuaternionFromEuler(0.1, 0.2, 0.3);
  const Quaternion reference = Rk4(e0, w, 0.0, 10.0, 4000);
  const Quaternion perturbed = Rk4(1.05 * e0, w, 2.0, 10.0, 4000);
  EXPECT_NEAR(perturbed.norm(), 1.0, 1e-8);
  EXPECT_LT((perturbed.normalized() - reference.normalized()).norm(), 1e-8);
}

TEST(QuaternionTest, DirectionCosinesAreARotationAndMatchEuler) {
  const double roll = 0.4, pitch = -0.9, yaw = 2.2;
  const Eigen::Matrix3d c = EarthToBody(QuaternionFromEuler(roll, pitch, yaw));
  EXPECT_LT((c * c.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  EXPECT_NEAR(c.determinant(), 1.0, 1e-14);
  // C_BE = R_x(roll) R_y(pitch) R_z(yaw) as passive rotations (3-2-1).
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(-roll, Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()))
                                       .toRotationMatrix();
  EXPECT_LT((c - expected).norm(), 1e-14);
  const Eigen::Vector3d euler = EulerFromQuaternion(QuaternionFromEuler(roll, pitch, yaw));
  EXPECT_NEAR(euler[0], roll, 1e-12);
  EXPECT_NEAR(euler[1], pitch, 1e-12);
  EXPECT_NEAR(euler[2], yaw, 1e-12);
}

TEST(QuaternionTest, GravityPointsAlongBodyXWhenTheNoseIsDown) {
  const Eigen::Matrix3d c = EarthToBody(QuaternionFromEuler(0, -M_PI / 2, 0));
  const Eigen::Vector3d g_B = c * Eigen::Vector3d(0, 0, 1);
  EXPECT_NEAR(g_B[0], 1.0, 1e-14);
}

TEST(QuaternionTest, NormalisingDirectionCosinesAreThoseOfTheUnitQuaternion) {
  // C(q / |q|) = C(q) / |q|^2 for a quaternion off the unit norm by any factor.
  const Quaternion unit = QuaternionFromEuler(0.7, -0.4, 2.9);
  for (double scale : {1.0, 1.0 + 1e-9, 0.97, 3.5, 1e-3}) {
    SCOPED_TRACE(scale);
    const Eigen::Matrix3d expected = EarthToBody(unit);
    const Eigen::Matrix3d got = EarthToBodyNormalised(scale * unit);
    EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 4e-16);
    EXPECT_LT((got * got.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  }
  // Not merely a scaled matrix: the unnormalised quaternion's own C is off by |q|^2.
  EXPECT_GT((EarthToBody(0.97 * unit) - EarthToBody(unit)).cwiseAbs().maxCoeff(), 1e-2);
}

}  // namespace
}  // namespace parasim::physics
