// Sensor models for hardware in the loop (docs/hil.md, "Sensor models"): what an inertial
// measurement unit, a barometric altimeter and a GNSS receiver on the vehicle report, given the
// simulation's truth at one instant. Pure functions of (parameters, the sensor's own state, the
// truth, the time since its last sample, a seeded random stream): no clock, no I/O, so that a
// session's sensor streams repeat bit for bit from the seed.
//
// Frames and notation (server/physics/README.md): B the body frame (x forward along the axis from
// the nose, y right, z down), S a sensor's own frame, NED the local North-East-Down frame. A
// mounting point is given in body coordinates from the body reference point, as the CG is.
//
// IMU (after IEEE Std 952-1997 for the gyro and IEEE Std 1293-1998 for the accelerometer, the
// usual single-axis error models applied per axis of a triad):
//   specific force at the mounting point, body axes (the CG's plus the lever-arm terms):
//     f_P = f_CG + dw/dt x r + w x (w x r),   r = p_mount - p_CG
//   the triad's reading of a vector u (f_P or w, rotated into S):
//     u_S = C_SB u,   y = (I + diag(k) + [m]x) u_S + b + n
//   k the scale-factor errors, [m]x the skew matrix of the triad's small misalignment angles m
//   (a rotation of the triad as a whole; non-orthogonality of its axes is not modelled), b the
//   bias, n white noise of density N: per sample sigma_n = N sqrt(rate_hz) (a sample averages
//   white noise over 1 / rate_hz). The bias walks: b_{k+1} = b_k + K sqrt(dt) N(0, 1) per axis
//   (rate random walk, density K). Then saturation (each axis clamped to +-range) and
//   quantisation (rounded to the nearest multiple of the resolution, ties away from zero).
//   At rest in gravity f_CG = -g (the support holds the vehicle up), so an accelerometer level
//   with z down reads (0, 0, -9.80665): +g up.
// Barometer: static pressure p at the vehicle through a first-order lag of time constant tau
// (the port and its tubing), exact for a pressure held over the step:
//     p_lag_{k+1} = p + (p_lag_k - p) exp(-dt / tau)
//   plus bias and white noise (sigma per sample), quantised; and the pressure altitude as a
//   flight computer computes it: the U.S. Standard Atmosphere 1976 (= ICAO to 32 km) inverted
//   for geopotential altitude and converted to geometric (r0 = 6356766 m), below 71 km.
// GNSS: position (north, east, altitude above sea level) and NED velocity of the truth `latency_s`
//   earlier, each component plus white noise; the caller keeps the truth history and passes the
//   delayed truth (sessions do, with the output samples as the history).
//
// Randomness: physics::NormalGenerator (xoshiro256** and Marsaglia's polar method,
// physics/dryden.h): the same deviates on every platform whose log agrees.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "physics/dryden.h"

