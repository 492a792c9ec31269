// Atmosphere models (MODEL.md, "Atmosphere"). Pure functions of geometric altitude.
#include "physics/atmosphere.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <utility>

namespace parasim::physics {
namespace {

// Broken invariants abort (STYLE.md, error tier 1): the loaders validate user input first.
void Demand(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "parasim: atmosphere: invariant violated: %s\n", what);
    std::abort();
  }
}

// Constants of the U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562).
// R = 287.05287 J/(kg K) as specified for parasim (the ISO 2533 value); the standard's own
// R*/M0 = 8314.32/28.9644 = 287.0531 differs by 7e-7, below the precision of its tables.
constexpr double kR_J_kgK = 287.05287;      // specific gas constant of air
constexpr double kGamma = 1.4;              // ratio of specific heats
constexpr double kG0_m_s2 = 9.80665;        // standard gravity (geopotential metre definition)
constexpr double kEarthRadius_m = 6356766;  // r0, for H = r0 z / (r0 + z) (eq. 18)

constexpr double GeopotentialFromGeometric(double z_m) {
  return kEarthRadius_m * z_m / (kEarthRadius_m + z_m);
}
constexpr double GeometricFromGeopotential(double h_m) {
  return kEarthRadius_m * h_m / (kEarthRadius_m - h_m);
}

// ----------------------------------------------------------------------------------------------
// U.S. Standard Atmosphere 1976, 0-86 km, table 4 of the standard: geopotential base altitude H_b
// and molecular-scale temperature lapse rate L_b of the seven layers, and the top of the last one.
constexpr int kLayers = 7;
constexpr std::array<double, kLayers + 1> kBaseH_m = {0,     11000, 20000, 32000,
                                                      47000, 51000, 71000, 84852};
constexpr std::array<double, kLayers> kLapse_K_m = {-6.5e-3, 0.0,     1.0e-3, 2.8e-3,
                                                    0.0,     -2.8e-3, -2.0e-3};
constexpr double kSeaLevelT_K = 288.15;
constexpr double kSeaLevelP_Pa = 101325;

// Pressure and temperature in one layer from its base (eqs. 33a and 33b of the standard).
struct PressureTemperature {
  double p_Pa;
  double t_K;
};
PressureTemperature InLayer(double base_p_Pa, double base_t_K, double lapse_K_m, double dh_m) {
  const double t_K = base_t_K + lapse_K_m * dh_m;
  if (lapse_K_m == 0.0) {
    return {base_p_Pa * std::exp(-kG0_m_s2 * dh_m / (kR_J_kgK * base_t_K)), t_K};
  }
  return {base_p_Pa * std::pow(base_t_K / t_K, kG0_m_s2 / (kR_J_kgK * lapse_K_m)), t_K};
}

// The standard's layer base temperatures and pressures: from the sea-level values by integrating
// each layer to its top, so that T and p are exactly continuous. With R = 287.05287 they agree with
// the standard's table 4 (22632.06, 5474.889, 868.0187, 110.9063, 66.93887, 3.956420 Pa) to 1e-5.
struct LayerBases {
  std::array<double, kLayers> t_K{};
  std::array<double, kLayers> p_Pa{};
};
LayerBases MakeLayerBases() {
  LayerBases bases;
  bases.t_K[0] = kSeaLevelT_K;
  bases.p_Pa[0] = kSeaLevelP_Pa;
  for (int i = 0; i + 1 < kLayers; ++i) {
    const PressureTemperature top =
        InLayer(bases.p_Pa[i], bases.t_K[i], kLapse_K_m[i], kBaseH_m[i + 1] - kBaseH_m[i]);
    bases.p_Pa[i + 1] = top.p_Pa;
    bases.t_K[i + 1] = top.t_K;
  }
  return bases;
}

// The pressure of eqs. 33a/33b in segments of kPressureSegment_m of geopotential altitude, each a
// quintic Hermite interpolant of p and its first two derivatives at the segment's ends, so that
// the hot path (every model evaluation at a new altitude) needs no pow or exp. The layer bases
// are multiples of the segment, so no segment straddles a layer. The interpolation error is
// p^(6) s^3 (1 - s)^3 D^6 / 6! (D the segment, s in [0, 1]); with p^(n) = p (g0 / (R T))^n at
// most (1 / 6300 m)^n at the coldest 186.9 K, it is below 1e-17 p at D = 50 m, under the
// rounding of the double p (checked against a long double evaluation in the tests).
constexpr double kPressureSegment_m = 50;
constexpr double kPressureTableTop_m = 84800;  // the last whole segment below the model's top
constexpr int kPressureSegments = static_cast<int>(kPressureTableTop_m / kPressureSegment_m);

