#include "sensors/sensors.h"

#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace parasim::sensors {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// U.S. Standard Atmosphere 1976 below 71 km (geopotential): layer bases, lapse rates, and the
// base pressures and temperatures carried up from sea level, as a flight computer's table has
// them. R = 287.05287 J/(kg K), g0 = 9.80665 m/s^2, r0 = 6356766 m (the standard's).
constexpr double kR_J_kgK = 287.05287;
constexpr double kR0_m = 6356766;
constexpr int kLayers = 6;
constexpr std::array<double, kLayers> kBaseH_m = {0, 11000, 20000, 32000, 47000, 51000};
constexpr std::array<double, kLayers> kLapse_K_m = {-6.5e-3, 0, 1e-3, 2.8e-3, 0, -2.8e-3};

struct Layers {
  std::array<double, kLayers> t_K{}, p_Pa{};
};

double LayerPressure(double base_p, double base_t, double lapse, double dh) {
  if (lapse == 0) return base_p * std::exp(-kStandardGravity_m_s2 * dh / (kR_J_kgK * base_t));
  return base_p *
         std::pow(base_t / (base_t + lapse * dh), kStandardGravity_m_s2 / (kR_J_kgK * lapse));
}

const Layers& StandardLayers() {
  static const Layers layers = [] {
    Layers l;
    l.t_K[0] = 288.15;
    l.p_Pa[0] = 101325;
    for (int i = 0; i + 1 < kLayers; ++i) {
      const double dh = kBaseH_m[i + 1] - kBaseH_m[i];
      l.p_Pa[i + 1] = LayerPressure(l.p_Pa[i], l.t_K[i], kLapse_K_m[i], dh);
      l.t_K[i + 1] = l.t_K[i] + kLapse_K_m[i] * dh;
    }
    return l;
  }();
  return layers;
}

}  // namespace

Eigen::Vector3d SpecificForce(const Eigen::Matrix3d& C_BE, const Eigen::Vector3d& a_E_m_s2,
                              const Eigen::Vector3d& g_E_m_s2) {
  return C_BE * (a_E_m_s2 - g_E_m_s2);
}

Eigen::Vector3d SpecificForceAtPoint(const RigidBodyMotion& motion, const Eigen::Vector3d& r_B_m) {
  const Eigen::Vector3d& w = motion.angular_rate_B_rad_s;
  return motion.specific_force_B_m_s2 + motion.angular_acceleration_B_rad_s2.cross(r_B_m) +
         w.cross(w.cross(r_B_m));
}

double SaturateAndQuantize(double value, double range, double resolution, bool* saturated) {
  if (range > 0 && std::abs(value) > range) {
    value = std::copysign(range, value);
    if (saturated) *saturated = true;
  }
  if (resolution > 0) value = std::round(value / resolution) * resolution;
  return value;
}

Eigen::Vector3d MeasureTriad(const TriadErrors& errors, double rate_hz, Eigen::Vector3d* bias,
                             physics::NormalGenerator* noise, const Eigen::Vector3d& u, double dt_s,
                             bool* saturated) {
  // The deviates are drawn in a fixed order (walk x, y, z, then noise x, y, z) whether or not a
  // term is zero, so that turning one error term on does not shift another's stream.
  const double walk = errors.bias_random_walk * std::sqrt(std::max(dt_s, 0.0));
  for (int i = 0; i < 3; ++i) (*bias)[i] += walk * noise->Next();
  const double sigma = errors.noise_density * std::sqrt(rate_hz);
  Eigen::Vector3d n;
  for (int i = 0; i < 3; ++i) n[i] = sigma * noise->Next();
  const Eigen::Matrix3d gain = Eigen::Matrix3d::Identity() +
                               errors.scale_factor.asDiagonal().toDenseMatrix() +
                               Skew(errors.misalignment_rad);
  const Eigen::Vector3d raw = gain * u + *bias + n;
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    out[i] = SaturateAndQuantize(raw[i], errors.range, errors.resolution, saturated);
  }
  return out;
}

ImuState InitialImuState(const ImuParameters& parameters) {
  ImuState state;
  state.accelerometer_bias = parameters.accelerometer.bias;
  state.gyroscope_bias = parameters.gyroscope.bias;
  state.noise = physics::NormalGenerator(parameters.seed);
  return state;
}