namespace parasim::sensors {

constexpr double kStandardGravity_m_s2 = 9.80665;

/// What an inertial sensor responds to: the motion of the vehicle's CG, body axes.
struct RigidBodyMotion {
  /// Non-gravitational acceleration of the CG (aerodynamic and riser forces over the mass).
  Eigen::Vector3d specific_force_B_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_B_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_acceleration_B_rad_s2 = Eigen::Vector3d::Zero();
};

/// f_CG = C_BE (a_E - g_E): the specific force of a body whose CG accelerates at a_E (NED) in
/// the gravity field g_E (NED, e.g. (0, 0, 9.80665)); C_BE rotates NED into body axes.
Eigen::Vector3d SpecificForce(const Eigen::Matrix3d& C_BE, const Eigen::Vector3d& a_E_m_s2,
                              const Eigen::Vector3d& g_E_m_s2);

/// f_CG + dw/dt x r + w x (w x r): the specific force at a point r (body axes, from the CG).
Eigen::Vector3d SpecificForceAtPoint(const RigidBodyMotion& motion, const Eigen::Vector3d& r_B_m);

/// The error model of one triad (accelerometers or gyros); every vector per sensor axis. Units:
/// those of the measured quantity q (m/s^2 or rad/s).
struct TriadErrors {
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();              ///< [q], at the start of the run
  Eigen::Vector3d scale_factor = Eigen::Vector3d::Zero();      ///< k: 0.001 reads 0.1 % high
  Eigen::Vector3d misalignment_rad = Eigen::Vector3d::Zero();  ///< m, small angles
  double noise_density = 0;     ///< N, [q]/sqrt(Hz): white noise (VRW / ARW)
  double bias_random_walk = 0;  ///< K, [q]/s/sqrt(Hz): the bias's random walk
  double range = 0;             ///< |reading| <= range per axis; 0: no saturation
  double resolution = 0;        ///< quantisation step (1 LSB); 0: none
};

struct ImuParameters {
  double rate_hz = 100;
  Eigen::Vector3d position_B_m = Eigen::Vector3d::Zero();  ///< mounting point (body reference)
  Eigen::Matrix3d C_SB = Eigen::Matrix3d::Identity();      ///< body axes into sensor axes
  TriadErrors accelerometer;                               ///< m/s^2
  TriadErrors gyroscope;                                   ///< rad/s
  std::uint64_t seed = 1;
};

/// What changes from one sample to the next: the walking biases and the random stream.
struct ImuState {
  Eigen::Vector3d accelerometer_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyroscope_bias = Eigen::Vector3d::Zero();
  physics::NormalGenerator noise{1};
};

struct ImuReading {
  Eigen::Vector3d specific_force_S_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_S_rad_s = Eigen::Vector3d::Zero();
  bool saturated = false;  ///< some axis was clamped at its range
};

/// The state at the start of a run: the biases as given, the stream seeded.
ImuState InitialImuState(const ImuParameters& parameters);

/// One sample of the IMU on the vehicle whose CG moves as `motion`, with the CG at cg_B_m;
/// dt_s the time since the previous sample (the bias walks over it; 0 at the first sample).
ImuReading SampleImu(const ImuParameters& parameters, ImuState* state,
                     const RigidBodyMotion& motion, const Eigen::Vector3d& cg_B_m, double dt_s);

/// One triad: C u with the errors (scale, misalignment, bias, noise), saturated and quantised;
/// the bias walks by dt_s first. Exposed for tests.
Eigen::Vector3d MeasureTriad(const TriadErrors& errors, double rate_hz, Eigen::Vector3d* bias,
                             physics::NormalGenerator* noise, const Eigen::Vector3d& u, double dt_s,
                             bool* saturated);

/// Clamped to [-range, range] (range 0: unchanged), then rounded to the nearest multiple of
/// resolution (0: unchanged; ties away from zero).
double SaturateAndQuantize(double value, double range, double resolution, bool* saturated);

struct BarometerParameters {
  double rate_hz = 50;
  double time_constant_s = 0;  ///< tau of the lag; 0: none
  double bias_Pa = 0;
  double noise_Pa = 0;       ///< sigma of the white noise per sample
  double resolution_Pa = 0;  ///< quantisation; 0: none
  std::uint64_t seed = 1;
};

struct BarometerState {
  bool started = false;
  double lagged_pressure_Pa = 0;  ///< the port's pressure (the lag's state)
  physics::NormalGenerator noise{1};
};

struct BarometerReading {
  double pressure_Pa = 0;
  double pressure_altitude_m = 0;  ///< PressureAltitude(pressure_Pa)
};

BarometerState InitialBarometerState(const BarometerParameters& parameters);

/// One sample for the static pressure p_Pa at the vehicle now, dt_s after the previous sample.
/// The first sample starts the lag at p (the port in equilibrium at the start of the run).
BarometerReading SampleBarometer(const BarometerParameters& parameters, BarometerState* state,
                                 double p_Pa, double dt_s);

/// Static pressure of the U.S. Standard Atmosphere 1976 at geometric altitude z (m, -5 to
/// 71 km; outside, the nearest layer's formula is extended).
double StandardPressure(double altitude_m);
/// Its inverse: the pressure altitude (geometric, m) of a static pressure, as a flight computer
/// computes it.
double PressureAltitude(double pressure_Pa);

struct GnssParameters {
  double rate_hz = 10;
  double latency_s = 0;  ///< the fix reports the truth this long before its publication
  Eigen::Vector3d position_noise_m = Eigen::Vector3d::Zero();  ///< sigma: north, east, up
  double velocity_noise_m_s = 0;                               ///< sigma per NED component
  std::uint64_t seed = 1;
};

struct GnssTruth {
  double time_s = 0;
  double north_m = 0, east_m = 0, altitude_m = 0;
  Eigen::Vector3d v_E_m_s = Eigen::Vector3d::Zero();
};

struct GnssReading {
  double fix_time_s = 0;  ///< the time the fix is of (the delayed truth's)
  double north_m = 0, east_m = 0, altitude_m = 0;
  Eigen::Vector3d v_E_m_s = Eigen::Vector3d::Zero();
};

struct GnssState {
  physics::NormalGenerator noise{1};
};

GnssState InitialGnssState(const GnssParameters& parameters);
GnssReading SampleGnss(const GnssParameters& parameters, GnssState* state,
                       const GnssTruth& delayed_truth);

/// A sensor's default seed from its name (FNV-1a, 64 bit): sensors without a seed of their own
/// draw different streams.
std::uint64_t SeedFromName(const std::string& name);

}  // namespace parasim::sensors
