#include "physics/suspension_torsion.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

namespace parasim::physics {
namespace {

const Eigen::Vector3d kAxis = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();

Eigen::Vector3d Rotated(const Eigen::Vector3d& v, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, kAxis) * v;
}

TEST(SuspensionTorsionTest, TwistIsTheAngleFromThePayloadsAxisToTheCanopysAboutTheRiser) {
  // Reference axes not normal to the riser axis: only their projections count.
  const Eigen::Vector3d payload_y = kAxis.unitOrthogonal() + 0.4 * kAxis;
  for (double angle_deg : {-170.0, -30.0, 0.0, 12.0, 95.0}) {
    const double angle = angle_deg * M_PI / 180;
    const SuspensionTwist t =
        SuspensionTwistMoment(kAxis, Rotated(payload_y, angle), payload_y, Eigen::Vector3d::Zero(),
                              Eigen::Vector3d::Zero(), 100.0, 0.0);
    EXPECT_NEAR(t.sin_twist, std::sin(angle), 1e-12) << angle_deg;
    EXPECT_NEAR(t.cos_twist, std::cos(angle), 1e-12) << angle_deg;
    // The spring turns the canopy back towards the payload.
    EXPECT_NEAR(t.moment_on_canopy_E_Nm.dot(kAxis), -100.0 * std::sin(angle), 1e-10);
    EXPECT_NEAR(t.moment_on_canopy_E_Nm.cross(kAxis).norm(), 0.0, 1e-12);
  }
  // The rate: the canopy turning about the axis faster than the payload; across-axis rates do not
  // twist the suspension.
  const Eigen::Vector3d across = kAxis.unitOrthogonal();
  const SuspensionTwist t = SuspensionTwistMoment(kAxis, across, across, 2.0 * kAxis + 5.0 * across,
                                                  0.5 * kAxis, 0.0, 10.0);
  EXPECT_NEAR(t.twist_rate_rad_s, 1.5, 1e-12);
  EXPECT_NEAR(t.moment_on_canopy_E_Nm.dot(kAxis), -15.0, 1e-12);
}

// Two bodies that turn about the common riser axis only (inertias I_c, I_p about it), coupled by
// the torsion alone: the relative twist obeys I_eff theta'' = -(k sin theta + c theta'), I_eff =
// I_c I_p / (I_c + I_p), a damped oscillator at sqrt(k / I_eff) for small theta. Integrated with
// classical Runge-Kutta on the attitudes' reference axes.
struct TwoBodies {
  double angle_c = 0, angle_p = 0, rate_c = 0, rate_p = 0;
};

TEST(SuspensionTorsionTest, AnInitialTwistDecaysAsTheDampedOscillatorOfTheTwoInertias) {
  const double I_c = 8000, I_p = 2000, k = 500, c = 60;
  const double I_eff = I_c * I_p / (I_c + I_p);
  const double omega_n = std::sqrt(k / I_eff), zeta = c / (2 * std::sqrt(k * I_eff));
  const double omega_d = omega_n * std::sqrt(1 - zeta * zeta);
  const Eigen::Vector3d y0 = kAxis.unitOrthogonal();
  auto derivative = [&](const TwoBodies& s) {
    const SuspensionTwist t =
        SuspensionTwistMoment(kAxis, Rotated(y0, s.angle_c), Rotated(y0, s.angle_p),
                              s.rate_c * kAxis, s.rate_p * kAxis, k, c);
    const double m = t.moment_on_canopy_E_Nm.dot(kAxis);
    return TwoBodies{s.rate_c, s.rate_p, m / I_c, -m / I_p};
  };
  auto axpy = [](const TwoBodies& s, double h, const TwoBodies& d) {
    return TwoBodies{s.angle_c + h * d.angle_c, s.angle_p + h * d.angle_p, s.rate_c + h * d.rate_c,
                     s.rate_p + h * d.rate_p};
  };
  auto energy = [&](const TwoBodies& s) {
    return 0.5 * I_c * s.rate_c * s.rate_c + 0.5 * I_p * s.rate_p * s.rate_p +
           k * (1 - std::cos(s.angle_c - s.angle_p));
  };
  TwoBodies s{0.1, 0, 0, 0};  // 0.1 rad of twist, at rest
  const double h = 1e-3;
  double previous_energy = energy(s), previous_twist = 0.1, t = 0;
  std::vector<double> upward_crossings_s;
  for (int step = 0; step < 60000; ++step) {
    const TwoBodies k1 = derivative(s);
    const TwoBodies k2 = derivative(axpy(s, h / 2, k1));
    const TwoBodies k3 = derivative(axpy(s, h / 2, k2));
    const TwoBodies k4 = derivative(axpy(s, h, k3));
    s = TwoBodies{s.angle_c + h / 6 * (k1.angle_c + 2 * k2.angle_c + 2 * k3.angle_c + k4.angle_c),
                  s.angle_p + h / 6 * (k1.angle_p + 2 * k2.angle_p + 2 * k3.angle_p + k4.angle_p),
                  s.rate_c + h / 6 * (k1.rate_c + 2 * k2.rate_c + 2 * k3.rate_c + k4.rate_c),
                  s.rate_p + h / 6 * (k1.rate_p + 2 * k2.rate_p + 2 * k3.rate_p + k4.rate_p)};
    t += h;
    const double e = energy(s);
    ASSERT_LE(e, previous_energy * (1 + 1e-12)) << "t = " << t;
    previous_energy = e;
    // The pair's angular momentum about the axis stays zero: the moments are equal and opposite.
    ASSERT_NEAR(I_c * s.rate_c + I_p * s.rate_p, 0.0, 1e-9);
    const double twist = s.angle_c - s.angle_p;
    if (previous_twist < 0 && twist >= 0) upward_crossings_s.push_back(t);
    previous_twist = twist;
  }
  // The damped period (the sin nonlinearity at 0.1 rad shifts it by 0.06 %).
  ASSERT_GE(upward_crossings_s.size(), 3u);
  const double period_s = upward_crossings_s[2] - upward_crossings_s[1];
  EXPECT_NEAR(period_s, 2 * M_PI / omega_d, 2e-3 * period_s);
  // The envelope decays as exp(-zeta omega_n t): the energy by exp(-2 zeta omega_n t).
  EXPECT_NEAR(std::log(energy(s) / (k * (1 - std::cos(0.1)))), -2 * zeta * omega_n * t,
              0.05 * 2 * zeta * omega_n * t);
}

TEST(SuspensionTorsionTest, WithoutDampingTheEnergyOfTheTwistIsKept) {
  const double I_c = 3000, I_p = 1500, k = 200;
  const Eigen::Vector3d y0 = kAxis.unitOrthogonal();
  double angle_c = 0.5, angle_p = 0, rate_c = 0, rate_p = 0;
  const double e0 = k * (1 - std::cos(0.5));
  const double h = 1e-3;
  for (int step = 0; step < 20000; ++step) {  // semi-implicit Euler (symplectic)
    const SuspensionTwist t = SuspensionTwistMoment(
        kAxis, Rotated(y0, angle_c), Rotated(y0, angle_p), rate_c * kAxis, rate_p * kAxis, k, 0);
    const double m = t.moment_on_canopy_E_Nm.dot(kAxis);
    rate_c += h * m / I_c;
    rate_p -= h * m / I_p;
    angle_c += h * rate_c;
    angle_p += h * rate_p;
  }
  const double e = 0.5 * I_c * rate_c * rate_c + 0.5 * I_p * rate_p * rate_p +
                   k * (1 - std::cos(angle_c - angle_p));
  EXPECT_NEAR(e, e0, 1e-3 * e0);
}

// The tension-induced stiffness against an independent construction: N taut threads at radius r
// from a ring to a ring a length L above it, the top ring turned by a small theta about the axis.
// Each thread's tension has the axial component T / N; its tangential component gives the moment.
TEST(SuspensionTorsionTest, TensionStiffnessIsThatOfAMultifilarSuspension) {
  const int n = 6;
  const double r = 0.04, L = 25, T = 25e3, theta = 1e-4;
  double moment = 0;
  for (int i = 0; i < n; ++i) {
    const double phi = 2 * M_PI * i / n;
    const Eigen::Vector3d bottom(r * std::cos(phi), r * std::sin(phi), 0);
    const Eigen::Vector3d top(r * std::cos(phi + theta), r * std::sin(phi + theta), L);
    const Eigen::Vector3d along = (bottom - top).normalized();
    const Eigen::Vector3d force_on_top = (T / n) / (-along[2]) * along;  // towards the bottom
    moment += top.cross(force_on_top)[2];
  }
  // Threads on a ring have the radius of gyration r.
  EXPECT_NEAR(-moment / theta, TensionTorsionalStiffnessN_m_rad(T, r, L), 1e-3 * T * r * r / L);
}

}  // namespace
}  // namespace parasim::physics