ImuReading SampleImu(const ImuParameters& parameters, ImuState* state,
                     const RigidBodyMotion& motion, const Eigen::Vector3d& cg_B_m, double dt_s) {
  ImuReading reading;
  const Eigen::Vector3d f_P = SpecificForceAtPoint(motion, parameters.position_B_m - cg_B_m);
  reading.specific_force_S_m_s2 =
      MeasureTriad(parameters.accelerometer, parameters.rate_hz, &state->accelerometer_bias,
                   &state->noise, parameters.C_SB * f_P, dt_s, &reading.saturated);
  reading.angular_rate_S_rad_s =
      MeasureTriad(parameters.gyroscope, parameters.rate_hz, &state->gyroscope_bias, &state->noise,
                   parameters.C_SB * motion.angular_rate_B_rad_s, dt_s, &reading.saturated);
  return reading;
}

BarometerState InitialBarometerState(const BarometerParameters& parameters) {
  BarometerState state;
  state.noise = physics::NormalGenerator(parameters.seed);
  return state;
}

BarometerReading SampleBarometer(const BarometerParameters& parameters, BarometerState* state,
                                 double p_Pa, double dt_s) {
  if (!state->started || !(parameters.time_constant_s > 0)) {
    state->lagged_pressure_Pa = p_Pa;
    state->started = true;
  } else {
    const double decay = std::exp(-std::max(dt_s, 0.0) / parameters.time_constant_s);
    state->lagged_pressure_Pa = p_Pa + (state->lagged_pressure_Pa - p_Pa) * decay;
  }
  const double noisy =
      state->lagged_pressure_Pa + parameters.bias_Pa + parameters.noise_Pa * state->noise.Next();
  BarometerReading reading;
  reading.pressure_Pa = SaturateAndQuantize(noisy, 0, parameters.resolution_Pa, nullptr);
  reading.pressure_altitude_m = PressureAltitude(reading.pressure_Pa);
  return reading;
}

double StandardPressure(double altitude_m) {
  const Layers& l = StandardLayers();
  const double h = kR0_m * altitude_m / (kR0_m + altitude_m);  // geopotential
  int i = 0;
  while (i + 1 < kLayers && h >= kBaseH_m[i + 1]) ++i;
  return LayerPressure(l.p_Pa[i], l.t_K[i], kLapse_K_m[i], h - kBaseH_m[i]);
}

double PressureAltitude(double pressure_Pa) {
  const Layers& l = StandardLayers();
  int i = 0;
  while (i + 1 < kLayers && pressure_Pa <= l.p_Pa[i + 1]) ++i;
  const double ratio = pressure_Pa / l.p_Pa[i];
  double dh = 0;
  if (kLapse_K_m[i] == 0) {
    dh = -kR_J_kgK * l.t_K[i] / kStandardGravity_m_s2 * std::log(ratio);
  } else {
    // p / p_b = (T_b / (T_b + L dh))^(g0 / (R L))  =>  dh = T_b / L ((p / p_b)^(-R L / g0) - 1)
    dh = l.t_K[i] / kLapse_K_m[i] *
         (std::pow(ratio, -kR_J_kgK * kLapse_K_m[i] / kStandardGravity_m_s2) - 1);
  }
  const double h = kBaseH_m[i] + dh;
  return kR0_m * h / (kR0_m - h);  // geometric
}

GnssState InitialGnssState(const GnssParameters& parameters) {
  GnssState state;
  state.noise = physics::NormalGenerator(parameters.seed);
  return state;
}

GnssReading SampleGnss(const GnssParameters& parameters, GnssState* state,
                       const GnssTruth& delayed_truth) {
  GnssReading r;
  r.fix_time_s = delayed_truth.time_s;
  r.north_m = delayed_truth.north_m + parameters.position_noise_m[0] * state->noise.Next();
  r.east_m = delayed_truth.east_m + parameters.position_noise_m[1] * state->noise.Next();
  r.altitude_m = delayed_truth.altitude_m + parameters.position_noise_m[2] * state->noise.Next();
  for (int i = 0; i < 3; ++i) {
    r.v_E_m_s[i] = delayed_truth.v_E_m_s[i] + parameters.velocity_noise_m_s * state->noise.Next();
  }
  return r;
}

std::uint64_t SeedFromName(const std::string& name) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : name) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace parasim::sensors
