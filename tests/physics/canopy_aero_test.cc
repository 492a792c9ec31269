// Tests of server/physics/canopy_aero.cc: the table interpolates, and the loads follow the
// conventions of canopy_aero.h (axial drag on the axis, normal force against the cross-flow, a
// stable table restores alike in every roll plane, damping opposes the rates, never NaN).
#include "physics/canopy_aero.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <vector>

namespace parasim::physics {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Rad(double deg) { return deg * kPi / 180.0; }

constexpr double kRho = 1.1;   // kg/m^3
constexpr double kS0 = 20.0;   // m^2
constexpr double kD0 = 5.046;  // m, about sqrt(4 S0 / pi)

/// A stable canopy of the shipped tables' shape: C_T = 0.55 cos^2 a (a <= 90), C_N = 0.3 sin a,
/// C_m = -0.25 sin a, C_mq = -0.1, every 5 deg.
CanopyAeroTable StableTable() {
  std::vector<CanopyAeroRow> rows;
  for (int i = 0; i <= 36; ++i) {
    const double a_deg = 5.0 * i;
    const double a = Rad(a_deg);
    const double ct =
        a_deg <= 90 ? 0.55 * std::cos(a) * std::cos(a) : -0.25 * std::cos(a) * std::cos(a);
    rows.push_back({a_deg, {ct, 0.3 * std::sin(a), -0.25 * std::sin(a), -0.1}});
  }
  return CanopyAeroTable(std::move(rows));
}

/// Air-relative velocity of speed V at total angle of attack alpha and aerodynamic roll phi.
Eigen::Vector3d Velocity(double speed_m_s, double alpha_deg, double phi_deg) {
  const double a = Rad(alpha_deg);
  const double p = Rad(phi_deg);
  return speed_m_s *
         Eigen::Vector3d(std::cos(a), std::sin(a) * std::sin(p), std::sin(a) * std::cos(p));
}

double TotalAlpha(const Eigen::Vector3d& v) { return std::acos(v.x() / v.norm()); }

bool AllFinite(const CanopyAeroLoads& l) {
  return l.force_C_N.allFinite() && l.moment_C_Nm.allFinite() && std::isfinite(l.alpha_t_rad);
}

// ------------------------------------------------------------------------------------------------
TEST(CanopyAeroTable, InterpolatesLinearlyAndHoldsTheEnds) {
  const CanopyAeroTable table(
      {{0, {0.5, 0.0, 0.0, -0.1}}, {20, {0.4, 0.2, -0.1, -0.3}}, {180, {-0.2, 0.0, 0.0, 0.1}}});
  for (const CanopyAeroRow& row : table.rows()) {
    const CanopyCoefficients c = table.Evaluate(Rad(row.alpha_deg));
    EXPECT_NEAR(c.ct, row.c.ct, 1e-12);
    EXPECT_NEAR(c.cn, row.c.cn, 1e-12);
    EXPECT_NEAR(c.cm, row.c.cm, 1e-12);
    EXPECT_NEAR(c.cmq, row.c.cmq, 1e-12);
  }
  const CanopyCoefficients quarter = table.Evaluate(Rad(5));
  EXPECT_NEAR(quarter.ct, 0.475, 1e-12);
  EXPECT_NEAR(quarter.cn, 0.05, 1e-12);
  EXPECT_NEAR(quarter.cm, -0.025, 1e-12);
  EXPECT_NEAR(quarter.cmq, -0.15, 1e-12);
  EXPECT_NEAR(table.Evaluate(Rad(100)).ct, 0.1, 1e-12);  // midway between 20 and 180 deg
  // Ends held, also outside [0, pi] and for NaN.
  EXPECT_EQ(table.Evaluate(-0.3).ct, 0.5);
  EXPECT_EQ(table.Evaluate(4.0).ct, -0.2);
  EXPECT_EQ(table.Evaluate(std::nan("")).ct, 0.5);
}

TEST(CanopyAeroTable, ConstantAndDefault) {
  const CanopyAeroTable constant = CanopyAeroTable::Constant({0.6, 0.1, -0.2, -0.3});
  for (double deg : {0.0, 33.0, 180.0}) {
    EXPECT_EQ(constant.Evaluate(Rad(deg)).ct, 0.6);
    EXPECT_EQ(constant.Evaluate(Rad(deg)).cmq, -0.3);
  }
  EXPECT_EQ(CanopyAeroTable().Evaluate(1.0).ct, 0.0);
}

TEST(CanopyAeroLoadsAt, AnglesFollowTheConvention) {
  const CanopyAeroTable table = StableTable();
  const Eigen::Vector3d v(3.0, -4.0, 12.0);
  const CanopyAeroLoads l = CanopyAeroLoadsAt(table, v, Eigen::Vector3d::Zero(), kRho, kS0, kD0);
  EXPECT_NEAR(l.alpha_t_rad, std::acos(3.0 / 13.0), 1e-14);
  // The normal force -C_N (0, sin phi, cos phi) (C_N > 0 here) in the roll plane atan2(v, w).
  EXPECT_NEAR(std::atan2(-l.force_C_N.y(), -l.force_C_N.z()), std::atan2(-4.0, 12.0), 1e-14);
}

TEST(CanopyAeroLoadsAt, AlongTheAxisIsPureAxialDrag) {
  const CanopyAeroTable table = StableTable();
  const double speed = 40.0;
  const CanopyAeroLoads l = CanopyAeroLoadsAt(table, Eigen::Vector3d(speed, 0, 0),
                                              Eigen::Vector3d::Zero(), kRho, kS0, kD0);
  const double drag = 0.5 * kRho * speed * speed * kS0 * 0.55;
  EXPECT_NEAR(l.force_C_N.x(), -drag, 1e-9 * drag);  // opposes the velocity
  EXPECT_EQ(l.force_C_N.y(), 0.0);
  EXPECT_EQ(l.force_C_N.z(), 0.0);
  EXPECT_EQ(l.moment_C_Nm.norm(), 0.0);
  EXPECT_EQ(l.alpha_t_rad, 0.0);
}

TEST(CanopyAeroLoadsAt, NormalForceLiesInThePlaneOfVelocityAndAxisAndOpposesTheCrossFlow) {
  const CanopyAeroTable table = StableTable();
  const double speed = 30.0;
  const double q_s = 0.5 * kRho * speed * speed * kS0;
  for (double phi_deg : {0.0, 40.0, 90.0, 180.0, -120.0}) {
    for (double alpha_deg : {10.0, 30.0, 75.0, 135.0}) {
      SCOPED_TRACE(testing::Message() << "alpha " << alpha_deg << " phi " << phi_deg);
      const Eigen::Vector3d v = Velocity(speed, alpha_deg, phi_deg);
      const CanopyAeroLoads l =
          CanopyAeroLoadsAt(table, v, Eigen::Vector3d::Zero(), kRho, kS0, kD0);
      const CanopyCoefficients c = table.Evaluate(Rad(alpha_deg));
      // In the plane spanned by the axis and the velocity: no component along x cross v.
      const Eigen::Vector3d normal_of_plane = Eigen::Vector3d::UnitX().cross(v).normalized();
      EXPECT_NEAR(l.force_C_N.dot(normal_of_plane), 0.0, 1e-9 * q_s);
      // The transverse part opposes the cross-flow (v, w), with magnitude q S0 C_N.
      const Eigen::Vector3d cross_flow(0.0, v.y(), v.z());
      const Eigen::Vector3d transverse(0.0, l.force_C_N.y(), l.force_C_N.z());
      EXPECT_NEAR(transverse.dot(cross_flow.normalized()), -q_s * c.cn, 1e-9 * q_s);
      EXPECT_NEAR(l.force_C_N.x(), -q_s * c.ct, 1e-9 * q_s);
    }
  }
}

TEST(CanopyAeroLoadsAt, StableTableRestoresAlikeInEveryRollPlane) {
  const CanopyAeroTable table = StableTable();
  const double speed = 25.0;
  for (double alpha_deg : {5.0, 20.0, 60.0, 120.0, 170.0}) {
    double magnitude_at_phi_0 = 0.0;
    for (double phi_deg : {0.0, 90.0, 45.0, -90.0, 180.0}) {
      SCOPED_TRACE(testing::Message() << "alpha " << alpha_deg << " phi " << phi_deg);
      const Eigen::Vector3d v = Velocity(speed, alpha_deg, phi_deg);
      const CanopyAeroLoads l =
          CanopyAeroLoadsAt(table, v, Eigen::Vector3d::Zero(), kRho, kS0, kD0);
      // Turning the canopy about the moment (at a rate along it) must reduce alpha_t: in frame C
      // the velocity of the still air changes by dv/dt = -omega x v.
      const Eigen::Vector3d omega = l.moment_C_Nm.normalized();
      const double dt = 1e-6;
      EXPECT_LT(TotalAlpha(v - dt * omega.cross(v)), TotalAlpha(v));
      EXPECT_EQ(l.moment_C_Nm.x(), 0.0);
      if (phi_deg == 0.0) {
        EXPECT_LT(l.moment_C_Nm.y(), 0.0);  // cross-flow in +z: nose (x) back down about y
        magnitude_at_phi_0 = l.moment_C_Nm.norm();
      } else {
        EXPECT_NEAR(l.moment_C_Nm.norm(), magnitude_at_phi_0, 1e-9 * magnitude_at_phi_0);
      }
      if (phi_deg == 90.0) {
        EXPECT_GT(l.moment_C_Nm.z(), 0.0);  // cross-flow in +y: about z
      }
    }
  }
}

TEST(CanopyAeroLoadsAt, StaticMomentIsQS0D0Cm) {
  const CanopyAeroTable table = StableTable();
  const double speed = 25.0;
  const CanopyAeroLoads l =
      CanopyAeroLoadsAt(table, Velocity(speed, 20.0, 0.0), Eigen::Vector3d::Zero(), kRho, kS0, kD0);
  const double expected = 0.5 * kRho * speed * speed * kS0 * kD0 * table.Evaluate(Rad(20)).cm;
  EXPECT_NEAR(l.moment_C_Nm.y(), expected, 1e-9 * std::abs(expected));
  EXPECT_EQ(l.moment_C_Nm.z(), 0.0);
}

TEST(CanopyAeroLoadsAt, DampingOpposesTheTransverseRatesAndIgnoresSpin) {
  const CanopyAeroTable table = StableTable();
  const double speed = 20.0;
  const Eigen::Vector3d rates(0.7, 0.3, -0.5);
  const CanopyAeroLoads l =
      CanopyAeroLoadsAt(table, Eigen::Vector3d(speed, 0, 0), rates, kRho, kS0, kD0);
  // At alpha 0 there is no static moment: all of it is damping, rho V S0 D0^2 C_mq (0, q, r) / 2.
  const double k = 0.5 * kRho * speed * kS0 * kD0 * kD0 * -0.1;
  EXPECT_EQ(l.moment_C_Nm.x(), 0.0);
  EXPECT_NEAR(l.moment_C_Nm.y(), k * 0.3, 1e-9 * std::abs(k));
  EXPECT_NEAR(l.moment_C_Nm.z(), k * -0.5, 1e-9 * std::abs(k));
  EXPECT_LT(l.moment_C_Nm.dot(rates), 0.0);
  // Isotropic: the same rate about y or z is damped alike.
  const double about_y = CanopyAeroLoadsAt(table, Eigen::Vector3d(speed, 0, 0),
                                           Eigen::Vector3d(0, 0.4, 0), kRho, kS0, kD0)
                             .moment_C_Nm.y();
  const double about_z = CanopyAeroLoadsAt(table, Eigen::Vector3d(speed, 0, 0),
                                           Eigen::Vector3d(0, 0, 0.4), kRho, kS0, kD0)
                             .moment_C_Nm.z();
  EXPECT_DOUBLE_EQ(about_y, about_z);
}

TEST(CanopyAeroLoadsAt, NoLoadAtZeroAirspeed) {
  const CanopyAeroTable table = StableTable();
  const CanopyAeroLoads l = CanopyAeroLoadsAt(table, Eigen::Vector3d::Zero(),
                                              Eigen::Vector3d(0.1, 0.2, 0.3), kRho, kS0, kD0);
  EXPECT_TRUE(AllFinite(l));
  EXPECT_EQ(l.force_C_N.norm(), 0.0);
  EXPECT_EQ(l.moment_C_Nm.norm(), 0.0);
  EXPECT_EQ(l.alpha_t_rad, 0.0);
}

TEST(CanopyAeroLoadsAt, NeverNaNOnTheAxis) {
  // Also with a table whose normal terms do not vanish on the axis (C_N(0) != 0).
  const CanopyAeroTable tables[] = {StableTable(),
                                    CanopyAeroTable::Constant({0.5, 0.3, 0.2, -0.1})};
  const Eigen::Vector3d rates(0.1, -0.2, 0.3);
  for (const CanopyAeroTable& table : tables) {
    for (const Eigen::Vector3d& v :
         {Eigen::Vector3d(12, 0, 0), Eigen::Vector3d(-12, 0, 0), Eigen::Vector3d(12, 1e-300, 0),
          Eigen::Vector3d(-12, 0, -1e-300), Eigen::Vector3d(1e-300, 0, 0)}) {
      const CanopyAeroLoads l = CanopyAeroLoadsAt(table, v, rates, kRho, kS0, kD0);
      EXPECT_TRUE(AllFinite(l)) << v.transpose();
    }
  }
  // Apex first (alpha 180): the stable table's C_T < 0 still opposes travel along -x.
  const CanopyAeroLoads reversed = CanopyAeroLoadsAt(tables[0], Eigen::Vector3d(-12, 0, 0),
                                                     Eigen::Vector3d::Zero(), kRho, kS0, kD0);
  EXPECT_NEAR(reversed.alpha_t_rad, kPi, 1e-15);
  EXPECT_GT(reversed.force_C_N.x(), 0.0);
  EXPECT_LT(reversed.moment_C_Nm.norm(), 1e-9);  // C_m(180) = 0 up to sin(pi) rounding
}

}  // namespace
}  // namespace parasim::physics
