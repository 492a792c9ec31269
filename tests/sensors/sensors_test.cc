// The sensor models (server/sensors/sensors.h) against closed forms: an IMU at rest in gravity,
// the lever arm of a pure rotation, the noise's statistics, exact saturation and quantisation,
// the barometer's lag and the standard atmosphere's inversion.
#include "sensors/sensors.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <vector>

#include "physics/atmosphere.h"

namespace parasim::sensors {
namespace {

constexpr double kG = 9.80665;
constexpr double kPi = 3.14159265358979323846;

// NED to body for a 3-2-1 rotation (yaw psi, pitch theta, roll phi).
Eigen::Matrix3d EarthToBody(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix()
      .transpose();
}

ImuParameters PerfectImu() {
  ImuParameters p;
  p.rate_hz = 400;
  return p;
}

TEST(ImuTest, AtRestInGravityTheAccelerometersReadPlusGUp) {
  const Eigen::Vector3d g_E(0, 0, kG);
  // Level: z down reads -g (the support's push, up).
  RigidBodyMotion level;
  level.specific_force_B_m_s2 = SpecificForce(Eigen::Matrix3d::Identity(), {0, 0, 0}, g_E);
  ImuParameters p = PerfectImu();
  ImuState s = InitialImuState(p);
  ImuReading r = SampleImu(p, &s, level, Eigen::Vector3d::Zero(), 0);
  EXPECT_DOUBLE_EQ(r.specific_force_S_m_s2.x(), 0);
  EXPECT_DOUBLE_EQ(r.specific_force_S_m_s2.y(), 0);
  EXPECT_DOUBLE_EQ(r.specific_force_S_m_s2.z(), -kG);
  // Pitched up 30 deg, rolled 20 deg: the up vector in body axes is
  // (sin theta, -sin phi cos theta, -cos phi cos theta) times g.
  const double theta = 30 * kPi / 180, phi = 20 * kPi / 180;
  RigidBodyMotion tilted;
  tilted.specific_force_B_m_s2 = SpecificForce(EarthToBody(phi, theta, 0.7), {0, 0, 0}, g_E);
  s = InitialImuState(p);
  r = SampleImu(p, &s, tilted, Eigen::Vector3d::Zero(), 0);
  EXPECT_NEAR(r.specific_force_S_m_s2.x(), kG * std::sin(theta), 1e-12);
  EXPECT_NEAR(r.specific_force_S_m_s2.y(), -kG * std::sin(phi) * std::cos(theta), 1e-12);
  EXPECT_NEAR(r.specific_force_S_m_s2.z(), -kG * std::cos(phi) * std::cos(theta), 1e-12);
  EXPECT_NEAR(r.specific_force_S_m_s2.norm(), kG, 1e-12);
  // A sensor mounted upside down (rolled 180 deg in the body) reads +g on its own z.
  p.C_SB = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix().transpose();
  s = InitialImuState(p);
  r = SampleImu(p, &s, level, Eigen::Vector3d::Zero(), 0);
  EXPECT_NEAR(r.specific_force_S_m_s2.z(), kG, 1e-12);
  EXPECT_FALSE(r.saturated);
}

TEST(ImuTest, APureRotationGivesTheLeverArmsCentripetalAndTangentialTerms) {
  // Spin about body z at w, a sensor at r = (d, 0, 0) from the CG: centripetal w^2 d towards
  // the axis (-x); with an angular acceleration alpha about z, the tangential alpha d along +y.
  const double w = 3.0, alpha = 2.0, d = 1.5;
  RigidBodyMotion m;
  m.angular_rate_B_rad_s = {0, 0, w};
  m.angular_acceleration_B_rad_s2 = {0, 0, alpha};
  ImuParameters p = PerfectImu();
  const Eigen::Vector3d cg(0.8, 0, 0.1);
  p.position_B_m = cg + Eigen::Vector3d(d, 0, 0);
  ImuState s = InitialImuState(p);
  const ImuReading r = SampleImu(p, &s, m, cg, 0);
  EXPECT_NEAR(r.specific_force_S_m_s2.x(), -w * w * d, 1e-12);
  EXPECT_NEAR(r.specific_force_S_m_s2.y(), alpha * d, 1e-12);
  EXPECT_NEAR(r.specific_force_S_m_s2.z(), 0, 1e-12);
  EXPECT_NEAR(r.angular_rate_S_rad_s.z(), w, 1e-12);
  // At the CG itself no lever-arm term.
  p.position_B_m = cg;
  s = InitialImuState(p);
  EXPECT_NEAR(SampleImu(p, &s, m, cg, 0).specific_force_S_m_s2.norm(), 0, 1e-12);
}

TEST(ImuTest, ScaleFactorMisalignmentAndBiasAreTheLinearModel) {
  TriadErrors e;
  e.scale_factor = {0.01, -0.02, 0.0};
  e.misalignment_rad = {0.0, 0.0, 0.001};  // about z: x picks up -0.001 y, y picks up +0.001 x
  e.bias = {0.1, 0.2, 0.3};
  Eigen::Vector3d bias = e.bias;
  physics::NormalGenerator noise(3);
  bool saturated = false;
  const Eigen::Vector3d u(1, 2, 3);
  const Eigen::Vector3d y = MeasureTriad(e, 100, &bias, &noise, u, 0.01, &saturated);
  EXPECT_NEAR(y.x(), 1.01 - 0.001 * 2 + 0.1, 1e-15);
  EXPECT_NEAR(y.y(), 2 * 0.98 + 0.001 * 1 + 0.2, 1e-15);
  EXPECT_NEAR(y.z(), 3 + 0.3, 1e-15);
}

TEST(ImuTest, WhiteNoiseHasZeroMeanAndTheDensitysSigma) {
  TriadErrors e;
  e.noise_density = 0.002;  // m/s^2/sqrt(Hz)
  const double rate = 400;
  const double sigma = e.noise_density * std::sqrt(rate);
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  physics::NormalGenerator noise(42);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    const double x =
        MeasureTriad(e, rate, &bias, &noise, Eigen::Vector3d::Zero(), 1 / rate, nullptr).x();
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // Standard error of the mean sigma / sqrt(n); of the sigma about sigma / sqrt(2 n): 5 of each.
  EXPECT_NEAR(mean, 0, 5 * sigma / std::sqrt(n));
  EXPECT_NEAR(sd, sigma, 5 * sigma / std::sqrt(2.0 * n));
}

TEST(ImuTest, BiasRandomWalkGrowsAsKSqrtT) {
  // Over T the bias of a walk of density K spreads to K sqrt(T): over many seeded runs.
  TriadErrors e;
  e.bias_random_walk = 0.01;
  const double rate = 100, T = 10;
  const int runs = 4000;
  double sum2 = 0;
  for (int run = 0; run < runs; ++run) {
    Eigen::Vector3d bias = Eigen::Vector3d::Zero();
    physics::NormalGenerator noise(1000 + run);
    for (int k = 0; k < static_cast<int>(T * rate); ++k) {
      MeasureTriad(e, rate, &bias, &noise, Eigen::Vector3d::Zero(), 1 / rate, nullptr);
    }
    sum2 += bias.x() * bias.x();
  }
  const double expected = e.bias_random_walk * std::sqrt(T);
  EXPECT_NEAR(std::sqrt(sum2 / runs), expected, 5 * expected / std::sqrt(2.0 * runs));
}

TEST(ImuTest, SaturationAndQuantisationAreExact) {
  bool saturated = false;
  EXPECT_EQ(SaturateAndQuantize(0.37, 0, 0.25, &saturated), 0.25);
  EXPECT_EQ(SaturateAndQuantize(0.38, 0, 0.25, &saturated), 0.5);
  EXPECT_EQ(SaturateAndQuantize(-0.375, 0, 0.25, &saturated), -0.5);  // tie away from zero
  EXPECT_FALSE(saturated);
  EXPECT_EQ(SaturateAndQuantize(200.0, 156.8, 0, &saturated), 156.8);
  EXPECT_TRUE(saturated);
  saturated = false;
  EXPECT_EQ(SaturateAndQuantize(-1e9, 16.0, 0.5, &saturated), -16.0);
  EXPECT_TRUE(saturated);
  // Through the IMU: a 20 g accelerometer of 1/1024 g resolution at a 30 g load.
  ImuParameters p = PerfectImu();
  p.accelerometer.range = 20 * kG;
  p.accelerometer.resolution = kG / 1024;
  RigidBodyMotion m;
  m.specific_force_B_m_s2 = {-30 * kG, 0.3, 0};
  ImuState s = InitialImuState(p);
  const ImuReading r = SampleImu(p, &s, m, Eigen::Vector3d::Zero(), 0);
  EXPECT_TRUE(r.saturated);
  EXPECT_DOUBLE_EQ(r.specific_force_S_m_s2.x(), -20 * kG);
  EXPECT_DOUBLE_EQ(r.specific_force_S_m_s2.y(), 31 * kG / 1024);  // 0.3 / (g/1024) = 31.3
}

TEST(ImuTest, TheSameSeedGivesTheSameStreamAndAnotherADifferentOne) {
  ImuParameters p = PerfectImu();
  p.accelerometer.noise_density = 1e-3;
  p.gyroscope.noise_density = 1e-4;
  p.gyroscope.bias_random_walk = 1e-5;
  RigidBodyMotion m;
  ImuState a = InitialImuState(p), b = InitialImuState(p);
  p.seed = 2;
  ImuState c = InitialImuState(p);
  p.seed = 1;
  for (int k = 0; k < 100; ++k) {
    const ImuReading ra = SampleImu(p, &a, m, Eigen::Vector3d::Zero(), 0.0025);
    const ImuReading rb = SampleImu(p, &b, m, Eigen::Vector3d::Zero(), 0.0025);
    const ImuReading rc = SampleImu(p, &c, m, Eigen::Vector3d::Zero(), 0.0025);
    EXPECT_EQ(ra.specific_force_S_m_s2, rb.specific_force_S_m_s2);
    EXPECT_EQ(ra.angular_rate_S_rad_s, rb.angular_rate_S_rad_s);
    EXPECT_NE(ra.specific_force_S_m_s2, rc.specific_force_S_m_s2);
  }
  EXPECT_NE(SeedFromName("imu"), SeedFromName("imu2"));
}

TEST(BarometerTest, TheLagsStepResponseIsOneMinusExponential) {
  BarometerParameters p;
  p.time_constant_s = 0.2;
  BarometerState s = InitialBarometerState(p);
  const double p0 = 50000, p1 = 60000, dt = 0.01;
  SampleBarometer(p, &s, p0, 0);  // starts in equilibrium at p0
  for (int k = 1; k <= 100; ++k) {
    const BarometerReading r = SampleBarometer(p, &s, p1, dt);
    const double t = k * dt;
    EXPECT_NEAR(r.pressure_Pa, p1 + (p0 - p1) * std::exp(-t / p.time_constant_s), 1e-8) << t;
  }
}

TEST(BarometerTest, NoiseAndBiasHaveTheirStatistics) {
  BarometerParameters p;
  p.noise_Pa = 3;
  p.bias_Pa = 12;
  p.seed = 9;
  BarometerState s = InitialBarometerState(p);
  const int n = 100000;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    const double e = SampleBarometer(p, &s, 30000, 0.02).pressure_Pa - 30000;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 12, 5 * 3 / std::sqrt(n));
  EXPECT_NEAR(sd, 3, 5 * 3 / std::sqrt(2.0 * n));
}

TEST(BarometerTest, PressureAltitudeInvertsTheStandardAtmosphere) {
  // Round trip through this file's own table, and against the physics library's independent
  // U.S. 1976 (the mission's `us1976`): a flight computer's altitude is the truth in it.
  const std::unique_ptr<physics::Atmosphere> us1976 = physics::MakeUsStandard1976();
  for (double z = -500; z <= 70000; z += 250) {
    EXPECT_NEAR(PressureAltitude(StandardPressure(z)), z, 1e-6) << z;
    EXPECT_NEAR(StandardPressure(z) / us1976->At(z).pressure_Pa, 1, 1e-9) << z;
    EXPECT_NEAR(PressureAltitude(us1976->At(z).pressure_Pa), z, 1e-4) << z;
  }
  // Published points: 101325 Pa at 0 m; 22632 Pa at 11 km geopotential (11019 m geometric);
  // 5474.9 Pa at 20 km geopotential (20063 m geometric).
  EXPECT_NEAR(PressureAltitude(101325), 0, 1e-9);
  EXPECT_NEAR(StandardPressure(11019.0), 22632.06, 0.5);
  EXPECT_NEAR(StandardPressure(20063.1), 5474.89, 0.2);
  BarometerParameters p;
  BarometerState s = InitialBarometerState(p);
  EXPECT_NEAR(SampleBarometer(p, &s, StandardPressure(6461), 0).pressure_altitude_m, 6461, 1e-6);
}

TEST(GnssTest, TheFixIsTheDelayedTruthWithItsNoise) {
  GnssParameters p;
  p.position_noise_m = {1.5, 2.0, 3.0};
  p.velocity_noise_m_s = 0.1;
  p.seed = 5;
  GnssState s = InitialGnssState(p);
  GnssTruth truth;
  truth.time_s = 4.9;
  truth.north_m = 100;
  truth.altitude_m = 6000;
  truth.v_E_m_s = {1, 2, 70};
  const int n = 50000;
  double sum_up = 0, sum2_up = 0, sum_vd = 0, sum2_vd = 0;
  for (int k = 0; k < n; ++k) {
    const GnssReading r = SampleGnss(p, &s, truth);
    EXPECT_EQ(r.fix_time_s, 4.9);
    sum_up += r.altitude_m - 6000;
    sum2_up += (r.altitude_m - 6000) * (r.altitude_m - 6000);
    sum_vd += r.v_E_m_s.z() - 70;
    sum2_vd += (r.v_E_m_s.z() - 70) * (r.v_E_m_s.z() - 70);
  }
  EXPECT_NEAR(sum_up / n, 0, 5 * 3 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2_up / n), 3, 5 * 3 / std::sqrt(2.0 * n));
  EXPECT_NEAR(sum_vd / n, 0, 5 * 0.1 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2_vd / n), 0.1, 5 * 0.1 / std::sqrt(2.0 * n));
}

}  // namespace
}  // namespace parasim::sensors
