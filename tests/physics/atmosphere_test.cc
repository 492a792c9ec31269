// Tests of server/physics/atmosphere.cc against the published U.S. Standard Atmosphere 1976
// values (ARD.md, "Atmosphere check values"), closed forms and finite differences.
#include "physics/atmosphere.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

namespace parasim::physics {
namespace {

constexpr double kR0_m = 6356766.0;
double GeometricFromGeopotential(double h_m) { return kR0_m * h_m / (kR0_m - h_m); }

struct CheckRow {
  double z_km, t_K, p_Pa, rho_kg_m3, a_m_s;
};

// ARD.md, "Atmosphere check values (U.S. Standard Atmosphere 1976, geometric altitude)".
constexpr CheckRow kCheckTable[] = {
    {0, 288.150, 101325, 1.22500, 340.29}, {2, 275.154, 79501, 1.00655, 332.53},
    {4, 262.166, 61660, 0.81935, 324.59},  {6, 249.187, 47218, 0.66011, 316.45},
    {8, 236.215, 35652, 0.52579, 308.11},  {10, 223.252, 26500, 0.41351, 299.53},
    {12, 216.650, 19399, 0.31194, 295.07}, {14, 216.650, 14170, 0.22786, 295.07},
    {16, 216.650, 10353, 0.16647, 295.07},
};

TEST(UsStandard1976, ReproducesThePublishedTable) {
  const auto atm = MakeUsStandard1976();
  for (const CheckRow& row : kCheckTable) {
    SCOPED_TRACE(row.z_km);
    const AirProperties air = atm->At(row.z_km * 1000.0);
    // The table gives T to 1 mK, p to 5 digits, rho to 5-6 digits, a to 0.01 m/s.
    EXPECT_NEAR(air.temperature_K, row.t_K, 0.0015);
    EXPECT_NEAR(air.pressure_Pa / row.p_Pa, 1.0, 1e-4);  // 0.01 %, i.e. the table's last digit
    EXPECT_NEAR(air.density_kg_m3 / row.rho_kg_m3, 1.0, 1e-4);
    EXPECT_NEAR(air.speed_of_sound_m_s, row.a_m_s, 0.006);
  }
}

TEST(UsStandard1976, BasePressuresMatchTheStandardsTable4) {
  // Geopotential base altitudes and pressures of the seven layers (standard, table 4).
  const double base_h_m[] = {11000, 20000, 32000, 47000, 51000, 71000};
  const double base_p_Pa[] = {22632.06, 5474.889, 868.0187, 110.9063, 66.93887, 3.956420};
  const auto atm = MakeUsStandard1976();
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE(base_h_m[i]);
    EXPECT_NEAR(atm->At(GeometricFromGeopotential(base_h_m[i])).pressure_Pa / base_p_Pa[i], 1.0,
                1e-5);
  }
}

// The closed form of the standard (eqs. 33a, 33b) in long double, with the layer bases of table 4
// integrated from sea level in double as the model does. The model's pressure, interpolated
// between 50 m knots, must be within the rounding of a double of it.
long double ClosedFormPressurePa(double z_m) {
  constexpr double kBaseH_m[] = {0, 11000, 20000, 32000, 47000, 51000, 71000};
  constexpr double kLapse_K_m[] = {-6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3};
  constexpr double kG0 = 9.80665, kR = 287.05287;
  double base_t[7] = {288.15}, base_p[7] = {101325};
  for (int i = 0; i < 6; ++i) {
    const double dh = kBaseH_m[i + 1] - kBaseH_m[i];
    base_t[i + 1] = base_t[i] + kLapse_K_m[i] * dh;
    base_p[i + 1] = kLapse_K_m[i] == 0.0 ? base_p[i] * std::exp(-kG0 * dh / (kR * base_t[i]))
                                         : base_p[i] * std::pow(base_t[i] / base_t[i + 1],
                                                                kG0 / (kR * kLapse_K_m[i]));
  }
  const double h_m = kR0_m * z_m / (kR0_m + z_m);
  int i = 0;
  while (i < 6 && h_m >= kBaseH_m[i + 1]) ++i;
  const long double dh = static_cast<long double>(h_m) - kBaseH_m[i];
  const long double g0_R = static_cast<long double>(kG0) / kR;
  if (kLapse_K_m[i] == 0.0) return base_p[i] * std::exp(-g0_R * dh / base_t[i]);
  const long double t = base_t[i] + static_cast<long double>(kLapse_K_m[i]) * dh;
  return base_p[i] * std::pow(base_t[i] / t, g0_R / kLapse_K_m[i]);
}

TEST(UsStandard1976, PressureIsTheClosedFormToTheRoundingOfADouble) {
  const auto atm = MakeUsStandard1976();
  // Every 0.37 m from 0 to 84.8 km geopotential (85.94 km geometric), where the model
  // interpolates: knots, segment interiors, layer bases.
  double worst = 0, worst_z_m = 0;
  for (double z_m = 0; z_m < GeometricFromGeopotential(84800); z_m += 0.37) {
    const long double exact = ClosedFormPressurePa(z_m);
    const double error = static_cast<double>(std::abs(atm->At(z_m).pressure_Pa / exact - 1));
    if (error > worst) worst = error, worst_z_m = z_m;
  }
  // Two units in the last place (2.2e-16 each); an interpolant one order too low would be off
  // by 1e-13 and more.
  EXPECT_LT(worst, 4.5e-16) << "at z = " << worst_z_m << " m";
  std::printf("pressure: largest relative error %.3g at z = %.2f m\n", worst, worst_z_m);
  // Below sea level and in the last 52 m of the model the closed form is evaluated in double:
  // its rounding of T is raised to the power g0 / (R L) (up to 17 in magnitude).
  for (double z_m : {-400.0, -0.01, GeometricFromGeopotential(84800) + 0.01, 85999.0}) {
    SCOPED_TRACE(z_m);
    EXPECT_NEAR(static_cast<double>(atm->At(z_m).pressure_Pa / ClosedFormPressurePa(z_m)), 1.0,
                1e-14);
  }
}

TEST(UsStandard1976, IdealGasAndSpeedOfSoundAreConsistent) {
  const auto atm = MakeUsStandard1976();
  for (double z_m = -500; z_m <= 86000; z_m += 1500) {
    const AirProperties air = atm->At(z_m);
    EXPECT_NEAR(air.pressure_Pa / (air.density_kg_m3 * 287.05287 * air.temperature_K), 1.0, 1e-12);
    EXPECT_NEAR(air.speed_of_sound_m_s, std::sqrt(1.4 * 287.05287 * air.temperature_K), 1e-9);
  }
}

TEST(UsStandard1976, GradientMatchesCentralDifference) {
  const auto atm = MakeUsStandard1976();
  const std::vector<double> kinks = atm->KinkAltitudes();
  const double step_m = 1.0;
  for (double z_m = -1000; z_m <= 85000; z_m += 250) {
    // Skip points whose difference stencil straddles a layer boundary.
    if (std::any_of(kinks.begin(), kinks.end(),
                    [&](double k) { return std::abs(k - z_m) <= step_m; })) {
      continue;
    }
    SCOPED_TRACE(z_m);
    const double fd =
        (atm->At(z_m + step_m).density_kg_m3 - atm->At(z_m - step_m).density_kg_m3) / (2 * step_m);
    const double analytic = atm->At(z_m).density_gradient_kg_m4;
    ASSERT_LT(analytic, 0.0);
    EXPECT_NEAR(analytic / fd, 1.0, 1e-6);
  }
}

TEST(UsStandard1976, ContinuousAtLayerBoundariesWithKinkedGradient) {
  const auto atm = MakeUsStandard1976();
  const std::vector<double> kinks = atm->KinkAltitudes();
  ASSERT_EQ(kinks.size(), 7u);
  for (std::size_t i = 0; i + 1 < kinks.size(); ++i) {  // the last one is the top (held above)
    SCOPED_TRACE(kinks[i]);
    const double dz_m = 1e-6;
    const AirProperties below = atm->At(kinks[i] - dz_m);
    const AirProperties above = atm->At(kinks[i] + dz_m);
    EXPECT_NEAR(above.temperature_K / below.temperature_K, 1.0, 1e-9);
    EXPECT_NEAR(above.pressure_Pa / below.pressure_Pa, 1.0, 1e-9);
    EXPECT_NEAR(above.density_kg_m3 / below.density_kg_m3, 1.0, 1e-9);
    // The lapse rate changes at every boundary, so the density gradient jumps (a kink).
    EXPECT_GT(std::abs(above.density_gradient_kg_m4 / below.density_gradient_kg_m4 - 1.0), 1e-3);
  }
}

TEST(UsStandard1976, KinksAreTheLayerBoundariesInGeometricAltitude) {
  const std::vector<double> kinks = MakeUsStandard1976()->KinkAltitudes();
  ASSERT_TRUE(std::is_sorted(kinks.begin(), kinks.end()));
  // 11 km and 20 km geopotential are 11.019 km and 20.063 km geometric.
  const auto contains = [&](double z_m) {
    return std::any_of(kinks.begin(), kinks.end(), [&](double k) { return std::abs(k - z_m) < 1; });
  };
  EXPECT_TRUE(contains(11019.07));
  EXPECT_TRUE(contains(20063.1));
  EXPECT_NEAR(kinks.back(), 86000, 1.0);  // 84.852 km geopotential, the top of the model
}

TEST(UsStandard1976, FirstLayerExtendsBelowSeaLevel) {
  const auto atm = MakeUsStandard1976();
  const double z_m = -400;
  const double h_m = kR0_m * z_m / (kR0_m + z_m);
  const double t_K = 288.15 - 0.0065 * h_m;
  const AirProperties air = atm->At(z_m);
  EXPECT_NEAR(air.temperature_K, t_K, 1e-9);
  EXPECT_NEAR(air.pressure_Pa, 101325 * std::pow(288.15 / t_K, 9.80665 / (287.05287 * -0.0065)),
              1e-6);
  EXPECT_GT(air.density_kg_m3, 1.225);
}

TEST(UsStandard1976, HeldAboveTheTop) {
  const auto atm = MakeUsStandard1976();
  const AirProperties top = atm->At(MakeUsStandard1976()->KinkAltitudes().back());
  const AirProperties high = atm->At(120000);
  EXPECT_DOUBLE_EQ(high.density_kg_m3, top.density_kg_m3);
  EXPECT_DOUBLE_EQ(high.temperature_K, top.temperature_K);
  EXPECT_EQ(high.density_gradient_kg_m4, 0.0);
  EXPECT_NEAR(top.temperature_K, 186.946, 0.001);  // standard, table 4: T_M at 84.852 km
}

// ------------------------------------------------------------------------------------------------
TEST(CubicFitAtmosphere, WithinTwoPercentOfTheStandardOver0To16Km) {
  const auto fit = MakeCubicFitAtmosphere();
  const auto standard = MakeUsStandard1976();
  double worst_rho = 0, worst_a = 0;
  for (double z_m = 0; z_m <= 20000; z_m += 50) {
    const AirProperties f = fit->At(z_m);
    const AirProperties s = standard->At(z_m);
    const double e_rho = std::abs(f.density_kg_m3 / s.density_kg_m3 - 1);
    const double e_a = std::abs(f.speed_of_sound_m_s / s.speed_of_sound_m_s - 1);
    if (z_m <= 16000) {
      EXPECT_LT(e_rho, 0.02) << z_m;
      EXPECT_LT(e_a, 0.02) << z_m;
    }
    worst_rho = std::max(worst_rho, e_rho);
    worst_a = std::max(worst_a, e_a);
  }
  // The bounds the fit's comment states for 0-20 km.
  EXPECT_LT(worst_rho, 0.0136);
  EXPECT_LT(worst_a, 0.0089);
}

TEST(CubicFitAtmosphere, GradientMatchesCentralDifferenceAndIsHeldAbove20Km) {
  const auto fit = MakeCubicFitAtmosphere();
  for (double z_m = -200; z_m <= 19900; z_m += 300) {
    const double fd = (fit->At(z_m + 1).density_kg_m3 - fit->At(z_m - 1).density_kg_m3) / 2.0;
    EXPECT_NEAR(fit->At(z_m).density_gradient_kg_m4 / fd, 1.0, 1e-7) << z_m;
  }
  EXPECT_EQ(fit->At(25000).density_kg_m3, fit->At(20000).density_kg_m3);
  EXPECT_EQ(fit->At(25000).density_gradient_kg_m4, 0.0);
  EXPECT_EQ(fit->KinkAltitudes(), std::vector<double>{20000});
}

TEST(CubicFitAtmosphere, TemperatureAndPressureFollowFromTheFittedQuantities) {
  const AirProperties air = MakeCubicFitAtmosphere()->At(5000);
  EXPECT_NEAR(air.speed_of_sound_m_s, std::sqrt(1.4 * 287.05287 * air.temperature_K), 1e-9);
  EXPECT_NEAR(air.pressure_Pa, air.density_kg_m3 * 287.05287 * air.temperature_K, 1e-6);
}

// ------------------------------------------------------------------------------------------------
std::vector<AtmosphereSample> ThreeRows() {
  return {{0, 1.2, 100000, 288, 340}, {1000, 1.0, 90000, 282, 336}, {3000, 0.8, 70000, 270, 330}};
}

TEST(TabulatedAtmosphere, ReproducesItsRows) {
  const auto rows = ThreeRows();
  const auto atm = MakeTabulatedAtmosphere(rows);
  for (const AtmosphereSample& s : rows) {
    const AirProperties air = atm->At(s.altitude_m);
    EXPECT_DOUBLE_EQ(air.density_kg_m3, s.density_kg_m3);
    EXPECT_DOUBLE_EQ(air.pressure_Pa, s.pressure_Pa);
    EXPECT_DOUBLE_EQ(air.temperature_K, s.temperature_K);
    EXPECT_DOUBLE_EQ(air.speed_of_sound_m_s, s.speed_of_sound_m_s);
  }
}

TEST(TabulatedAtmosphere, InterpolatesDensityLogLinearlyAndTheRestLinearly) {
  const auto atm = MakeTabulatedAtmosphere(ThreeRows());
  const double z_m = 1500;  // a quarter of the way from 1000 to 3000 m
  const AirProperties air = atm->At(z_m);
  EXPECT_NEAR(air.density_kg_m3, 1.0 * std::pow(0.8 / 1.0, 0.25), 1e-14);
  EXPECT_NEAR(air.density_kg_m3, std::exp(0.75 * std::log(1.0) + 0.25 * std::log(0.8)), 1e-14);
  EXPECT_NEAR(air.pressure_Pa, 85000, 1e-9);
  EXPECT_NEAR(air.temperature_K, 279, 1e-12);
  EXPECT_NEAR(air.speed_of_sound_m_s, 334.5, 1e-12);
  // Gradient of that interpolation: rho ln(rho_hi / rho_lo) / dz.
  EXPECT_NEAR(air.density_gradient_kg_m4, air.density_kg_m3 * std::log(0.8) / 2000, 1e-15);
  const double fd = (atm->At(z_m + 0.5).density_kg_m3 - atm->At(z_m - 0.5).density_kg_m3);
  EXPECT_NEAR(air.density_gradient_kg_m4 / fd, 1.0, 1e-7);
}

TEST(TabulatedAtmosphere, HoldsTheEndRowsAndKinksAtEveryRow) {
  const auto atm = MakeTabulatedAtmosphere(ThreeRows());
  EXPECT_DOUBLE_EQ(atm->At(-100).density_kg_m3, 1.2);
  EXPECT_DOUBLE_EQ(atm->At(5000).density_kg_m3, 0.8);
  EXPECT_DOUBLE_EQ(atm->At(5000).speed_of_sound_m_s, 330);
  EXPECT_EQ(atm->At(-100).density_gradient_kg_m4, 0.0);
  EXPECT_EQ(atm->At(5000).density_gradient_kg_m4, 0.0);
  // Interior rows join two segments; the end rows join a segment to the held value.
  EXPECT_EQ(atm->KinkAltitudes(), (std::vector<double>{0, 1000, 3000}));
}

TEST(TabulatedAtmosphere, OneRowIsConstantWithoutKinks) {
  const auto atm = MakeTabulatedAtmosphere({{500, 1.1, 95000, 285, 338}});
  EXPECT_DOUBLE_EQ(atm->At(0).density_kg_m3, 1.1);
  EXPECT_DOUBLE_EQ(atm->At(9000).speed_of_sound_m_s, 338);
  EXPECT_TRUE(atm->KinkAltitudes().empty());
}

TEST(TabulatedAtmosphereDeathTest, AbortsOnBrokenInvariants) {
  EXPECT_DEATH(MakeTabulatedAtmosphere({}), "at least one row");
  EXPECT_DEATH(MakeTabulatedAtmosphere({{0, 1.2, 0, 0, 340}, {0, 1.1, 0, 0, 340}}),
               "increase strictly");
  EXPECT_DEATH(MakeTabulatedAtmosphere({{0, 0.0, 0, 0, 340}}), "positive");
}

// The kept air is the atmosphere's own at every call: repeated, changed and repeated again
// altitudes, another atmosphere at the same altitude, and a NaN altitude (which equals none).
TEST(AirAtLastAltitude, GivesTheAtmospheresOwnAirAtEveryCall) {
  const std::unique_ptr<Atmosphere> standard = MakeUsStandard1976();
  const std::unique_ptr<Atmosphere> fit = MakeCubicFitAtmosphere();
  AirAtLastAltitude kept;
  auto expect_same = [](const AirProperties& a, const AirProperties& b, const char* what) {
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << what;
  };
  for (double z : {5000.0, 5000.0, 1200.5, 1200.5, 5000.0, -10.0}) {
    expect_same(kept.At(*standard, z), standard->At(z), "standard");
  }
  expect_same(kept.At(*fit, -10.0), fit->At(-10.0), "another atmosphere, same altitude");
  expect_same(kept.At(*standard, -10.0), standard->At(-10.0), "back to the first");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_same(kept.At(*standard, nan), standard->At(nan), "a NaN altitude");
  expect_same(kept.At(*standard, 3000.0), standard->At(3000.0), "after a NaN");
}

}  // namespace
}  // namespace parasim::physics