struct PressureSegment {
  std::array<double, 6> c;  // p(s) = sum c_k s^k, s = (H - H_0) / kPressureSegment_m
  int layer;
};

// p, dp/dH = -p g0 / (R T) (hydrostatics with the ideal gas), and d2p/dH2 = -(g0 / R)(p' T - p L)
// / T^2 in layer i at dh_m above its base, in long double.
struct PressureDerivatives {
  long double p, dp, d2p;
};
PressureDerivatives PressureInLayer(const LayerBases& bases, int i, long double dh_m) {
  const long double g0_R = static_cast<long double>(kG0_m_s2) / kR_J_kgK;
  const long double lapse = kLapse_K_m[static_cast<size_t>(i)];
  const long double base_t = bases.t_K[static_cast<size_t>(i)];
  const long double base_p = bases.p_Pa[static_cast<size_t>(i)];
  const long double t = base_t + lapse * dh_m;
  const long double p = lapse == 0 ? base_p * std::exp(-g0_R * dh_m / base_t)
                                   : base_p * std::pow(base_t / t, g0_R / lapse);
  const long double dp = -p * g0_R / t;
  const long double d2p = -g0_R * (dp * t - p * lapse) / (t * t);
  return {p, dp, d2p};
}

std::vector<PressureSegment> MakePressureSegments(const LayerBases& bases) {
  std::vector<PressureSegment> segments(static_cast<size_t>(kPressureSegments));
  const long double D = kPressureSegment_m;
  for (int j = 0; j < kPressureSegments; ++j) {
    const double h0_m = j * kPressureSegment_m;
    const int i =
        static_cast<int>(std::upper_bound(kBaseH_m.begin() + 1, kBaseH_m.begin() + kLayers, h0_m) -
                         (kBaseH_m.begin() + 1));
    const long double dh0 = static_cast<long double>(h0_m) - kBaseH_m[static_cast<size_t>(i)];
    const PressureDerivatives a = PressureInLayer(bases, i, dh0);
    const PressureDerivatives b = PressureInLayer(bases, i, dh0 + D);
    // Quintic with value, slope and curvature (in s) a at s = 0 and b at s = 1.
    const long double c0 = a.p, c1 = D * a.dp, c2 = D * D * a.d2p / 2;
    const long double A = b.p - c0 - c1 - c2;
    const long double B = D * b.dp - c1 - 2 * c2;
    const long double C = D * D * b.d2p - 2 * c2;
    PressureSegment& s = segments[static_cast<size_t>(j)];
    s.c = {static_cast<double>(c0),
           static_cast<double>(c1),
           static_cast<double>(c2),
           static_cast<double>(10 * A - 4 * B + C / 2),
           static_cast<double>(-15 * A + 7 * B - C),
           static_cast<double>(6 * A - 3 * B + C / 2)};
    s.layer = i;
  }
  return segments;
}

// Built once for every instance (about 95 KB).
struct UsStandard1976Tables {
  LayerBases bases = MakeLayerBases();
  std::vector<PressureSegment> pressure = MakePressureSegments(bases);
};
const UsStandard1976Tables& StandardTables() {
  static const UsStandard1976Tables tables;
  return tables;
}

class UsStandard1976 final : public Atmosphere {
 public:
  UsStandard1976() : tables_(StandardTables()) {}

