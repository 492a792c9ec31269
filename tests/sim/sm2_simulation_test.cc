// SM2 runs of whole missions against independent references: the static hang of a payload on
// offset bridles (closed form), the steering of a cut bridle, SM1 on the ARD trajectory, and
// the reproducibility of turbulent runs.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "mission/mission_loader.h"
#include "mission/table_io.h"
#include "physics/quaternion.h"
#include "sim/simulation.h"
#include "sim/sm2_setup.h"
#include "test_utilities/missions.h"

namespace parasim::sim {
namespace {

constexpr double kG = 9.80665;
constexpr double kRadToDeg = 180.0 / M_PI;

std::string Source(const std::string& relative) {
  return std::string(PARASIM_SOURCE_DIR) + "/" + relative;
}

struct RunResult {
  std::vector<Sample> samples;
  std::vector<EventRecord> events;
};

RunResult RunAll(const mission::Mission& m, ModelKind model) {
  SimulationOptions options;
  options.model = model;
  Simulation simulation(std::make_shared<const mission::Mission>(m), options);
  RunResult run;
  const Status s = simulation.Run([&](const Sample& sample) { run.samples.push_back(sample); });
  EXPECT_TRUE(s.ok()) << s.ToString();
  run.events = simulation.events();
  return run;
}

// A 100 kg payload without static aerodynamic loads (only rate damping, zero at rest) under
// one parachute in constant air, descending at the system's terminal speed; the parachute
// opens at t = 0.5 s with the given bridle attachment points (body frame, from the nose).
mission::Mission HangMission(const std::vector<Eigen::Vector3d>& attachments) {
  physics::LongitudinalCoefficients c;
  c.cmq = -4;  // pitch/yaw damping
  c.clp = -1;  // roll damping
  mission::Mission m = testing::BallisticMission(1.0, c);
  m.vehicle.mass.cg_B_m = Eigen::Vector3d(0.3, 0, 0);
  m.vehicle.aero.reference_cg_B_m = m.vehicle.mass.cg_B_m;
  m.integrator.relative_tolerance = 1e-8;
  m.integrator.absolute_tolerance = 1e-8;
  m.integrator.max_time_s = 60;
  m.integrator.output_interval_s = 0.1;
  mission::Parachute p;
  p.name = "chute";
  p.nominal_diameter_m = 5;
  p.drag_area_m2 = 20;
  p.porosity = 0.2;
  p.inflated_radius_m = 1.7;
  p.inflated_height_m = 1.0;
  p.mass_kg = 3;
  p.stages = {{1.0, 0.3, 2.0}};
  p.suspension.unstretched_length_m = 10;
  p.suspension.riser_stiffness_N_m = 1e7;
  p.suspension.bridle_stiffness_N_m = 1e7;
  p.suspension.bridle_count = static_cast<int>(attachments.size());
  p.suspension.damping_ratio = 0.5;
  p.suspension.attachment_B_m = Eigen::Vector3d(1.0, 0, 0);
  p.sm2.given = true;
  p.sm2.aero_table_path = Source("config/aero/main_slotted.csv");
  p.sm2.aero = mission::LoadCanopyAeroTableCsv(p.sm2.aero_table_path);
  p.sm2.lines_length_m = 4;
  p.sm2.bridle_length_m = 1.5;
  p.sm2.bridle_attachments_B_m = attachments;
  p.sm2.bridle_length_offsets_m.assign(attachments.size(), 0.0);
  m.parachutes.push_back(p);
  // Terminal speed of payload plus canopy on the canopy's drag alone.
  m.initial.airspeed_m_s = std::sqrt(2 * (100 + 3) * kG / (1.0 * 20));
  mission::Event deploy;
  deploy.name = "snatch";
  deploy.trigger.kind = mission::TriggerKind::kTime;
  deploy.trigger.time_s = 0.5;
  deploy.actions = {mission::Action{mission::ActionKind::kSnatch, "chute", 1, {}}};
  m.events = {deploy};
  return m;
}

// "Up" (against gravity) in body axes from a sample's attitude.
Eigen::Vector3d UpInBody(const Sample& s) {
  const physics::Quaternion e(s.e0, s.e1, s.e2, s.e3);
  return physics::EarthToBody(e) * Eigen::Vector3d(0, 0, -1);
}

// The closed-form hang of a rigid body from two inextensible bridles of length l attached at
// P1, P2 and meeting at a joint J: J lies on the circle of points at distance l from both (centre
// the midpoint M, radius sqrt(l^2 - |P1P2|^2 / 4), in the plane normal to P1P2); at rest under
// gravity the CG is as low as it can be, i.e. J is the point of that circle farthest from the
// CG, and the CG hangs straight below J. Returns the unit vector from the CG to J, body axes.
Eigen::Vector3d ClosedFormHangDirection(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                                        double l, const Eigen::Vector3d& cg) {
  const Eigen::Vector3d mid = 0.5 * (p1 + p2);
  const Eigen::Vector3d axis = (p2 - p1).normalized();
  const double radius = std::sqrt(l * l - 0.25 * (p2 - p1).squaredNorm());
  Eigen::Vector3d away = mid - cg;
  away -= away.dot(axis) * axis;
  const Eigen::Vector3d joint = mid + radius * away.normalized();
  return (joint - cg).normalized();
}

TEST(Sm2SimulationTest, RefusesTheSm1OnlyPayloadTables) {
  // SM2 looks its payload table up at the total angle of attack alone: a 2-D (alpha, beta)
  // table or a 1-D table's lateral columns would be dropped without a word, so they are refused.
  mission::Mission m = testing::BallisticMission(0.8, {});
  m.vehicle.aero.table_path = "payload.csv";
  m.vehicle.aero.table_2d = std::make_shared<const physics::AeroTable2D>(
      std::vector<double>{150, 210}, std::vector<double>{-10, 10},
      std::vector<physics::CoupledCoefficients>(4));
  const StatusOr<physics::Sm2Parameters> two_d = MakeSm2Parameters(m);
  ASSERT_FALSE(two_d.ok());
  EXPECT_NE(two_d.status().ToString().find("table_2d: payload.csv: a 2-D (alpha, beta) table is "
                                           "SM1 only"),
            std::string::npos)
      << two_d.status().ToString();
  m.vehicle.aero.table_2d = nullptr;
  physics::LateralColumns cnr;
  cnr.cnr = true;
  m.vehicle.aero.table = physics::AeroTable::WithLateral(
      {{150, {}}, {210, {}}}, std::vector<physics::LateralDerivatives>(2), cnr);
  const StatusOr<physics::Sm2Parameters> lateral = MakeSm2Parameters(m);
  ASSERT_FALSE(lateral.ok());
  EXPECT_NE(lateral.status().ToString().find("Cnr, CYbeta, Clbeta, Cnbeta and CD are SM1 only"),
            std::string::npos)
      << lateral.status().ToString();
}

TEST(Sm2SimulationTest, ATumblingSphereFallsTheSameInBothModels) {
  // A sphere (drag along the air velocity) tumbling in a cross wind: the drag depends on
  // neither attitude nor sideslip, so SM1 and SM2 fly it alike; the old pitch-plane tables
  // gave SM1 |F| ~ sqrt(1 + v^2 / V^2) too much under sideslip.
  mission::Mission m = testing::BallisticMission(1.0, {});
  m.vehicle.aero.cd = 0.5;
  m.vehicle.mass.cg_B_m.setZero();
  m.vehicle.aero.reference_cg_B_m.setZero();
  m.initial.airspeed_m_s = 40;
  m.initial.flight_path_angle_deg = -30;
  m.initial.body_rates_rad_s = Eigen::Vector3d(0.5, 1.2, -0.8);
  m.environment.wind = physics::WindProfile({physics::WindSample{0.0, 0.0, 15.0}});
  m.integrator.relative_tolerance = 1e-9;
  m.integrator.absolute_tolerance = 1e-9;
  m.integrator.max_time_s = 30;
  const RunResult sm1 = RunAll(m, ModelKind::kSm1);
  const RunResult sm2 = RunAll(m, ModelKind::kSm2);
  ASSERT_EQ(sm1.samples.size(), sm2.samples.size());
  const Sample& a = sm1.samples.back();
  const Sample& b = sm2.samples.back();
  EXPECT_NEAR(a.altitude_m, b.altitude_m, 1e-4);
  EXPECT_NEAR(a.north_m, b.north_m, 1e-4);
  EXPECT_NEAR(a.east_m, b.east_m, 1e-4);
  EXPECT_NEAR(a.v_down_m_s, b.v_down_m_s, 1e-5);
  // And the closed form's terminal speed relative to the air, sqrt(2 m g / (rho S C_D)).
  EXPECT_NEAR(a.airspeed_m_s, std::sqrt(2 * 100 * kG / (1.0 * M_PI / 4 * 0.5)), 0.1);
}

TEST(Sm2SimulationTest, StaticHangAngleOfOffsetAttachmentsMatchesTheClosedForm) {
  const Eigen::Vector3d p1(1.0, 0.45, 0.05), p2(1.0, 0.15, 0.4);  // both off the axis
  const RunResult run = RunAll(HangMission({p1, p2}), ModelKind::kSm2);
  ASSERT_FALSE(run.samples.empty());
  const Sample& last = run.samples.back();
  EXPECT_NEAR(last.time_s, 60, 1e-9);
  const Eigen::Vector3d expected = ClosedFormHangDirection(p1, p2, 1.5, Eigen::Vector3d(0.3, 0, 0));
  const Eigen::Vector3d up = UpInBody(last);
  // The hang is far from the axis (a real test of the geometry) ...
  const double tilt_deg = std::acos(expected.x()) * kRadToDeg;
  EXPECT_GT(tilt_deg, 10);
  // ... and the simulated attitude matches it. The tolerance covers the bridles' stretch under
  // the payload's weight (k = 1e7 N/m: 0.1 mm, a few thousandths of a degree) and what is left of
  // the damped swing after 60 s.
  const double error_deg = std::acos(std::clamp(up.dot(expected), -1.0, 1.0)) * kRadToDeg;
  EXPECT_LT(error_deg, 0.05) << "tilt " << tilt_deg << " deg, up_B = " << up.transpose()
                             << ", expected " << expected.transpose();
  // Steady: the payload no longer swings, and the riser carries the payload's weight (the
  // massless joint passes it on; the canopy's drag balances payload plus canopy); the two
  // inclined bridles together carry more than the weight.
  EXPECT_LT(std::abs(last.q_deg_s) + std::abs(last.r_deg_s) + std::abs(last.p_deg_s), 0.01);
  EXPECT_NEAR(last.parachutes[0].riser_force_N, 100 * kG, 1e-3 * 100 * kG);
  EXPECT_GT(last.parachutes[0].bridle_force_N, 100 * kG * 1.001);
}

// Drift direction after one of three symmetric bridles is cut: the payload re-hangs on the two
// left, tilts, and its tilted aerodynamic force pushes it sideways.
struct Drift {
  Eigen::Vector3d predicted_B;  ///< horizontal aerodynamic force at the closed-form hang, body axes
  Eigen::Vector3d simulated_B;  ///< horizontal velocity late in the run, body axes
  Eigen::Vector2d ground_m;     ///< (north, east) travelled after the cut
};

Drift CutBridleDrift(double side) {
  // Attachments 120 deg apart around the axis; the last one (cut) on the +y side when
  // side = +1, mirrored (y -> -y) when side = -1.
  const double r = 0.4;
  const std::vector<Eigen::Vector3d> attachments = {{1.0, 0, -r},
                                                    {1.0, -side * r * std::sqrt(3.0) / 2, r / 2},
                                                    {1.0, side * r * std::sqrt(3.0) / 2, r / 2}};
  mission::Mission m = HangMission(attachments);
  m.vehicle.aero.table = mission::LoadAeroTableCsv(Source("config/aero/ard_capsule.csv"));
  m.vehicle.aero.reference_diameter_m = 1.0;
  m.integrator.max_time_s = 40;
  mission::Event cut;
  cut.name = "cut";
  cut.trigger.kind = mission::TriggerKind::kTime;
  cut.trigger.time_s = 10;
  cut.actions = {mission::Action{mission::ActionKind::kBridleCut, "chute", 1, {}}};
  m.events.push_back(cut);
  const RunResult run = RunAll(m, ModelKind::kSm2);
  Drift drift;
  const Sample* at_cut = nullptr;
  for (const Sample& s : run.samples) {
    if (!at_cut && s.time_s >= 10) at_cut = &s;
  }
  const Sample& last = run.samples.back();
  drift.ground_m = Eigen::Vector2d(last.north_m - at_cut->north_m, last.east_m - at_cut->east_m);
  // Predicted: at the closed-form hang on the two bridles left, the flow comes from below
  // (against up); the table gives C_X along the axis and C_Z in the plane of axis and flow.
  const Eigen::Vector3d up =
      ClosedFormHangDirection(attachments[0], attachments[1], 1.5, m.vehicle.mass.cg_B_m);
  const Eigen::Vector3d v_air = -up;  // the payload moves down
  const double alpha_t = std::acos(std::clamp(v_air.x(), -1.0, 1.0));
  const double phi = std::atan2(v_air.y(), v_air.z());
  const physics::LongitudinalCoefficients c = m.vehicle.aero.table.Evaluate(alpha_t);
  const Eigen::Vector3d force(c.cx, c.cz * std::sin(phi), c.cz * std::cos(phi));
  drift.predicted_B = force - force.dot(up) * up;
  const physics::Quaternion e(last.e0, last.e1, last.e2, last.e3);
  const Eigen::Vector3d v_h_E(last.v_north_m_s, last.v_east_m_s, 0);
  drift.simulated_B = physics::EarthToBody(e) * v_h_E;
  return drift;
}

TEST(Sm2SimulationTest, CuttingABridleSteersThePayloadTheWayItsTiltedLiftPushes) {
  const Drift plus = CutBridleDrift(+1);
  const Drift minus = CutBridleDrift(-1);
  // It moves: a few metres sideways in 30 s.
  EXPECT_GT(plus.ground_m.norm(), 1.0);
  // The way the tilted capsule's aerodynamic force points (within 30 deg: the canopy, swinging
  // slowly, drags the payload's drift off the force direction a little).
  const double angle_deg =
      std::acos(
          std::clamp(plus.predicted_B.normalized().dot(plus.simulated_B.normalized()), -1.0, 1.0)) *
      kRadToDeg;
  EXPECT_LT(angle_deg, 30) << "predicted " << plus.predicted_B.transpose() << ", simulated "
                           << plus.simulated_B.transpose();
  // Mirroring the cut bridle mirrors the drift (east changes sign, north does not).
  EXPECT_NEAR(minus.ground_m.x(), plus.ground_m.x(), 1e-3 * plus.ground_m.norm() + 1e-6);
  EXPECT_NEAR(minus.ground_m.y(), -plus.ground_m.y(), 1e-3 * plus.ground_m.norm() + 1e-6);
}

// The ARD canopies with their aerodynamic stiffness multiplied: the canopies then follow the
// airflow as SM1's parachutes on the path do.
mission::Mission StiffCanopyArd() {
  mission::Mission m = mission::LoadMission(Source("config/missions/ard.yaml"));
  for (mission::Parachute& p : m.parachutes) {
    std::vector<physics::CanopyAeroRow> rows = p.sm2.aero.rows();
    for (physics::CanopyAeroRow& row : rows) {
      row.c.cn *= 10;
      row.c.cm *= 10;
      row.c.cmq *= 10;
    }
    p.sm2.aero = physics::CanopyAeroTable(rows);
  }
  return m;
}

double EventAltitude(const RunResult& run, const std::string& name) {
  for (const EventRecord& e : run.events) {
    if (e.name == name) return e.altitude_m;
  }
  ADD_FAILURE() << "no event " << name;
  return 0;
}

TEST(Sm2SimulationTest, WithStiffCanopyAlignmentAndNoTurbulenceSm2StaysCloseToSm1OnArd) {
  const mission::Mission m = StiffCanopyArd();
  ASSERT_FALSE(m.sm2.turbulence.has_value());
  const RunResult sm1 = RunAll(m, ModelKind::kSm1);
  const RunResult sm2 = RunAll(m, ModelKind::kSm2);
  ASSERT_FALSE(sm2.samples.empty());
  // Tolerance 3 % of the altitude (and of the time to the ground): the models differ by design
  // in the capsule's attitude (SM1's capsule swings in a limit cycle on its single-point riser,
  // SM2's is held near trim by its three bridles), which changes the capsule's own drag under
  // the drogue by a few per cent; everything else (drag areas, reefing, added mass, events) is
  // shared.
  for (const char* event : {"drogue_disreef", "main_snatch", "main_stage2", "main_stage3"}) {
    const double h1 = EventAltitude(sm1, event), h2 = EventAltitude(sm2, event);
    EXPECT_NEAR(h2, h1, 0.03 * h1) << event;
  }
  const double t1 = sm1.samples.back().time_s, t2 = sm2.samples.back().time_s;
  EXPECT_NEAR(t2, t1, 0.03 * t1);
  // Same terminal descent under the mains (drag area and weight are shared): within 1 %.
  EXPECT_NEAR(sm2.samples.back().airspeed_m_s, sm1.samples.back().airspeed_m_s,
              0.01 * sm1.samples.back().airspeed_m_s);
  // The canopies do follow the flow: the main's angle of attack stays small once open.
  double worst_alpha_deg = 0;
  for (const Sample& s : sm2.samples) {
    if (s.time_s > 120 && s.parachutes[1].status == physics::CanopyStatus::kOpen) {
      worst_alpha_deg = std::max(worst_alpha_deg, s.parachutes[1].canopy_alpha_deg);
    }
  }
  EXPECT_LT(worst_alpha_deg, 2.0);
  // A released canopy reports nothing (no stale attitude from its last flying sample).
  int released_samples = 0;
  for (const Sample& s : sm2.samples) {
    const ParachuteSample& drogue = s.parachutes[0];
    if (drogue.status != physics::CanopyStatus::kReleased) continue;
    ++released_samples;
    EXPECT_EQ(drogue.canopy_pitch_deg, 0.0);
    EXPECT_EQ(drogue.canopy_alpha_deg, 0.0);
    EXPECT_EQ(drogue.bridle_force_N, 0.0);
  }
  EXPECT_GT(released_samples, 1000);
}

mission::Mission TurbulentArd(std::uint64_t seed) {
  mission::Mission m = mission::LoadMission(Source("config/missions/ard.yaml"));
  physics::DrydenParameters d;
  d.seed = seed;
  d.exceedance = physics::kModerateTurbulence;
  m.sm2.turbulence = d;
  m.integrator.output_interval_s = 0.05;
  return m;
}

std::vector<Sample> RunUntil(const mission::Mission& m, double altitude_m) {
  SimulationOptions options;
  options.model = ModelKind::kSm2;
  options.stop_altitude_m = altitude_m;
  Simulation simulation(std::make_shared<const mission::Mission>(m), options);
  std::vector<Sample> samples;
  const Status s = simulation.Run([&](const Sample& sample) { samples.push_back(sample); });
  EXPECT_TRUE(s.ok()) << s.ToString();
  return samples;
}

TEST(Sm2SimulationTest, TurbulentRunsRepeatExactlyForASeedAndDifferForAnother) {
  const std::vector<Sample> a = RunUntil(TurbulentArd(7), 11000);
  const std::vector<Sample> b = RunUntil(TurbulentArd(7), 11000);
  const std::vector<Sample> c = RunUntil(TurbulentArd(8), 11000);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 100u);
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].time_s, b[i].time_s);
    ASSERT_EQ(a[i].altitude_m, b[i].altitude_m) << "t = " << a[i].time_s;
    ASSERT_EQ(a[i].q_deg_s, b[i].q_deg_s) << "t = " << a[i].time_s;
    ASSERT_EQ(a[i].east_m, b[i].east_m) << "t = " << a[i].time_s;
  }
  // Another seed: another realisation (the gusts push the capsule sideways differently).
  double east_difference_m = 0;
  for (size_t i = 0; i < std::min(a.size(), c.size()); ++i) {
    east_difference_m = std::max(east_difference_m, std::abs(a[i].east_m - c[i].east_m));
  }
  EXPECT_GT(east_difference_m, 0.1);
  // And turbulence is felt at all: a calm run has no east motion.
  const std::vector<Sample> calm =
      RunUntil(mission::LoadMission(Source("config/missions/ard.yaml")), 11000);
  EXPECT_LT(std::abs(calm.back().east_m), 1e-6);
  EXPECT_GT(std::abs(a.back().east_m), 0.1);
}

}  // namespace
}  // namespace parasim::sim
