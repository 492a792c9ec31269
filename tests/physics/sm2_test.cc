// The SM2 model's stages against independent statements of the physics: Newton's third law in
// the suspension, the joint's force balance, the payload's aerodynamics in total angle of attack
// (SM1's in the pitch plane, axisymmetric out of it), the Kirchhoff rows at rest in calm air,
// and the attitude conversions the canopy's initial state relies on.
#include "physics/sm2.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "physics/quaternion.h"
#include "test_utilities/fake_atmosphere.h"

namespace parasim::physics {
namespace {

using L1 = Sm1StateLayout;
using L2 = Sm2StateLayout;

Sm2Parameters TwoBridleParameters() {
  Sm2Parameters p;
  p.payload.reference_diameter_m = 1.0;
  LongitudinalCoefficients c;
  c.cx = 0.9;
  c.cz = 0.2;
  c.cm = 0.05;
  c.cmq = -0.3;
  p.payload.aero = AeroTable::Constant(c);
  p.payload.atmosphere = std::make_shared<testing::ConstantAtmosphere>(1.1);
  Sm2ParachuteParameters chute;
  chute.common.canopy_count = 1;
  chute.common.full_drag_area_m2 = 10;
  chute.common.porosity = 0.2;
  chute.common.inflated_radius_m = 1.5;
  chute.common.inflated_height_m = 0.9;
  chute.common.mass_kg = 4;
  chute.aero = CanopyAeroTable({{0, {0.6, 0, 0, -0.1}}, {90, {0, 0.4, -0.2, -0.1}}});
  chute.reference_length_m = 4;
  chute.inertia_kg_m2 = Eigen::Vector3d(6, 4, 4);
  Sm2SuspensionParameters& s = chute.suspension;
  s.lines_length_m = 3;
  s.riser_length_m = 4;
  s.riser_stiffness_N_m = 5e4;
  s.riser_damping_N_s_m = 500;
  s.bridle_attachments_B_m = {{1.0, 0.3, 0.0}, {1.0, -0.2, 0.25}};
  s.bridle_lengths_m = {1.0, 1.1};
  s.bridle_stiffness_N_m = 8e4;
  s.bridle_damping_N_s_m = 800;
  s.joint_regularisation_N_s_m = 0.5;
  p.parachutes.push_back(chute);
  return p;
}

Sm1Mode OpenMode() {
  Sm1Mode mode;
  mode.mass.mass_kg = 120;
  mode.mass.inertia_kg_m2 = Eigen::Vector3d(20, 30, 35).asDiagonal();
  mode.mass.cg_B_m = Eigen::Vector3d(0.3, 0.01, 0.02);
  ParachuteMode p;
  p.status = CanopyStatus::kOpen;
  p.stage = 0;
  p.fill = StageFill{0, 1, 0, 1, 2};
  p.bridles_left = 2;
  p.taut_elements = 0b111;
  p.taut = true;
  mode.parachutes.push_back(p);
  return mode;
}

// A generic state: payload descending with some rates, the canopy above it, every element
// stretched, all velocities different.
std::vector<double> GenericState(const Sm2Model& model, const Sm1Mode& mode) {
  std::vector<double> y(static_cast<size_t>(model.layout().size()), 0.0);
  const Quaternion e = QuaternionFromEuler(0.1, 1.3, 0.4);
  const Eigen::Vector3d w(0.2, -0.1, 0.15);
  for (int i = 0; i < 4; ++i) y[static_cast<size_t>(L1::kE0 + i)] = e[i];
  const Eigen::Vector3d v_B = EarthToBody(e) * Eigen::Vector3d(1.0, -0.5, 30.0);
  for (int i = 0; i < 3; ++i) {
    y[static_cast<size_t>(L1::kU + i)] = v_B[i];
    y[static_cast<size_t>(L1::kP + i)] = w[i];
  }
  y[L1::kDown] = -1000;
  y[L1::kPath] = 500;
  // Place the canopy at line stretch, then stretch everything by moving it up and giving it
  // its own motion.
  model.InitializeAtLineStretch(y.data(), mode, 0, 0, 0);
  const int b = L2::Base(0);
  y[static_cast<size_t>(b + L2::kCanopyPosition + 2)] -= 0.05;  // 5 cm higher
  y[static_cast<size_t>(b + L2::kJointPosition + 0)] += 0.01;
  y[static_cast<size_t>(b + L2::kJointPosition + 2)] -= 0.01;
  y[static_cast<size_t>(b + L2::kCanopyVelocity + 0)] -= 1.5;
  y[static_cast<size_t>(b + L2::kCanopyVelocity + 1)] += 0.3;
  y[static_cast<size_t>(b + L2::kCanopyRate + 2)] = 0.05;
  return y;
}

TEST(Sm2ModelTest, SuspensionForcesAreEqualAndOppositeAndTheJointBalances) {
  const Sm2Model model(TwoBridleParameters());
  Sm1Mode mode = OpenMode();
  const std::vector<double> y = GenericState(model, mode);
  Sm2Quantities q;
  model.ComputeQuantities(0, y.data(), mode, &q);
  // Taut exactly the stretched elements, as the simulation's switching keeps them.
  mode.parachutes[0].taut_elements = 0;
  for (int e = 0; e < 3; ++e) {
    if (q.canopies[0].elements[static_cast<size_t>(e)].elongation_m > 0) {
      Sm2Model::SetElementTaut(&mode.parachutes[0], e, true);
    }
  }
  model.ComputeQuantities(0, y.data(), mode, &q);
  const Sm2CanopyQuantities& c = q.canopies[0];
  EXPECT_GT(c.elements[0].tension_N, 10);
  EXPECT_GT(c.elements[1].tension_N + c.elements[2].tension_N, 10);
  const double scale = c.elements[0].tension_N;
  // The bridles' force on the payload has the moment about the CG of forces at the attachment
  // points; recompute it from the element tensions and the geometry alone.
  const Sm2SuspensionParameters& s = model.parameters().parachutes[0].suspension;
  const Eigen::Vector3d joint_E =
      Eigen::Map<const Eigen::Vector3d>(y.data() + L2::Base(0) + L2::kJointPosition);
  const Eigen::Vector3d r_p_E = Eigen::Map<const Eigen::Vector3d>(y.data() + L1::kNorth);
  Eigen::Vector3d moment_B = Eigen::Vector3d::Zero(), force_B = Eigen::Vector3d::Zero();
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d arm_B =
        s.bridle_attachments_B_m[static_cast<size_t>(k)] - mode.mass.cg_B_m;
    const Eigen::Vector3d point_E = r_p_E + q.payload.C_BE.transpose() * arm_B;
    const Eigen::Vector3d pull_B =
        q.payload.C_BE *
        ((joint_E - point_E).normalized() * c.elements[static_cast<size_t>(1 + k)].tension_N);
    force_B += pull_B;
    moment_B += arm_B.cross(pull_B);
  }
  EXPECT_LT((force_B - q.payload.riser_force_B_N).norm(), 1e-9 * scale);
  EXPECT_LT((moment_B - q.payload.riser_moment_B_Nm).norm(), 1e-9 * scale);
}

TEST(Sm2ModelTest, JointVelocityMakesTheElementForcesOnTheJointBalance) {
  const Sm2Model model(TwoBridleParameters());
  const Sm1Mode mode = OpenMode();
  const std::vector<double> y = GenericState(model, mode);
  Sm2Quantities q;
  model.ComputeQuantities(0, y.data(), mode, &q);
  const Sm2CanopyQuantities& c = q.canopies[0];
  const Sm2SuspensionParameters& s = model.parameters().parachutes[0].suspension;
  // Recompute each element's tension from the joint velocity by finite differences of the
  // element lengths (independent of the model's unit vectors): delta' = d|J - X| / dt.
  const Eigen::Vector3d joint_E =
      Eigen::Map<const Eigen::Vector3d>(y.data() + L2::Base(0) + L2::kJointPosition);
  const double h = 1e-6;
  // The riser's far end moves with the canopy: confluence point = centre + C^T (l, 0, 0).
  const Eigen::Vector3d centre_E =
      Eigen::Map<const Eigen::Vector3d>(y.data() + L2::Base(0) + L2::kCanopyPosition);
  const Eigen::Vector3d lines_C(s.lines_length_m, 0, 0);
  const Eigen::Vector3d far_E = centre_E + c.C_CE.transpose() * lines_C;
  const Eigen::Vector3d far_rate_E = c.C_CE.transpose() * (c.v_C_m_s + c.w_C_rad_s.cross(lines_C));
  // Central differences: the joint moves fast across the riser (it is massless and out of
  // lateral balance here), so the one-sided difference's O(h) term would show.
  const Eigen::Vector3d span_E = joint_E - far_E;
  const Eigen::Vector3d span_rate_E = c.joint_velocity_E_m_s - far_rate_E;
  const double rate =
      ((span_E + h * span_rate_E).norm() - (span_E - h * span_rate_E).norm()) / (2 * h);
  EXPECT_NEAR(c.elements[0].elongation_rate_m_s, rate, 1e-4);
  EXPECT_NEAR(c.elements[0].tension_N,
              s.riser_stiffness_N_m * c.elements[0].elongation_m + s.riser_damping_N_s_m * rate,
              0.1);
  // Balance on the joint: the three tensions along their directions plus the regulariser.
  Eigen::Vector3d balance = -c.elements[0].tension_N * (joint_E - far_E).normalized();
  const Eigen::Vector3d r_p_E = Eigen::Map<const Eigen::Vector3d>(y.data() + L1::kNorth);
  Eigen::Vector3d mean_rate_E = Eigen::Vector3d::Zero();
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d arm_B =
        s.bridle_attachments_B_m[static_cast<size_t>(k)] - mode.mass.cg_B_m;
    const Eigen::Vector3d point_E = r_p_E + q.payload.C_BE.transpose() * arm_B;
    balance -= c.elements[static_cast<size_t>(1 + k)].tension_N * (joint_E - point_E).normalized();
    mean_rate_E +=
        0.5 * (q.payload.v_E_m_s + q.payload.C_BE.transpose() * q.payload.w_B_rad_s.cross(arm_B));
  }
  const Eigen::Vector3d regulariser_E =
      s.joint_regularisation_N_s_m * (mean_rate_E - c.joint_velocity_E_m_s);
  EXPECT_LT((balance + regulariser_E).norm(), 1e-8 * c.elements[0].tension_N)
      << balance.transpose();
  // Newton's third law through the massless joint: what the suspension puts on canopy and
  // payload sums to the regulariser's force alone (which vanishes once the joint is in lateral
  // balance; here it is not, by construction).
  const Eigen::Vector3d on_canopy_E = c.C_CE.transpose() * c.suspension_force_C_N;
  const Eigen::Vector3d on_payload_E = q.payload.C_BE.transpose() * q.payload.riser_force_B_N;
  EXPECT_LT((on_canopy_E + on_payload_E - regulariser_E).norm(), 1e-8 * c.elements[0].tension_N);
}