  AirProperties At(double altitude_m) const override {
    // Below 0 m the first layer is extended. Above the top of the last layer (84.852 km
    // geopotential, 86 km geometric) the model is not defined: the air is held at its top value
    // with zero gradient (the top is listed as a kink).
    const double h_m = GeopotentialFromGeometric(altitude_m);
    const bool above_top = h_m > kBaseH_m[kLayers];
    const double h_used_m = above_top ? kBaseH_m[kLayers] : h_m;
    int i;  // layer i with kBaseH_m[i] <= h < kBaseH_m[i + 1]; layer 0 below 0 m, the last at the
            // top
    double p_Pa;
    if (h_used_m >= 0 && h_used_m < kPressureTableTop_m) {
      // The segment holding h (the product may round onto a neighbouring knot: corrected).
      int j = static_cast<int>(h_used_m * (1.0 / kPressureSegment_m));
      if (j * kPressureSegment_m > h_used_m) --j;
      if (j + 1 < kPressureSegments && (j + 1) * kPressureSegment_m <= h_used_m) ++j;
      const PressureSegment& seg = tables_.pressure[static_cast<size_t>(j)];
      const double s = (h_used_m - j * kPressureSegment_m) * (1.0 / kPressureSegment_m);
      const std::array<double, 6>& c = seg.c;
      p_Pa = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
      i = seg.layer;
    } else {
      const auto first_boundary = kBaseH_m.begin() + 1;
      i = static_cast<int>(std::upper_bound(first_boundary, kBaseH_m.begin() + kLayers, h_used_m) -
                           first_boundary);
      p_Pa = InLayer(tables_.bases.p_Pa[static_cast<size_t>(i)],
                     tables_.bases.t_K[static_cast<size_t>(i)], kLapse_K_m[static_cast<size_t>(i)],
                     h_used_m - kBaseH_m[static_cast<size_t>(i)])
                 .p_Pa;
    }
    const double t_K =
        tables_.bases.t_K[static_cast<size_t>(i)] +
        kLapse_K_m[static_cast<size_t>(i)] * (h_used_m - kBaseH_m[static_cast<size_t>(i)]);

    AirProperties air;
    // Molecular-scale temperature T_M, which density and speed of sound use; the kinetic
    // temperature T = T_M M/M0 equals it below 80 km and is at most 0.05 % lower at 80-86 km
    // (M/M0 = 0.99958 at 86 km), a difference neglected here.
    air.temperature_K = t_K;
    air.pressure_Pa = p_Pa;
    air.density_kg_m3 = p_Pa / (kR_J_kgK * t_K);                  // eq. 42
    air.speed_of_sound_m_s = std::sqrt(kGamma * kR_J_kgK * t_K);  // eq. 50
    if (!above_top) {
      // rho = p / (R T): d ln rho / dH = d ln p / dH - d ln T / dH = -(g0 / R + L) / T
      // (hydrostatic dp/dH = -rho g0); chain rule dH/dz = (r0 / (r0 + z))^2.
      const double drho_dh =
          -air.density_kg_m3 * (kG0_m_s2 / kR_J_kgK + kLapse_K_m[static_cast<size_t>(i)]) / t_K;
      const double dh_dz = kEarthRadius_m / (kEarthRadius_m + altitude_m);
      air.density_gradient_kg_m4 = drho_dh * dh_dz * dh_dz;
    }
    return air;
  }

  std::vector<double> KinkAltitudes() const override {
    std::vector<double> kinks_m;
    for (int i = 1; i <= kLayers; ++i) kinks_m.push_back(GeometricFromGeopotential(kBaseH_m[i]));
    return kinks_m;
  }

 private:
  const UsStandard1976Tables& tables_;
};

// ----------------------------------------------------------------------------------------------
// Cubic fits of density and speed of sound in geometric altitude (Guglieri 2012, section 3: "the
// atmospheric profile (density and speed of sound) is approximated with a cubic curve fit of the
// reference atmosphere"). The paper does not print its coefficients, so these were fitted here:
//   target  UsStandard1976 above (R = 287.05287) at z = 0, 100, ..., 20000 m (201 points);
//   model   y(x) = c0 + c1 x + c2 x^2 + c3 x^3, x = z / 1000 m (altitude in km);
//   method  minimax of the relative error |y(x)/y_std - 1| by Lawson's algorithm: weighted least
//           squares with weights w_i / y_std,i^2, starting from w_i = 1/201, updating
//           w_i <- w_i e_i / sum(w_j e_j) with e_i the relative error, 200 iterations (normal
//           equations in double precision, Gauss-Jordan elimination with partial pivoting).
// Plain (unweighted or relative) least squares reaches 2.1 % error in density at the 11 km
// tropopause, which the cubic cannot follow; the minimax fit stays within 1.35 % (density) and
// 0.89 % (speed of sound) over 0-20 km.
constexpr std::array<double, 4> kRhoFit = {1.2085147370587970, -0.10617756362561491,
                                           0.0027955177300843345, -1.4220253871002607e-05};
constexpr std::array<double, 4> kSoundFit = {343.287258764463, -5.673933808337504,
                                             0.10259485901441827, 0.0033523064536300673};
constexpr double kFitTop_m = 20000;

class CubicFitAtmosphere final : public Atmosphere {
 public:
  AirProperties At(double altitude_m) const override {
    // Below 0 m the cubics are extended; above their fit range they are held at 20 km.
    const bool above_top = altitude_m > kFitTop_m;
    const double x_km = (above_top ? kFitTop_m : altitude_m) / 1000.0;
    AirProperties air;
    air.density_kg_m3 = Horner(kRhoFit, x_km);
    air.speed_of_sound_m_s = Horner(kSoundFit, x_km);
    if (!above_top) {
      const double drho_dx =
          kRhoFit[1] + x_km * (2.0 * kRhoFit[2] + x_km * 3.0 * kRhoFit[3]);  // per km
      air.density_gradient_kg_m4 = drho_dx / 1000.0;
    }
    // The paper fits only rho and a; T and p follow from a^2 = gamma R T and p = rho R T.
    air.temperature_K = air.speed_of_sound_m_s * air.speed_of_sound_m_s / (kGamma * kR_J_kgK);
    air.pressure_Pa = air.density_kg_m3 * kR_J_kgK * air.temperature_K;
    return air;
  }

