#include "sim/trim.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mission/table_io.h"
#include "physics/atmosphere.h"
#include "sim/sm1_setup.h"

namespace parasim::sim {
namespace {

physics::Sm1Parameters ArdLikeParameters() {
  physics::Sm1Parameters p;
  p.reference_diameter_m = 2.8;
  p.aero =
      mission::LoadAeroTableCsv(std::string(PARASIM_SOURCE_DIR) + "/config/aero/ard_capsule.csv");
  p.aero_reference_cg_B_m = Eigen::Vector3d(0.812, 0, 0);
  p.atmosphere = physics::MakeUsStandard1976();
  return p;
}

physics::Sm1Mode ArdLikeMode() {
  physics::Sm1Mode mode;
  mode.mass.mass_kg = 2716;
  mode.mass.inertia_kg_m2 = Eigen::Vector3d(1970, 1750, 1570).asDiagonal();
  mode.mass.cg_B_m = Eigen::Vector3d(0.812, 0, 0.112);
  return mode;
}

TEST(TrimTest, StabilisedFallBalancesForcesAndMomentAndIsStaticallyStable) {
  const physics::Sm1Model model(ArdLikeParameters());
  const physics::Sm1Mode mode = ArdLikeMode();
  TrimRequest request;
  request.altitude_m = 14000;
  StatusOr<TrimResult> trim = TrimStabilisedFall(model, mode, request);
  ASSERT_TRUE(trim.ok()) << trim.status().ToString();
  const double weight = 2716 * 9.80665;
  EXPECT_LT(std::abs(trim->force_x_N), 1e-6 * weight);
  EXPECT_LT(std::abs(trim->force_z_N), 1e-6 * weight);
  EXPECT_LT(std::abs(trim->moment_N_m), 1e-6 * weight * 2.8);
  EXPECT_LT(trim->pitch_stiffness_N_m_rad, 0);
  // The CG offset of +0.04 d trims the synthetic table near the published 167 deg, and the
  // resulting lift tilts the fall away from the vertical by about atan(L/D).
  EXPECT_NEAR(trim->alpha_deg, 167.2, 1.0);
  const double lift_over_drag = 0.244 / 0.853;
  EXPECT_NEAR(trim->flight_path_angle_deg, -90 + std::atan(lift_over_drag) * 180 / M_PI, 1.5);
  // The speed is the terminal speed of the drag along the path.
  const double rho = physics::MakeUsStandard1976()->At(14000).density_kg_m3;
  const double v_terminal = std::sqrt(2 * weight / (rho * M_PI * 1.96 * 0.853));
  EXPECT_NEAR(trim->airspeed_m_s, v_terminal, 0.02 * v_terminal);
}

TEST(TrimTest, FixedFlightPathBalancesMomentAndAlongPathForce) {
  const physics::Sm1Model model(ArdLikeParameters());
  TrimRequest request;
  request.altitude_m = 10000;
  request.fix_flight_path = true;
  request.flight_path_angle_deg = -90;
  StatusOr<TrimResult> trim = TrimStabilisedFall(model, ArdLikeMode(), request);
  ASSERT_TRUE(trim.ok()) << trim.status().ToString();
  EXPECT_NEAR(trim->flight_path_angle_deg, -90, 1e-6);
  EXPECT_LT(std::abs(trim->moment_N_m), 1e-3);
  EXPECT_NEAR(trim->alpha_deg, 167.2, 1.0);
}

TEST(TrimTest, UnstableConfigurationIsReportedNotReturned) {
  // The blunt body's normal force acts 0.73 d ahead of the reference CG in the synthetic table
  // (dC_M/deps = -0.16, dC_Z/deps = -0.22): a CG 3 d further forward than that is unstable.
  const physics::Sm1Model model(ArdLikeParameters());
  physics::Sm1Mode mode = ArdLikeMode();
  mode.mass.cg_B_m = Eigen::Vector3d(0.812 - 2.8 * 3, 0, 0);
  TrimRequest request;
  request.altitude_m = 10000;
  StatusOr<TrimResult> trim = TrimStabilisedFall(model, mode, request);
  ASSERT_FALSE(trim.ok());
  EXPECT_EQ(trim.status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace parasim::sim