TEST(Sm2ModelTest, PayloadAerodynamicsAreAxisymmetricInTotalAngleOfAttack) {
  // A table varying with alpha; the flow at a total angle of attack of 160 deg, first in the
  // pitch plane, then rolled about the body axis by phi: the force and moment roll with it.
  Sm2Parameters parameters = TwoBridleParameters();
  parameters.parachutes.clear();
  std::vector<AeroTableRow> rows;
  for (int a = 0; a <= 360; a += 10) {
    const double r = a * M_PI / 180;
    LongitudinalCoefficients c;
    c.cx = 1.0 + 0.2 * std::cos(r);
    c.cz = -0.5 * std::sin(r);
    c.cm = -0.1 * std::sin(r);
    c.cmq = -0.2;
    rows.push_back({static_cast<double>(a), c});
  }
  parameters.payload.aero = AeroTable(rows);
  parameters.payload.aero_reference_cg_B_m = Eigen::Vector3d(0.3, 0.01, 0.02);  // = the CG
  const Sm2Model model(parameters);
  Sm1Mode mode = OpenMode();
  mode.parachutes.clear();
  auto loads = [&](double phi) {
    std::vector<double> y(static_cast<size_t>(model.layout().size()), 0.0);
    y[L1::kE0] = 1;  // level attitude: body = Earth axes
    const double alpha_t = 160 * M_PI / 180, V = 50;
    const Eigen::Vector3d v(V * std::cos(alpha_t), V * std::sin(alpha_t) * std::sin(phi),
                            V * std::sin(alpha_t) * std::cos(phi));
    for (int i = 0; i < 3; ++i) y[static_cast<size_t>(L1::kU + i)] = v[i];
    y[L1::kDown] = -1000;
    Sm2Quantities q;
    model.ComputeQuantities(0, y.data(), mode, &q);
    return std::make_pair(q.payload.aero_force_B_N, q.payload.aero_moment_B_Nm);
  };
  const auto [f0, m0] = loads(0);
  // In the pitch plane: SM1's coefficients at alpha = atan2(w, u) = 160 deg.
  const double qS = 0.5 * 1.1 * 50 * 50 * M_PI / 4;
  const LongitudinalCoefficients c160 = parameters.payload.aero.Evaluate(160 * M_PI / 180);
  EXPECT_NEAR(f0.x(), qS * c160.cx, 1e-9 * qS);
  EXPECT_NEAR(f0.y(), 0, 1e-9 * qS);
  EXPECT_NEAR(f0.z(), qS * c160.cz, 1e-9 * qS);
  EXPECT_NEAR(m0.y(), qS * c160.cm, 1e-9 * qS);
  for (double phi_deg : {30.0, 90.0, -135.0}) {
    const double phi = phi_deg * M_PI / 180;
    const auto [f, m] = loads(phi);
    // Rolling the flow by phi about x (from z towards y) rolls the loads by the same rotation.
    const Eigen::Matrix3d roll =
        Eigen::AngleAxisd(-phi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    EXPECT_LT((f - roll * f0).norm(), 1e-9 * f0.norm()) << phi_deg;
    EXPECT_LT((m - roll * m0).norm(), 1e-9 * m0.norm()) << phi_deg;
  }
}

TEST(Sm2ModelTest, CanopyAtRestInCalmVacuumHasOnlyGravityInItsRows) {
  // No air (density 0: no aerodynamics, no added mass), every element slack, canopy at rest:
  // Kirchhoff's rows reduce to m v' = m g, I w' = 0.
  Sm2Parameters parameters = TwoBridleParameters();
  parameters.payload.atmosphere = std::make_shared<testing::ConstantAtmosphere>(0.0);
  const Sm2Model model(parameters);
  Sm1Mode mode = OpenMode();
  mode.parachutes[0].taut_elements = 0;
  std::vector<double> y = GenericState(model, mode);
  const int b = L2::Base(0);
  for (int i = 0; i < 3; ++i) {
    y[static_cast<size_t>(b + L2::kCanopyVelocity + i)] = 0;
    y[static_cast<size_t>(b + L2::kCanopyRate + i)] = 0;
  }
  std::vector<double> yp(y.size(), 0.0), r(y.size(), 0.0);
  Sm2Quantities q;
  model.Residual(0, y.data(), yp.data(), mode, &q, r.data());
  const Eigen::Matrix3d C_CE = q.canopies[0].C_CE;
  const Eigen::Vector3d gravity_C = C_CE * Eigen::Vector3d(0, 0, 4 * 9.80665);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r[static_cast<size_t>(b + L2::kCanopyVelocity + i)], -gravity_C[i], 1e-12);
    EXPECT_NEAR(r[static_cast<size_t>(b + L2::kCanopyRate + i)], 0, 1e-12);
  }
  for (const Sm2ElementQuantities& e : q.canopies[0].elements) EXPECT_EQ(e.tension_N, 0.0);
}

