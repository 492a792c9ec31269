#include "physics/sm1.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "physics/quaternion.h"
#include "test_utilities/fake_atmosphere.h"

namespace parasim::physics {
namespace {

using L = Sm1StateLayout;

Sm1Parameters Parameters(const AeroTable& table) {
  Sm1Parameters p;
  p.reference_diameter_m = 2.0;
  p.aero = table;
  p.aero_reference_cg_B_m = Eigen::Vector3d(0.6, 0.0, 0.0);
  p.atmosphere = std::make_shared<parasim::testing::ConstantAtmosphere>(0.5);
  return p;
}

Sm1Mode Mode(const Eigen::Vector3d& cg) {
  Sm1Mode mode;
  mode.mass.mass_kg = 1000;
  mode.mass.inertia_kg_m2 = Eigen::Vector3d(500, 400, 300).asDiagonal();
  mode.mass.cg_B_m = cg;
  return mode;
}

// A state with air-relative body velocity (u, v, w), rates and level attitude.
std::vector<double> State(const Eigen::Vector3d& v_B, const Eigen::Vector3d& w_B, int chutes = 0) {
  std::vector<double> y(static_cast<size_t>(L{chutes}.size()), 0.0);
  for (int i = 0; i < 3; ++i) {
    y[L::kU + i] = v_B[i];
    y[L::kP + i] = w_B[i];
  }
  y[L::kE0] = 1.0;
  y[L::kDown] = -5000;
  return y;
}

TEST(Sm1AerodynamicsTest, MomentAboutTheCurrentCgMatchesTheDirectComputation) {
  // C_M(cg) = C_M(ref) + C_Z (x_cg - x_ref) - C_X (z_cg - z_ref), in units of d (MODEL.md).
  LongitudinalCoefficients c;
  c.cx = 0.9;
  c.cz = 0.2;
  c.cm = -0.05;
  const Sm1Model model(Parameters(AeroTable::Constant(c)));
  const Eigen::Vector3d cg(0.9, 0.0, 0.15);
  const Sm1Mode mode = Mode(cg);
  const double V = 100;
  const std::vector<double> y =
      State(Eigen::Vector3d(-V * std::cos(0.2), 0, -V * std::sin(0.2)), Eigen::Vector3d::Zero());
  Sm1Quantities q;
  model.ComputeQuantities(0.0, y.data(), mode, &q);
  const double d = 2.0, S = M_PI * d * d / 4, qbar = 0.5 * 0.5 * V * V;
  const double x_ref = 0.6 / d, z_ref = 0.0, x_cg = 0.9 / d, z_cg = 0.15 / d;
  const double cm_cg = c.cm + c.cz * (x_cg - x_ref) - c.cx * (z_cg - z_ref);
  EXPECT_NEAR(q.aero_moment_B_Nm[1], qbar * S * d * cm_cg, 1e-9 * qbar * S * d);
  EXPECT_NEAR(q.aero_force_B_N[0], qbar * S * c.cx, 1e-9 * qbar * S);
  EXPECT_NEAR(q.aero_force_B_N[2], qbar * S * c.cz, 1e-9 * qbar * S);
}

TEST(Sm1AerodynamicsTest, PitchDampingUsesRateTimesDiameterOverSpeed) {
  LongitudinalCoefficients c;
  c.cmq = -0.4;
  c.czq = 0.3;
  const Sm1Model model(Parameters(AeroTable::Constant(c)));
  const Sm1Mode mode = Mode(Eigen::Vector3d(0.6, 0, 0));  // at the reference CG
  const double V = 80, q_rate = 0.25;
  const std::vector<double> y = State(Eigen::Vector3d(-V, 0, 0), Eigen::Vector3d(0, q_rate, 0));
  Sm1Quantities q;
  model.ComputeQuantities(0.0, y.data(), mode, &q);
  const double d = 2.0, S = M_PI, half_rho_V_S = 0.5 * 0.5 * V * S;
  EXPECT_NEAR(q.aero_moment_B_Nm[1], half_rho_V_S * d * c.cmq * q_rate * d, 1e-9);
  EXPECT_NEAR(q.aero_force_B_N[2], half_rho_V_S * c.czq * q_rate * d, 1e-9);
}

TEST(Sm1AerodynamicsTest, LateralPlaneIsThePitchPlaneRotated) {
  // An axisymmetric body: sideslip beta gives the side force and yawing moment that the same
  // angle in the pitch plane gives as normal force and pitching moment (with the signs of a
  // -90 deg rotation about x: Y = Z, N = -M).
  std::vector<AeroTableRow> rows;
  for (int a = 90; a <= 270; a += 10) {
    const double eps = (a - 180) * M_PI / 180;
    rows.push_back({static_cast<double>(a), {0.9, -0.2 * std::sin(eps), -0.15 * std::sin(eps)}});
  }
  const Sm1Model model(Parameters(AeroTable(rows)));
  const Sm1Mode mode = Mode(Eigen::Vector3d(0.6, 0, 0));
  const double V = 50, angle = 0.15;
  Sm1Quantities pitch, yaw;
  const std::vector<double> y_pitch =
      State(Eigen::Vector3d(-V * std::cos(angle), 0, V * std::sin(angle)), Eigen::Vector3d::Zero());
  const std::vector<double> y_yaw =
      State(Eigen::Vector3d(-V * std::cos(angle), V * std::sin(angle), 0), Eigen::Vector3d::Zero());
  model.ComputeQuantities(0.0, y_pitch.data(), mode, &pitch);
  model.ComputeQuantities(0.0, y_yaw.data(), mode, &yaw);
  Sm1Model::CompleteOutputAngles(&yaw);
  EXPECT_NEAR(yaw.beta_rad, angle, 1e-12);
  // The parachute equation's sin(gamma_air), computed without the angle, is the angle's sine.
  EXPECT_NEAR(yaw.sin_air_flight_path, std::sin(Sm1Model::AirFlightPathRad(yaw)), 1e-15);
  EXPECT_NEAR(yaw.aero_force_B_N[1], pitch.aero_force_B_N[2], 1e-9);
  EXPECT_NEAR(yaw.aero_moment_B_Nm[2], -pitch.aero_moment_B_Nm[1], 1e-9);
  EXPECT_NEAR(yaw.aero_moment_B_Nm[0], 0.0, 1e-12);  // C_l = 0 in SM1
  // And the restoring sense: both turn the heat shield back into the flow.
  // alpha = 180 - angle (w > 0 with u < 0): the moment raises alpha back (M > 0), and the
  // yawing moment turns the heat shield into the sideslip.
  EXPECT_GT(pitch.aero_moment_B_Nm[1], 0);
}

TEST(Sm1AerodynamicsTest, SphereDragIsAlongTheAirVelocityWhateverTheSideslip) {
  // A sphere (C_D along the air velocity, NASA/TM-2015-218675 check case 6): |F| = 1/2 rho V^2
  // S C_D at any attitude, opposite to the air velocity; no moment about its centre.
  Sm1Parameters p = Parameters(AeroTable::Constant({}));
  p.aero_options.cd = 0.47;
  p.aero_reference_cg_B_m.setZero();
  const Sm1Model model(p);
  const Sm1Mode mode = Mode(Eigen::Vector3d::Zero());
  const double S = M_PI, rho = 0.5;
  for (const Eigen::Vector3d& v_B : {Eigen::Vector3d(-60, 0, 0), Eigen::Vector3d(-40, 30, 20),
                                     Eigen::Vector3d(5, -70, 1), Eigen::Vector3d(0, 0, 55)}) {
    const std::vector<double> y = State(v_B, Eigen::Vector3d::Zero());
    Sm1Quantities q;
    model.ComputeQuantities(0.0, y.data(), mode, &q);
    const double V = v_B.norm();
    EXPECT_NEAR(q.aero_force_B_N.norm(), 0.5 * rho * V * V * S * 0.47, 1e-9 * V * V);
    EXPECT_NEAR(q.aero_force_B_N.normalized().dot(v_B.normalized()), -1.0, 1e-12);
    EXPECT_NEAR(q.aero_moment_B_Nm.norm(), 0.0, 1e-9);
  }
}

TEST(Sm1AerodynamicsTest, PerAxisLengthsAndHalfLengthRatesGiveAircraftDamping) {
  // The NASA brick (NASA/TM-2015-218675, case 3): L = qbar S b C_lp p b / 2V,
  // M = qbar S c C_mq q c / 2V, N = qbar S b C_nr r b / 2V, with C_nr of its own.
  LongitudinalCoefficients c;
  c.clp = -1.0;
  c.cmq = -0.8;
  Sm1Parameters p = Parameters(AeroTable::Constant(c));
  p.aero_options.area_m2 = 0.0206;
  p.aero_options.span_m = 0.1016;
  p.aero_options.chord_m = 0.2032;
  p.aero_options.half_length_rates = true;
  p.aero_options.cnr = -0.6;
  const Sm1Model model(p);
  const Sm1Mode mode = Mode(Eigen::Vector3d(0.6, 0, 0));  // at the reference CG
  const double V = 90, rho = 0.5;
  const Eigen::Vector3d w(0.3, -0.5, 0.7);
  const std::vector<double> y = State(Eigen::Vector3d(-V, 0, 0), w);
  Sm1Quantities q;
  model.ComputeQuantities(0.0, y.data(), mode, &q);
  const double qbar_S = 0.5 * rho * V * V * 0.0206, b = 0.1016, cc = 0.2032;
  EXPECT_NEAR(q.aero_moment_B_Nm[0], qbar_S * b * -1.0 * w[0] * b / (2 * V), 1e-12);
  EXPECT_NEAR(q.aero_moment_B_Nm[1], qbar_S * cc * -0.8 * w[1] * cc / (2 * V), 1e-12);
  EXPECT_NEAR(q.aero_moment_B_Nm[2], qbar_S * b * -0.6 * w[2] * b / (2 * V), 1e-12);
}

TEST(Sm1AerodynamicsTest, SideslipDerivativesActPerRadianOfBeta) {
  Sm1Parameters p = Parameters(AeroTable::Constant({}));
  p.aero_options.cy_beta = -0.5;
  p.aero_options.cl_beta = -0.1;
  p.aero_options.cn_beta = 0.2;
  p.aero_reference_cg_B_m.setZero();
  const Sm1Model model(p);
  const Sm1Mode mode = Mode(Eigen::Vector3d::Zero());
  const double V = 70, beta = 0.1, rho = 0.5, d = 2.0, S = M_PI;
  const std::vector<double> y =
      State(Eigen::Vector3d(V * std::cos(beta), V * std::sin(beta), 0), Eigen::Vector3d::Zero());
  Sm1Quantities q;
  model.ComputeQuantities(0.0, y.data(), mode, &q);
  const double qbar_S = 0.5 * rho * V * V * S;
  EXPECT_NEAR(q.aero_force_B_N[1], qbar_S * -0.5 * beta, 1e-9);
  EXPECT_NEAR(q.aero_moment_B_Nm[0], qbar_S * d * -0.1 * beta, 1e-9);
  EXPECT_NEAR(q.aero_moment_B_Nm[2], qbar_S * d * 0.2 * beta, 1e-9);
}

// A 1-D capsule-like table over 90-270 deg every 30 deg with coefficients that vary from row to
// row (no symmetry assumed of them), for the comparisons below.
std::vector<AeroTableRow> VaryingRows() {
  std::vector<AeroTableRow> rows;
  for (int i = 0; i <= 6; ++i) {
    const double k = i - 3.0;
    AeroTableRow row;
    row.alpha_deg = 90.0 + 30.0 * i;
    row.c.cx = 0.9 - 0.05 * k * k;
    row.c.cz = -0.12 * k;
    row.c.cm = 0.03 * k - 0.004 * k * k;
    row.c.cxq = 0.01 * k;
    row.c.czq = -0.2 + 0.02 * k;
    row.c.cmq = -0.1 - 0.01 * k * k;
    row.c.clp = -0.02 + 0.003 * k;
    rows.push_back(row);
  }
  return rows;
}

// Air velocity at angle of attack alpha = atan2(w, u) and sideslip beta = asin(v / V).
Eigen::Vector3d AirVelocity(double V, double alpha_deg, double beta_deg) {
  const double a = alpha_deg * M_PI / 180, b = beta_deg * M_PI / 180;
  return V * Eigen::Vector3d(std::cos(b) * std::cos(a), std::sin(b), std::cos(b) * std::sin(a));
}

void ExpectSameLoads(const Sm1Model& a, const Sm1Model& b, const Eigen::Vector3d& v_B,
                     const Eigen::Vector3d& w_B) {
  const Sm1Mode mode = Mode(Eigen::Vector3d(0.8, 0.05, -0.1));
  const std::vector<double> y = State(v_B, w_B);
  Sm1Quantities qa, qb;
  a.ComputeQuantities(0.0, y.data(), mode, &qa);
  b.ComputeQuantities(0.0, y.data(), mode, &qb);
  const double scale = 0.5 * 0.5 * v_B.squaredNorm() * M_PI;  // qbar S, d = 2 m
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(qa.aero_force_B_N[i], qb.aero_force_B_N[i], 1e-9 * scale) << "force " << i;
    EXPECT_NEAR(qa.aero_moment_B_Nm[i], qb.aero_moment_B_Nm[i], 1e-9 * scale) << "moment " << i;
  }
}

TEST(Sm1AerodynamicsTest, TableLateralColumnsGiveTheLoadsOfTheEquivalentConstants) {
  // The same lateral derivatives on every row of the table, or as the mission's constants
  // (PayloadAeroOptions): the same forces and moments at any attitude and rate.
  LateralDerivatives d;
  d.cnr = -0.4;
  d.cy_beta = -0.3;
  d.cl_beta = -0.05;
  d.cn_beta = 0.12;
  d.cd = 0.1;
  const std::vector<AeroTableRow> rows = VaryingRows();
  LateralColumns all;
  all.cnr = all.cy_beta = all.cl_beta = all.cn_beta = all.cd = true;
  const Sm1Model tabulated(Parameters(
      AeroTable::WithLateral(rows, std::vector<LateralDerivatives>(rows.size(), d), all)));
  Sm1Parameters p = Parameters(AeroTable(rows));
  p.aero_options.cnr = d.cnr;
  p.aero_options.cy_beta = d.cy_beta;
  p.aero_options.cl_beta = d.cl_beta;
  p.aero_options.cn_beta = d.cn_beta;
  p.aero_options.cd = d.cd;
  const Sm1Model constants(p);
  const Eigen::Vector3d w_B(0.2, -0.3, 0.5);
  for (const auto& [alpha, beta] : {std::pair{180.0, 0.0}, std::pair{165.0, 8.0},
                                    std::pair{200.0, -20.0}, std::pair{120.0, 35.0}}) {
    ExpectSameLoads(tabulated, constants, AirVelocity(80, alpha, beta), w_B);
  }
}

TEST(Sm1AerodynamicsTest, TableLateralColumnsAreFunctionsOfThePitchPlaneAlpha) {
  // C_nr varies with alpha, the rest of the lateral columns not held: at alpha = 165 deg,
  // halfway between the rows at 150 and 180, the table acts as the constant C_nr halfway
  // between their values, whatever the sideslip; the columns not held keep the symmetry rule.
  const std::vector<AeroTableRow> rows = VaryingRows();
  std::vector<LateralDerivatives> lateral(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    lateral[i].cnr = -0.2 - 0.1 * static_cast<double>(i);
  LateralColumns cnr_only;
  cnr_only.cnr = true;
  const Sm1Model tabulated(Parameters(AeroTable::WithLateral(rows, lateral, cnr_only)));
  Sm1Parameters p = Parameters(AeroTable(rows));
  p.aero_options.cnr = 0.5 * (lateral[2].cnr + lateral[3].cnr);  // rows at 150 and 180 deg
  const Sm1Model constants(p);
  for (const double beta : {0.0, 10.0, -25.0}) {
    ExpectSameLoads(tabulated, constants, AirVelocity(60, 165.0, beta),
                    Eigen::Vector3d(0.1, 0.2, -0.6));
  }
}

TEST(Sm1AerodynamicsTest, TwoDimensionalTableFromTheSymmetryRuleReproducesTheOneDimensional) {
  // The 2-D table built node by node from the two-plane rule (sm1.cc, stage 3): longitudinal
  // coefficients at alpha, lateral ones at the lateral-plane angle 180 deg - beta (|alpha - 180|
  // < 90 deg, heat shield first), C_l = 0. On the 1-D table's knots (alpha) and their images
  // 180 - alpha (beta) the rule is linear in each cell, so bilinear interpolation is exact.
  const std::vector<AeroTableRow> rows = VaryingRows();
  const AeroTable one_d(rows);
  std::vector<double> alpha_deg, beta_deg;
  for (const AeroTableRow& r : rows) alpha_deg.push_back(r.alpha_deg);
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) beta_deg.push_back(180.0 - it->alpha_deg);
  std::vector<CoupledCoefficients> nodes;
  for (const double a : alpha_deg) {
    for (const double b : beta_deg) {
      const LongitudinalCoefficients lon = one_d.Evaluate(a * M_PI / 180);
      const LongitudinalCoefficients lat = one_d.Evaluate((180.0 - b) * M_PI / 180);
      CoupledCoefficients c;
      c.cx = lon.cx;
      c.cz = lon.cz;
      c.cm = lon.cm;
      c.cxq = lon.cxq;
      c.czq = lon.czq;
      c.cmq = lon.cmq;
      c.clp = lon.clp;
      c.cy = lat.cz;
      c.cyr = -lat.czq;
      c.cn = -lat.cm;
      c.cnr = lat.cmq;
      nodes.push_back(c);
    }
  }
  Sm1Parameters p = Parameters(AeroTable::Constant({}));
  p.aero_2d = std::make_shared<const AeroTable2D>(alpha_deg, beta_deg, nodes);
  const Sm1Model two_d(p);
  const Sm1Model reference(Parameters(one_d));
  const Eigen::Vector3d w_B(0.3, -0.4, 0.25);
  for (const auto& [alpha, beta] :
       {std::pair{180.0, 0.0}, std::pair{172.5, 4.0}, std::pair{205.0, -17.0},
        std::pair{133.0, 41.0}, std::pair{250.0, -70.0}, std::pair{100.0, 85.0}}) {
    ExpectSameLoads(two_d, reference, AirVelocity(75, alpha, beta), w_B);
  }
}

TEST(Sm1ResidualTest, ZeroForTheDerivativesOfAFreeFall) {
  // No aerodynamics (zero coefficients): u' = g along the body axis that points down.
  const Sm1Model model(Parameters(AeroTable::Constant({})));
  const Sm1Mode mode = Mode(Eigen::Vector3d(0.6, 0, 0));
  std::vector<double> y = State(Eigen::Vector3d(0, 0, 10), Eigen::Vector3d::Zero());
  std::vector<double> yp(y.size(), 0.0), r(y.size(), 0.0);
  yp[L::kW] = 9.80665;  // body z is down at level attitude
  yp[L::kDown] = 10;    // z' = w
  yp[L::kPath] = 10;    // s' = V
  Sm1Quantities q;
  model.Residual(0.0, y.data(), yp.data(), mode, &q, r.data());
  for (double value : r) EXPECT_NEAR(value, 0.0, 1e-12);
}

TEST(Sm1ResidualTest, RiserPullsAgainstTheAirVelocityAtTheAttachment) {
  Sm1Parameters p = Parameters(AeroTable::Constant({}));
  Sm1ParachuteParameters chute;
  chute.full_drag_area_m2 = 10;
  chute.mass_kg = 5;
  chute.unstretched_length_m = 20;
  chute.attachment_B_m = Eigen::Vector3d(2.0, 0, 0);
  p.parachutes.push_back(chute);
  const Sm1Model model(p);
  Sm1Mode mode = Mode(Eigen::Vector3d(0.6, 0, 0.1));
  ParachuteMode pm;
  pm.status = CanopyStatus::kOpen;
  pm.taut = true;
  pm.stiffness_N_m = 1000;
  pm.damping_N_s_m = 0;
  pm.fill = StageFill{0, 1, 1, 1, 2};
  mode.parachutes.push_back(pm);
  const double V = 30;
  std::vector<double> y =
      State(Eigen::Vector3d(-V * std::cos(0.1), 0, -V * std::sin(0.1)), Eigen::Vector3d::Zero(), 1);
  y[L::Separation(0)] = 20.5;  // 0.5 m stretch
  y[L::ParachuteSpeed(0)] = V;
  Sm1Quantities q;
  model.ComputeQuantities(0.0, y.data(), mode, &q);
  EXPECT_NEAR(q.parachutes[0].riser_force_N, 500.0, 1e-9);
  const Eigen::Vector3d expected_force =
      -500.0 * Eigen::Vector3d(-std::cos(0.1), 0, -std::sin(0.1));
  EXPECT_LT((q.riser_force_B_N - expected_force).norm(), 1e-9);
  const Eigen::Vector3d arm = Eigen::Vector3d(2.0, 0, 0) - Eigen::Vector3d(0.6, 0, 0.1);
  EXPECT_LT((q.riser_moment_B_Nm - arm.cross(expected_force)).norm(), 1e-9);
}

}  // namespace
}  // namespace parasim::physics