  std::vector<double> KinkAltitudes() const override { return {kFitTop_m}; }

 private:
  static double Horner(const std::array<double, 4>& c, double x) {
    return c[0] + x * (c[1] + x * (c[2] + x * c[3]));
  }
};

// ----------------------------------------------------------------------------------------------
class TabulatedAtmosphere final : public Atmosphere {
 public:
  explicit TabulatedAtmosphere(std::vector<AtmosphereSample> samples)
      : samples_(std::move(samples)) {
    Demand(!samples_.empty(), "tabulated atmosphere needs at least one row");
    for (std::size_t i = 0; i < samples_.size(); ++i) {
      Demand(std::isfinite(samples_[i].altitude_m), "tabulated atmosphere: altitude not finite");
      Demand(samples_[i].density_kg_m3 > 0 && std::isfinite(samples_[i].density_kg_m3),
             "tabulated atmosphere: density must be positive and finite");
      Demand(i == 0 || samples_[i].altitude_m > samples_[i - 1].altitude_m,
             "tabulated atmosphere: altitude must increase strictly");
    }
  }

  AirProperties At(double altitude_m) const override {
    AirProperties air;
    // Hold the end rows beyond the ends (zero gradient).
    if (altitude_m <= samples_.front().altitude_m) return Row(samples_.front());
    if (altitude_m >= samples_.back().altitude_m) return Row(samples_.back());
    // Segment [lo, hi] with lo.altitude < altitude <= hi.altitude.
    const auto hi_it =
        std::lower_bound(samples_.begin() + 1, samples_.end(), altitude_m,
                         [](const AtmosphereSample& s, double z_m) { return s.altitude_m < z_m; });
    const AtmosphereSample& hi = *hi_it;
    const AtmosphereSample& lo = *std::prev(hi_it);
    const double dz_m = hi.altitude_m - lo.altitude_m;
    const double t = (altitude_m - lo.altitude_m) / dz_m;
    const auto lerp = [t](double a, double b) { return a + t * (b - a); };
    // Density log-linear: rho = rho_lo (rho_hi / rho_lo)^t, so d rho/dz = rho ln(rho_hi/rho_lo)/dz.
    const double log_ratio = std::log(hi.density_kg_m3 / lo.density_kg_m3);
    air.density_kg_m3 = lo.density_kg_m3 * std::exp(t * log_ratio);
    air.density_gradient_kg_m4 = air.density_kg_m3 * log_ratio / dz_m;
    air.pressure_Pa = lerp(lo.pressure_Pa, hi.pressure_Pa);
    air.temperature_K = lerp(lo.temperature_K, hi.temperature_K);
    air.speed_of_sound_m_s = lerp(lo.speed_of_sound_m_s, hi.speed_of_sound_m_s);
    return air;
  }

  // Every row is a kink of the density gradient: interior rows join two log-linear segments, and
  // the end rows join a segment to the held (zero-gradient) end value. One row: constant, no kink.
  std::vector<double> KinkAltitudes() const override {
    std::vector<double> kinks_m;
    if (samples_.size() < 2) return kinks_m;
    for (const AtmosphereSample& s : samples_) kinks_m.push_back(s.altitude_m);
    return kinks_m;
  }

 private:
  static AirProperties Row(const AtmosphereSample& s) {
    AirProperties air;
    air.density_kg_m3 = s.density_kg_m3;
    air.pressure_Pa = s.pressure_Pa;
    air.temperature_K = s.temperature_K;
    air.speed_of_sound_m_s = s.speed_of_sound_m_s;
    return air;
  }

  std::vector<AtmosphereSample> samples_;
};

}  // namespace

std::unique_ptr<Atmosphere> MakeUsStandard1976() { return std::make_unique<UsStandard1976>(); }

std::unique_ptr<Atmosphere> MakeCubicFitAtmosphere() {
  return std::make_unique<CubicFitAtmosphere>();
}

std::unique_ptr<Atmosphere> MakeTabulatedAtmosphere(std::vector<AtmosphereSample> samples) {
  return std::make_unique<TabulatedAtmosphere>(std::move(samples));
}

}  // namespace parasim::physics