// The difference-quotient Jacobian's columns: ColumnResidual at a point that differs from
// BeginColumns' in component j alone gives the bits of Residual there, for every component of
// the payload, both canopies and both joints, in the order the integrator takes them, in reverse
// and shuffled (which restore the parts a column before changed), with a stowed parachute in
// between.
// The torsion about the riser axis (suspension_torsion.h) adds equal and opposite couples about
// that axis to canopy and payload, and nothing else.
TEST(Sm2ModelTest, TorsionAddsEqualAndOppositeCouplesAboutTheRiserAxis) {
  Sm2Parameters plain_parameters = TwoBridleParameters();
  Sm2Parameters twisted_parameters = plain_parameters;
  Sm2SuspensionParameters& s = twisted_parameters.parachutes[0].suspension;
  s.torsional_stiffness_N_m_rad = 40;
  s.torsion_radius_of_gyration_m = 0.03;
  s.torsional_damping_N_m_s_rad = 15;
  const Sm2Model plain(plain_parameters), twisted(twisted_parameters);
  const Sm1Mode mode = OpenMode();
  std::vector<double> y = GenericState(plain, mode);
  // Twist the canopy about its axis by 0.3 rad and spin it: a twist and a twist rate.
  const int b = L2::Base(0);
  Eigen::Map<Eigen::Vector4d> e(y.data() + b + L2::kCanopyQuaternion);
  e = QuaternionFromEarthToBody(
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      EarthToBody(Quaternion(e)));
  y[static_cast<size_t>(b + L2::kCanopyRate + 0)] = 0.4;
  Sm2Quantities q0, q1;
  plain.ComputeQuantities(0, y.data(), mode, &q0);
  twisted.ComputeQuantities(0, y.data(), mode, &q1);
  const Sm2CanopyQuantities &c0 = q0.canopies[0], &c1 = q1.canopies[0];
  const Eigen::Vector3d on_canopy_E =
      c1.C_CE.transpose() * (c1.suspension_moment_C_Nm - c0.suspension_moment_C_Nm);
  const Eigen::Vector3d on_payload_E =
      q1.payload.C_BE.transpose() * (q1.payload.riser_moment_B_Nm - q0.payload.riser_moment_B_Nm);
  EXPECT_GT(on_canopy_E.norm(), 1.0);
  EXPECT_LT((on_canopy_E + on_payload_E).norm(), 1e-9 * on_canopy_E.norm());
  // About the riser axis, of the size the twist and its rate give.
  const double k = 40 + c1.elements[0].tension_N * 0.03 * 0.03 / s.riser_length_m;
  EXPECT_NEAR(c1.twist_moment_Nm, -(k * c1.sin_twist + 15 * c1.twist_rate_rad_s), 1e-9);
  EXPECT_NEAR(std::abs(c1.twist_moment_Nm), on_canopy_E.norm(), 1e-9);
  EXPECT_NEAR(std::abs(c1.sin_twist), std::sin(0.3), 0.05);  // the riser is not quite on x_C
  // Forces unchanged.
  EXPECT_LT((c1.suspension_force_C_N - c0.suspension_force_C_N).norm(), 1e-12);
  EXPECT_LT((q1.payload.riser_force_B_N - q0.payload.riser_force_B_N).norm(), 1e-12);
}

TEST(Sm2ModelTest, ColumnResidualsAreTheResidualsBitsInAnyOrder) {
  Sm2Parameters parameters = TwoBridleParameters();
  parameters.parachutes[0].suspension.torsional_stiffness_N_m_rad = 40;  // torsion in the columns
  parameters.parachutes[0].suspension.torsion_radius_of_gyration_m = 0.03;
  parameters.parachutes[0].suspension.torsional_damping_N_m_s_rad = 15;
  parameters.parachutes.push_back(parameters.parachutes[0]);  // stowed
  parameters.parachutes.push_back(parameters.parachutes[0]);
  parameters.parachutes[2].suspension.riser_length_m = 6;
  parameters.parachutes[2].common.full_drag_area_m2 = 30;
  const Sm2Model model(parameters);
  Sm1Mode mode = OpenMode();
  mode.parachutes.push_back(mode.parachutes[0]);
  mode.parachutes[1].status = CanopyStatus::kStowed;
  mode.parachutes.push_back(mode.parachutes[0]);
  std::vector<double> y = GenericState(model, mode);
  model.InitializeAtLineStretch(y.data(), mode, 2, 0.5, 0);
  const int b2 = L2::Base(2);
  y[static_cast<size_t>(b2 + L2::kCanopyPosition + 2)] -= 0.08;
  y[static_cast<size_t>(b2 + L2::kCanopyRate + 0)] = 0.2;
  std::vector<double> yp(y.size());
  for (size_t i = 0; i < yp.size(); ++i) yp[i] = 0.01 * static_cast<double>(i % 7) - 0.02;

  Sm2Columns columns;
  model.BeginColumns(0.3, y.data(), mode, &columns);
  const int n = model.layout().size();
  std::vector<int> forward(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) forward[static_cast<size_t>(k)] = k;
  std::vector<int> backward(forward.rbegin(), forward.rend());
  std::vector<int> shuffled = forward;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(7));
  for (const std::vector<int>* order : {&forward, &backward, &shuffled}) {
    for (const int j : *order) {
      if (j >= L2::Base(1) && j < L2::Base(2)) continue;  // the stowed one's frozen block
      SCOPED_TRACE(::testing::Message() << "component " << j << ", order "
                                        << (order == &forward    ? "forward"
                                            : order == &backward ? "backward"
                                                                 : "shuffled"));
      std::vector<double> y_j = y, yp_j = yp;
      const double inc = 1e-7 * std::max(1.0, std::abs(y[static_cast<size_t>(j)]));
      y_j[static_cast<size_t>(j)] += inc;
      yp_j[static_cast<size_t>(j)] += 3.0 * inc;
      std::vector<double> expected(y.size()), got(y.size());
      Sm2Quantities q;
      model.Residual(0.3, y_j.data(), yp_j.data(), mode, &q, expected.data());
      model.ColumnResidual(0.3, y_j.data(), yp_j.data(), mode, j, &columns, got.data());
      for (size_t i = 0; i < expected.size(); ++i) {
        ASSERT_EQ(std::memcmp(&got[i], &expected[i], sizeof(double)), 0)
            << "row " << i << ": " << got[i] << " against " << expected[i];
      }
    }
  }
  // The unperturbed point's residual differs from a perturbed one's (the test sees the columns).
  std::vector<double> r0(y.size()), r1(y.size());
  Sm2Quantities q;
  model.Residual(0.3, y.data(), yp.data(), mode, &q, r0.data());
  std::vector<double> y_j = y;
  y_j[L1::kU] += 1e-3;
  model.ColumnResidual(0.3, y_j.data(), yp.data(), mode, L1::kU, &columns, r1.data());
  EXPECT_NE(r0[L1::kU], r1[L1::kU]);
}

TEST(QuaternionTest, FromEarthToBodyInvertsEarthToBodyAtEveryAttitudeIncludingVertical) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int i = 0; i < 200; ++i) {
    Quaternion e(angle(rng), angle(rng), angle(rng), angle(rng));
    e.normalize();
    if (e[0] < 0) e = -e;
    const Quaternion back = QuaternionFromEarthToBody(EarthToBody(e));
    EXPECT_LT((back - e).norm(), 1e-12);
  }
  // Axis straight down (pitch -90 deg), where Euler angles are singular.
  const Quaternion down = QuaternionFromEuler(0.3, -M_PI / 2, 1.1);
  EXPECT_LT((EarthToBody(QuaternionFromEarthToBody(EarthToBody(down))) - EarthToBody(down)).norm(),
            1e-12);
}

}  // namespace
}  // namespace parasim::physics
