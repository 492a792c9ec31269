#include "sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mission/mission_loader.h"
#include "physics/atmosphere.h"
#include "physics/parachute.h"
#include "physics/quaternion.h"
#include "physics/riser.h"
#include "test_utilities/missions.h"

namespace parasim::sim {
namespace {

/// The run's log (timeline entries, commands, the end, anomalies): what the event table lists.
std::vector<EventRecord> RunLog(const Simulation& simulation) {
  std::vector<EventRecord> log;
  for (const EventRecord& e : simulation.events()) {
    if (IsRunLogKind(e.kind)) log.push_back(e);
  }
  return log;
}

std::vector<EventRecord> OfKind(const Simulation& simulation, EventKind kind) {
  std::vector<EventRecord> records;
  for (const EventRecord& e : simulation.events()) {
    if (e.kind == kind) records.push_back(e);
  }
  return records;
}

std::vector<Sample> RunAll(const mission::Mission& m, SimulationOptions options = {}) {
  Simulation simulation(std::make_shared<const mission::Mission>(m), options);
  std::vector<Sample> samples;
  const Status s = simulation.Run([&](const Sample& sample) { samples.push_back(sample); });
  EXPECT_TRUE(s.ok()) << s.ToString();
  return samples;
}

TEST(SimulationTest, VerticalFallWithDragMatchesTheClosedForm) {
  // From rest in constant air: v(t) = v_t tanh(g t / v_t), fallen distance
  // (v_t^2 / g) ln cosh(g t / v_t), with v_t = sqrt(2 m g / (rho S C_D)).
  const double rho = 0.8, cd = 0.9, g = 9.80665;
  physics::LongitudinalCoefficients c;
  c.cx = cd;  // heat shield first: the flow comes from -x, drag along +x
  const mission::Mission m = testing::BallisticMission(rho, c);
  const std::vector<Sample> samples = RunAll(m);
  const double S = M_PI / 4, v_t = std::sqrt(2 * 100 * g / (rho * S * cd));
  ASSERT_GT(samples.size(), 250u);
  for (const Sample& s : samples) {
    const double x = g * s.time_s / v_t;
    EXPECT_NEAR(s.v_down_m_s, v_t * std::tanh(x), 1e-6 * v_t) << "t = " << s.time_s;
    EXPECT_NEAR(10000 - s.altitude_m, v_t * v_t / g * std::log(std::cosh(x)), 1e-5 * v_t)
        << "t = " << s.time_s;
  }
  // The drag is the only non-gravitational force: load factor (v / v_t)^2.
  const double x_end = g * samples.back().time_s / v_t;
  EXPECT_NEAR(samples.back().load_factor_g, std::pow(std::tanh(x_end), 2), 1e-6);
}

TEST(SimulationTest, FlyingOutsideTheTablesRangeIsReportedAsAWarning) {
  // A capsule table of 90-270 deg: heat shield first (alpha = 180 deg) it is data; apex first
  // (alpha = 0 deg) the table only holds its end row, which the run must say.
  physics::LongitudinalCoefficients c;
  c.cx = 0.9;
  std::vector<physics::AeroTableRow> rows;
  for (double alpha_deg : {90.0, 180.0, 270.0}) rows.push_back({alpha_deg, c});
  mission::Mission m = testing::BallisticMission(0.8, c);
  m.vehicle.aero.table = physics::AeroTable(rows);
  m.vehicle.aero.table_path = "capsule.csv";
  m.integrator.max_time_s = 5;
  m.initial.airspeed_m_s = 30;
  auto warnings_of = [](const mission::Mission& mission) {
    Simulation simulation(std::make_shared<const mission::Mission>(mission), {});
    EXPECT_TRUE(simulation.Run([](const Sample&) {}).ok());
    return simulation.warnings();
  };
  EXPECT_TRUE(warnings_of(m).empty());
  m.initial.euler_deg = Eigen::Vector3d(0, -90, 0);  // axis down: apex first
  const std::vector<std::string> warnings = warnings_of(m);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("capsule.csv covers alpha 90..270 deg"), std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("the pitch-plane angle was"), std::string::npos) << warnings[0];
}

TEST(SimulationTest, AFailedRunStillReportsThatItLeftTheTablesRange) {
  // A table looked up outside its range is a likely cause of a failed run (an unstable 90-270
  // deg capsule table flown apex first chatters across the end rows' seam at alpha = 0 until the
  // step size collapses): the range warning comes with the failure, not only with a finished run.
  // The failure here is the progress check's, at t = 1 s, which ends a run the same way.
  physics::LongitudinalCoefficients c;
  c.cx = 0.9;
  mission::Mission m = testing::BallisticMission(0.8, c);
  m.vehicle.aero.table = physics::AeroTable({{90.0, c}, {270.0, c}});
  m.vehicle.aero.table_path = "capsule.csv";
  m.initial.airspeed_m_s = 30;
  m.initial.euler_deg = Eigen::Vector3d(0, -90, 0);  // axis down: apex first, alpha = 0
  SimulationOptions options;
  options.progress_check = [](double t_s) {
    return t_s > 1.0 ? Status(StatusCode::kResourceExhausted, "stalled") : OkStatus();
  };
  Simulation simulation(std::make_shared<const mission::Mission>(m), options);
  EXPECT_FALSE(simulation.Run([](const Sample&) {}).ok());
  const std::vector<std::string>& warnings = simulation.warnings();
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("capsule.csv covers alpha 90..270 deg"), std::string::npos)
      << warnings[0];
}

TEST(SimulationTest, FlyingOutsideATwoDimensionalTableIsReportedAsAWarning) {
  // A 2-D table over alpha 150..210 deg and beta -10..10 deg (CX = 0.9 everywhere): heat shield
  // first it is data; apex first the angles are clamped to the grid, which the run must say.
  physics::CoupledCoefficients c;
  c.cx = 0.9;
  mission::Mission m = testing::BallisticMission(0.8, {});
  m.vehicle.aero.table_2d = std::make_shared<const physics::AeroTable2D>(
      std::vector<double>{150, 210}, std::vector<double>{-10, 10},
      std::vector<physics::CoupledCoefficients>(4, c));
  m.vehicle.aero.table_path = "grid.csv";
  m.integrator.max_time_s = 5;
  m.initial.airspeed_m_s = 30;
  auto run = [](const mission::Mission& mission, std::vector<Sample>* samples) {
    Simulation simulation(std::make_shared<const mission::Mission>(mission), {});
    EXPECT_TRUE(simulation.Run([&](const Sample& s) { samples->push_back(s); }).ok());
    return simulation.warnings();
  };
  std::vector<Sample> samples;
  EXPECT_TRUE(run(m, &samples).empty());
  // The drag of CX = 0.9 acts as the 1-D table's: the speed grows less than in free fall.
  ASSERT_FALSE(samples.empty());
  EXPECT_LT(samples.back().v_down_m_s, 30 + 9.80665 * samples.back().time_s - 1.0);
  m.initial.euler_deg = Eigen::Vector3d(0, -90, 0);  // axis down: apex first
  samples.clear();
  const std::vector<std::string> warnings = run(m, &samples);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("2-D aerodynamic table grid.csv covers alpha 150..210 deg and beta "
                             "-10..10 deg"),
            std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("clamped"), std::string::npos) << warnings[0];
}

TEST(SimulationTest, TorqueFreeAsymmetricBodyConservesEnergyAndAngularMomentum) {
  mission::Mission m = testing::BallisticMission(0.0, {});  // no air: no aerodynamic torque
  Eigen::Matrix3d inertia;
  inertia << 30, -2, -1, -2, 50, -3, -1, -3, 70;  // products of inertia included
  m.vehicle.mass.inertia_kg_m2 = inertia;
  m.initial.body_rates_rad_s = Eigen::Vector3d(0.8, -1.5, 2.2);  // tumbling
  m.initial.euler_deg = Eigen::Vector3d(10, 20, 30);
  m.integrator.max_time_s = 20;
  m.integrator.output_interval_s = 0.05;
  const std::vector<Sample> samples = RunAll(m);
  auto energy_and_momentum = [&](const Sample& s) {
    const Eigen::Vector3d w = Eigen::Vector3d(s.p_deg_s, s.q_deg_s, s.r_deg_s) * M_PI / 180;
    const physics::Quaternion e(s.e0, s.e1, s.e2, s.e3);
    const Eigen::Vector3d h_E = physics::EarthToBody(e).transpose() * (inertia * w);
    return std::make_pair(0.5 * w.dot(inertia * w), h_E);
  };
  const auto [energy0, momentum0] = energy_and_momentum(samples.front());
  double worst_energy = 0, worst_momentum = 0;
  for (const Sample& s : samples) {
    const auto [energy, momentum] = energy_and_momentum(s);
    worst_energy = std::max(worst_energy, std::abs(energy / energy0 - 1));
    worst_momentum = std::max(worst_momentum, (momentum - momentum0).norm() / momentum0.norm());
    EXPECT_NEAR(std::sqrt(s.e0 * s.e0 + s.e1 * s.e1 + s.e2 * s.e2 + s.e3 * s.e3), 1.0, 1e-12);
  }
  EXPECT_LT(worst_energy, 1e-7);
  EXPECT_LT(worst_momentum, 1e-7);
  // The body really tumbled: the attitude went through many turns.
  EXPECT_GT(samples.back().path_length_m, 0);
}

// A payload falling at its terminal speed in constant air deploys one parachute at t = 1 s.
mission::Mission SnatchMission(std::optional<double> fill_time_s) {
  physics::LongitudinalCoefficients c;
  c.cx = 0.9;
  mission::Mission m = testing::BallisticMission(1.0, c);
  m.initial.airspeed_m_s = std::sqrt(2 * 100 * 9.80665 / (1.0 * M_PI / 4 * 0.9));
  m.initial.flight_path_angle_deg = -90;
  m.integrator.max_time_s = 20;
  m.integrator.output_interval_s = 0.01;
  mission::Parachute p;
  p.name = "chute";
  p.nominal_diameter_m = 4;
  p.drag_area_m2 = 8;
  p.porosity = 0.2;
  p.inflated_radius_m = 1.4;
  p.inflated_height_m = 0.9;
  p.mass_kg = 3;
  p.stages = {{0.4, fill_time_s, 2.0}, {0.6, fill_time_s, 2.5}};
  p.suspension.unstretched_length_m = 10;
  p.suspension.riser_stiffness_N_m = 2e4;
  p.suspension.bridle_stiffness_N_m = 4e4;
  p.suspension.bridle_count = 2;
  p.suspension.damping_ratio = 0.2;
  p.suspension.attachment_B_m = Eigen::Vector3d(1.0, 0, 0);
  m.parachutes.push_back(p);
  mission::Event deploy;
  deploy.name = "snatch";
  deploy.trigger.kind = mission::TriggerKind::kTime;
  deploy.trigger.time_s = 1.0;
  deploy.actions = {mission::Action{mission::ActionKind::kSnatch, "chute", 1, {}}};
  mission::Event disreef;
  disreef.name = "disreef";
  disreef.trigger.kind = mission::TriggerKind::kAfterEvent;
  disreef.trigger.after_event = "snatch";
  disreef.trigger.delay_s = 2.0;
  disreef.actions = {mission::Action{mission::ActionKind::kDisreef, "chute", 1, {}}};
  m.events = {deploy, disreef};
  return m;
}

TEST(SimulationTest, RiserCarriesSpringAndDamperForceOnlyWhenTautAndSettlesToSteadyDrag) {
  const mission::Mission m = SnatchMission(0.5);
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  ASSERT_TRUE(simulation.Initialize().ok());
  const double k = physics::SeriesStiffnessN_m(2e4, 4e4, 2);
  const double c = physics::DampingFromRatioN_s_m(0.2, k, 3);
  int taut_samples = 0, slack_samples = 0;
  while (true) {
    StatusOr<bool> more = simulation.Advance();
    ASSERT_TRUE(more.ok()) << more.status().ToString();
    if (!*more) break;
    const ParachuteSample& p = simulation.current().parachutes[0];
    ASSERT_GE(p.riser_force_N, 0.0);
    if (p.status == physics::CanopyStatus::kStowed) continue;
    const double stretch = p.strain * 10;
    const double rate = simulation.current().airspeed_m_s - p.speed_m_s;
    if (p.taut) {
      ++taut_samples;
      EXPECT_NEAR(p.riser_force_N, std::max(0.0, k * stretch + c * rate),
                  1e-6 * (1 + p.riser_force_N));
      EXPECT_GT(std::min(stretch, k * stretch + c * rate), -1e-6);
    } else {
      ++slack_samples;
      EXPECT_EQ(p.riser_force_N, 0.0);
    }
  }
  EXPECT_GT(taut_samples, 100);
  // With no deficit the canopy, still without drag, first overtakes the payload (slack), then
  // loads the riser as it inflates.
  EXPECT_GT(slack_samples, 0);
  EXPECT_GE(simulation.riser_switches(), 1);
  // In the steady fall at the end: riser force = canopy drag - canopy weight (gamma = -90 deg),
  // and total drag = weight of payload plus canopy.
  const Sample& last = simulation.current();
  const ParachuteSample& p = last.parachutes[0];
  EXPECT_NEAR(p.riser_force_N, p.canopy_force_N - 3 * 9.80665, 1e-3 * p.canopy_force_N);
  EXPECT_NEAR(last.load_factor_g, 1.0, 1e-3);
}

TEST(SimulationTest, UndampedRiserRecoilsAndGoesSlackWithoutEverPushing) {
  mission::Mission m = SnatchMission(0.05);  // a hard, fast opening
  m.parachutes[0].suspension.damping_ratio = 0.0;
  m.parachutes[0].deployment_velocity_deficit_m_s = 30.0;  // a violent snatch
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  double min_force = 0;
  ASSERT_TRUE(simulation
                  .Run([&](const Sample& s) {
                    min_force = std::min(min_force, s.parachutes[0].riser_force_N);
                  })
                  .ok());
  EXPECT_EQ(min_force, 0.0);
  EXPECT_GE(simulation.riser_switches(), 2) << "taut -> slack -> taut at least";
}

TEST(SimulationTest, DragAreaFollowsTheReefingScheduleAndEventsFireOnTime) {
  const mission::Mission m = SnatchMission(0.5);
  const std::vector<Sample> samples = RunAll(m);
  const double full = 8.0;
  for (const Sample& s : samples) {
    const double a = s.parachutes[0].drag_area_m2;
    double expected = 0;
    if (s.time_s >= 1.0 && s.time_s < 1.5) expected = 0.4 * std::pow((s.time_s - 1.0) / 0.5, 2.0);
    if (s.time_s >= 1.5 && s.time_s < 3.0) expected = 0.4;
    if (s.time_s >= 3.0 && s.time_s < 3.5) {
      expected = 0.4 + 0.6 * std::pow((s.time_s - 3.0) / 0.5, 2.5);
    }
    if (s.time_s >= 3.5) expected = 1.0;
    EXPECT_NEAR(a, full * expected, 1e-9) << "t = " << s.time_s;
  }
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  ASSERT_TRUE(simulation.Run(nullptr).ok());
  // The log holds the timeline entries (the parachute's own records are in events() too).
  const std::vector<EventRecord> log = RunLog(simulation);
  ASSERT_GE(log.size(), 2u);
  EXPECT_EQ(log[0].name, "snatch");
  EXPECT_DOUBLE_EQ(log[0].time_s, 1.0);
  EXPECT_EQ(log[1].name, "disreef");
  EXPECT_DOUBLE_EQ(log[1].time_s, 3.0);
}

TEST(SimulationTest, KnackeFillTimeUsesTheDiameterTheStageOpensTo) {
  const mission::Mission m = SnatchMission(std::nullopt);
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  ASSERT_TRUE(simulation.Initialize().ok());
  const double v0 = simulation.current().airspeed_m_s;
  while (simulation.current().time_s < 1.0 - 1e-9) ASSERT_TRUE(simulation.Advance().ok());
  const physics::ParachuteMode& mode = simulation.mode().parachutes[0];
  EXPECT_NEAR(mode.fill.fill_time_s, physics::KnackeFillTimeS(4 * std::sqrt(0.4), v0), 1e-6);
}

TEST(SimulationTest, IdenticalRunsAreBitIdentical) {
  const mission::Mission m = SnatchMission(0.5);
  const std::vector<Sample> a = RunAll(m), b = RunAll(m);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].altitude_m, b[i].altitude_m);
    ASSERT_EQ(a[i].airspeed_m_s, b[i].airspeed_m_s);
    ASSERT_EQ(a[i].q_deg_s, b[i].q_deg_s);
    ASSERT_EQ(a[i].parachutes[0].riser_force_N, b[i].parachutes[0].riser_force_N);
  }
}

TEST(SimulationTest, DeployCommandOpensTheParachuteNow) {
  mission::Mission m = SnatchMission(0.5);
  m.events.clear();
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  ASSERT_TRUE(simulation.Initialize().ok());
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(simulation.Advance().ok());
  EXPECT_NEAR(simulation.current().time_s, 0.5, 1e-12);
  ASSERT_TRUE(simulation.Deploy("chute").ok());
  EXPECT_EQ(simulation.Deploy("chute").code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(simulation.Deploy("nothing").code(), StatusCode::kNotFound);
  ASSERT_TRUE(simulation.Advance().ok());
  EXPECT_NEAR(simulation.current().parachutes[0].drag_area_m2, 8 * 0.4 * std::pow(0.01 / 0.5, 2),
              1e-9);
  const std::vector<EventRecord> commands = OfKind(simulation, EventKind::kCommand);
  ASSERT_EQ(commands.size(), 1u);  // the failed deploys left no record
  EXPECT_EQ(commands[0].name, "command_deploy");
  EXPECT_EQ(commands[0].parachute, "chute");
  EXPECT_DOUBLE_EQ(commands[0].time_s, 0.5);
}

TEST(SimulationTest, AfterADeployCommandTheCurrentStateShowsTheParachuteInflating) {
  mission::Mission m = SnatchMission(0.5);
  m.events.clear();
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  ASSERT_TRUE(simulation.Initialize().ok());
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(simulation.Advance().ok());
  ASSERT_EQ(simulation.current().parachutes[0].status, physics::CanopyStatus::kStowed);
  ASSERT_TRUE(simulation.Deploy("chute").ok());
  // The same instant, the state after the command: what a reply to it shows.
  EXPECT_NEAR(simulation.current().time_s, 0.5, 1e-12);
  EXPECT_EQ(simulation.current().parachutes[0].status, physics::CanopyStatus::kInflating);
  EXPECT_EQ(simulation.current().parachutes[0].stage, 1);
  ASSERT_TRUE(simulation.Release("chute").ok());
  EXPECT_EQ(simulation.current().parachutes[0].status, physics::CanopyStatus::kReleased);
}

TEST(SimulationTest, ParachuteRecordsHaveTheirKindsAndTheParachuteAtTheirTimes) {
  // Snatch at 1 s, stage 1 fills to 1.5 s; disreef at 3 s (2 s after the snatch), stage 2 fills
  // to 3.5 s.
  const mission::Mission m = SnatchMission(0.5);
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  std::vector<Sample> samples;
  ASSERT_TRUE(simulation.Run([&](const Sample& s) { samples.push_back(s); }).ok());
  for (const EventRecord& e : simulation.events()) {
    if (e.kind == EventKind::kTimeline || !IsRunLogKind(e.kind)) {
      EXPECT_EQ(e.parachute, "chute") << e.name;
    }
  }
  const std::vector<EventRecord> deployed = OfKind(simulation, EventKind::kDeployed);
  ASSERT_EQ(deployed.size(), 1u);
  EXPECT_EQ(deployed[0].name, "chute.deployed");
  EXPECT_DOUBLE_EQ(deployed[0].time_s, 1.0);
  const std::vector<EventRecord> disreefed = OfKind(simulation, EventKind::kDisreefed);
  ASSERT_EQ(disreefed.size(), 1u);
  EXPECT_EQ(disreefed[0].name, "chute.stage2_disreefed");
  EXPECT_DOUBLE_EQ(disreefed[0].time_s, 3.0);
  const std::vector<EventRecord> inflated = OfKind(simulation, EventKind::kInflated);
  ASSERT_EQ(inflated.size(), 2u);
  EXPECT_EQ(inflated[0].name, "chute.stage1_inflated");
  EXPECT_NEAR(inflated[0].time_s, 1.5, 1e-9);
  EXPECT_EQ(inflated[1].name, "chute.stage2_inflated");
  EXPECT_NEAR(inflated[1].time_s, 3.5, 1e-9);

  // Line stretch: the first time the riser is taut after the snatch; no sample before is.
  const std::vector<EventRecord> stretch = OfKind(simulation, EventKind::kLineStretch);
  ASSERT_EQ(stretch.size(), 1u);
  EXPECT_GE(stretch[0].time_s, 1.0);
  for (const Sample& s : samples) {
    if (s.time_s < stretch[0].time_s - 1e-9) {
      EXPECT_FALSE(s.parachutes[0].taut) << s.time_s;
    }
  }

  // One peak per inflation: the largest riser force of the time history from the stage's start
  // through its fill, and on while it still rises after the fill.
  const std::vector<EventRecord> peaks = OfKind(simulation, EventKind::kPeakLoad);
  ASSERT_EQ(peaks.size(), 2u);
  const double windows[2][2] = {{1.0, 1.5}, {3.0, 3.5}};
  for (int k = 0; k < 2; ++k) {
    double largest_N = -1, at_s = 0;
    for (const Sample& s : samples) {
      if (s.time_s < windows[k][0] - 1e-9) continue;
      const double force_N = s.parachutes[0].riser_force_N;
      if (s.time_s > windows[k][1] + 1e-9 && force_N <= largest_N) break;
      if (force_N > largest_N) {
        largest_N = force_N;
        at_s = s.time_s;
      }
    }
    EXPECT_EQ(peaks[k].name, "chute.stage" + std::to_string(k + 1) + "_peak_load");
    EXPECT_GT(largest_N, 0.0);
    EXPECT_NEAR(peaks[k].parachute_riser_force_N, largest_N, 1e-9 * largest_N) << k;
    EXPECT_NEAR(peaks[k].time_s, at_s, 1e-9) << k;
    EXPECT_NEAR(peaks[k].riser_force_N, largest_N, 1e-9 * largest_N) << "one parachute: the total";
  }
  // Each peak is recorded once its inflation has peaked: after the stage's inflated record, and
  // the first one before the disreef.
  std::vector<std::string> order;
  for (const EventRecord& e : simulation.events()) {
    if (e.kind == EventKind::kInflated || e.kind == EventKind::kPeakLoad ||
        e.kind == EventKind::kDisreefed) {
      order.push_back(e.name);
    }
  }
  EXPECT_EQ(order, (std::vector<std::string>{"chute.stage1_inflated", "chute.stage1_peak_load",
                                             "chute.stage2_disreefed", "chute.stage2_inflated",
                                             "chute.stage2_peak_load"}));
}

TEST(SimulationTest, AnInflationCutShortByADisreefOrAReleaseStillGetsItsPeak) {
  mission::Mission m = SnatchMission(0.5);
  m.events.resize(1);  // the snatch at 1 s only
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  ASSERT_TRUE(simulation.Initialize().ok());
  while (simulation.current().time_s < 1.2 - 1e-9) ASSERT_TRUE(simulation.Advance().ok());
  ASSERT_TRUE(simulation.Disreef("chute").ok());  // stage 1 still filling
  while (simulation.current().time_s < 1.3 - 1e-9) ASSERT_TRUE(simulation.Advance().ok());
  ASSERT_TRUE(simulation.Release("chute").ok());  // stage 2 still filling
  ASSERT_TRUE(simulation.Advance().ok());
  const std::vector<EventRecord> peaks = OfKind(simulation, EventKind::kPeakLoad);
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_EQ(peaks[0].name, "chute.stage1_peak_load");
  EXPECT_GE(peaks[0].time_s, 1.0);
  EXPECT_LE(peaks[0].time_s, 1.2 + 1e-9);
  EXPECT_EQ(peaks[1].name, "chute.stage2_peak_load");
  EXPECT_GE(peaks[1].time_s, 1.2 - 1e-9);
  EXPECT_LE(peaks[1].time_s, 1.3 + 1e-9);
  EXPECT_TRUE(OfKind(simulation, EventKind::kInflated).empty());  // neither stage filled
  EXPECT_EQ(OfKind(simulation, EventKind::kReleased).size(), 1u);
}

TEST(SimulationTest, ACommandTakesPrecedenceOverTheTimeline) {
  // Deployed by command at 0.5 s: the timeline's snatch at 1 s is skipped, not a fault; the
  // disreef 2 s after the snatch entry still fires (at 3 s) and opens stage 2.
  {
    const mission::Mission m = SnatchMission(0.5);
    Simulation simulation(std::make_shared<const mission::Mission>(m));
    ASSERT_TRUE(simulation.Initialize().ok());
    while (simulation.current().time_s < 0.5 - 1e-9) ASSERT_TRUE(simulation.Advance().ok());
    ASSERT_TRUE(simulation.Deploy("chute").ok());
    const Status run = simulation.Run(nullptr);
    ASSERT_TRUE(run.ok()) << run.ToString();
    const std::vector<EventRecord> log = RunLog(simulation);
    ASSERT_GE(log.size(), 3u);
    EXPECT_EQ(log[0].name, "command_deploy");
    EXPECT_EQ(log[1].name, "snatch");
    EXPECT_DOUBLE_EQ(log[1].time_s, 1.0);
    EXPECT_NE(log[1].what.find("skipped: chute was already deployed by command at t = 0.5 s"),
              std::string::npos)
        << log[1].what;
    EXPECT_EQ(log[2].name, "disreef");
    EXPECT_DOUBLE_EQ(log[2].time_s, 3.0);
    EXPECT_EQ(OfKind(simulation, EventKind::kDeployed).size(), 1u);
    EXPECT_EQ(OfKind(simulation, EventKind::kDisreefed).size(), 1u);
    EXPECT_EQ(simulation.current().parachutes[0].stage, 2);
    EXPECT_EQ(simulation.current().parachutes[0].status, physics::CanopyStatus::kOpen);
  }
  // Disreefed by command to stage 2 at 2 s: the timeline's disreef to stage 2 is skipped.
  {
    const mission::Mission m = SnatchMission(0.5);
    Simulation simulation(std::make_shared<const mission::Mission>(m));
    ASSERT_TRUE(simulation.Initialize().ok());
    while (simulation.current().time_s < 2.0 - 1e-9) ASSERT_TRUE(simulation.Advance().ok());
    ASSERT_TRUE(simulation.Disreef("chute").ok());
    ASSERT_TRUE(simulation.Run(nullptr).ok());
    const std::vector<EventRecord> log = RunLog(simulation);
    ASSERT_GE(log.size(), 3u);
    EXPECT_EQ(log[2].name, "disreef");
    EXPECT_NE(log[2].what.find("skipped: chute was already in stage 2, disreefed by command"),
              std::string::npos)
        << log[2].what;
    EXPECT_EQ(OfKind(simulation, EventKind::kDisreefed).size(), 1u);
  }
  // Released by command: the timeline's disreef is skipped.
  {
    const mission::Mission m = SnatchMission(0.5);
    Simulation simulation(std::make_shared<const mission::Mission>(m));
    ASSERT_TRUE(simulation.Initialize().ok());
    while (simulation.current().time_s < 2.0 - 1e-9) ASSERT_TRUE(simulation.Advance().ok());
    ASSERT_TRUE(simulation.Release("chute").ok());
    ASSERT_TRUE(simulation.Run(nullptr).ok());
    const std::vector<EventRecord> log = RunLog(simulation);
    ASSERT_GE(log.size(), 3u);
    EXPECT_NE(log[2].what.find("skipped: chute was already released by command"), std::string::npos)
        << log[2].what;
  }
}

// The ARD mission (config/missions/ard.yaml) with an operator acting ahead of its timeline: the
// run reaches the ground, and the timeline entry the command made moot says it was skipped.
class ArdCommandTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    mission_ = std::make_shared<const mission::Mission>(
        mission::LoadMission(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml"));
  }
  /// Runs to t_s, applies the command, runs to the end.
  std::unique_ptr<Simulation> RunWith(double t_s,
                                      const std::function<Status(Simulation&)>& command) {
    auto simulation = std::make_unique<Simulation>(mission_);
    EXPECT_TRUE(simulation->Initialize().ok());
    while (simulation->current().time_s < t_s - 1e-9) {
      StatusOr<bool> more = simulation->Advance();
      EXPECT_TRUE(more.ok() && *more);
      if (!more.ok() || !*more) return simulation;
    }
    const Status applied = command(*simulation);
    EXPECT_TRUE(applied.ok()) << applied.ToString();
    const Status run = simulation->Run(nullptr);
    EXPECT_TRUE(run.ok()) << run.ToString();
    EXPECT_EQ(simulation->finish_reason(), "ground reached");
    return simulation;
  }
  static const EventRecord* Find(const Simulation& simulation, const std::string& name) {
    for (const EventRecord& e : simulation.events()) {
      if (e.name == name) return &e;
    }
    return nullptr;
  }
  static std::shared_ptr<const mission::Mission> mission_;
};
std::shared_ptr<const mission::Mission> ArdCommandTest::mission_;

TEST_F(ArdCommandTest, MainDeployedAtHalfASecondSkipsTheTimelinesSnatch) {
  std::unique_ptr<Simulation> simulation =
      RunWith(0.5, [](Simulation& s) { return s.Deploy("main"); });
  const EventRecord* snatch = Find(*simulation, "main_snatch");
  ASSERT_NE(snatch, nullptr);
  EXPECT_NEAR(snatch->time_s, 82.30, 1e-9);
  EXPECT_NE(snatch->what.find("snatch main skipped: main was already deployed by command at t = "
                              "0.5 s"),
            std::string::npos)
      << snatch->what;
  EXPECT_NE(snatch->what.find("mass 2590 kg"), std::string::npos) << "its other action applies";
  std::vector<std::string> main_records;
  for (const EventRecord& e : simulation->events()) {
    if (e.parachute == "main" && !IsRunLogKind(e.kind)) main_records.push_back(e.name);
  }
  // Deployed once (by the command), then disreefed by the timeline's two stages.
  EXPECT_EQ(std::count(main_records.begin(), main_records.end(), "main.deployed"), 1);
  EXPECT_EQ(std::count(main_records.begin(), main_records.end(), "main.stage2_disreefed"), 1);
  EXPECT_EQ(std::count(main_records.begin(), main_records.end(), "main.stage3_disreefed"), 1);
  EXPECT_EQ(std::count(main_records.begin(), main_records.end(), "main.stage3_inflated"), 1);
}

TEST_F(ArdCommandTest, DrogueReleasedEarlySkipsTheTimelinesBridleCut) {
  std::unique_ptr<Simulation> simulation =
      RunWith(20.0, [](Simulation& s) { return s.Release("drogue"); });
  const EventRecord* cut = Find(*simulation, "drogue_bridles_cut");
  ASSERT_NE(cut, nullptr);
  EXPECT_NE(cut->what.find("skipped: drogue was already released by command at t = 20 s"),
            std::string::npos)
      << cut->what;
  ASSERT_NE(Find(*simulation, "main_snatch"), nullptr);  // the rest of the timeline goes on
  EXPECT_EQ(simulation->current().parachutes[0].status, physics::CanopyStatus::kReleased);
}

TEST_F(ArdCommandTest, AllDrogueBridlesCutEarlySkipTheTimelinesCut) {
  std::unique_ptr<Simulation> simulation =
      RunWith(20.0, [](Simulation& s) { return s.CutBridles("drogue", 3); });
  const EventRecord* cut = Find(*simulation, "drogue_bridles_cut");
  ASSERT_NE(cut, nullptr);
  EXPECT_NE(cut->what.find("skipped: drogue was already released by command at t = 20 s"),
            std::string::npos)
      << cut->what;
  ASSERT_NE(Find(*simulation, "main_bridle1_cut"), nullptr);
}

TEST_F(ArdCommandTest, OneDrogueBridleCutEarlyLeavesTheTimelineTheOtherTwo) {
  std::unique_ptr<Simulation> simulation =
      RunWith(20.0, [](Simulation& s) { return s.CutBridles("drogue", 1); });
  const EventRecord* cut = Find(*simulation, "drogue_bridles_cut");
  ASSERT_NE(cut, nullptr);
  EXPECT_NE(cut->what.find("cut 2 bridle(s) of drogue: released (of 3: the others were cut by "
                           "command at t = 20 s)"),
            std::string::npos)
      << cut->what;
}

TEST(SimulationTest, WithoutCommandsAnImpossibleTimelineActionIsStillAFault) {
  mission::Mission m = SnatchMission(0.5);
  mission::Event again = m.events[0];
  again.name = "snatch_again";
  again.trigger.time_s = 2.0;
  m.events.push_back(again);
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  const Status run = simulation.Run(nullptr);
  EXPECT_EQ(run.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(run.message().find("chute is inflating, not stowed"), std::string::npos)
      << run.message();
}

TEST(SimulationTest, BodyInASteadyWindDriftsWithIt) {
  physics::LongitudinalCoefficients c;
  c.cx = 0.9;
  mission::Mission m = testing::BallisticMission(1.0, c);
  m.environment.wind = physics::WindProfile({{-1e7, 3.0, -4.0}, {1e7, 3.0, -4.0}});
  m.initial.airspeed_m_s = 1.0;
  m.integrator.max_time_s = 60;
  const std::vector<Sample> samples = RunAll(m);
  // Drag acts on the air-relative velocity: the horizontal ground speed tends to the wind's.
  EXPECT_NEAR(samples.back().v_north_m_s, 3.0, 1e-3);
  EXPECT_NEAR(samples.back().v_east_m_s, -4.0, 1e-3);
  EXPECT_NEAR(samples.back().flight_path_deg,
              -std::atan2(samples.back().v_down_m_s, 5.0) * 180 / M_PI, 1e-6);
}

TEST(SimulationTest, InverseSquareGravityWeakensWithAltitude) {
  mission::Mission m = testing::BallisticMission(0.0, {});  // vacuum: free fall
  m.environment.gravity_model = mission::GravityModel::kInverseSquare;
  m.initial.altitude_m = 100000;
  m.integrator.max_time_s = 1.0;
  m.integrator.output_interval_s = 1.0;
  const std::vector<Sample> samples = RunAll(m);
  const double R = m.environment.earth_radius_m;
  const double g = 9.80665 * std::pow(R / (R + 100000), 2);
  EXPECT_NEAR(samples.back().v_down_m_s, g * 1.0, 1e-3 * g);  // g changes little over 5 m
  EXPECT_LT(samples.back().v_down_m_s, 9.80665 * 0.97);
}

TEST(SimulationTest, MassRampAndMassEventChangeTheMass) {
  physics::LongitudinalCoefficients c;
  c.cx = 0.9;
  mission::Mission m = testing::BallisticMission(1.0, c);
  m.initial.airspeed_m_s = 40;
  m.initial.flight_path_angle_deg = -90;
  m.vehicle.mass_ramps = {{9900, 9700, -20}};  // 20 kg lost between 9900 m and 9700 m
  mission::Event drop;
  drop.name = "drop";
  drop.trigger.kind = mission::TriggerKind::kAltitude;
  drop.trigger.altitude_m = 9500;
  mission::Action a;
  a.kind = mission::ActionKind::kMassChange;
  a.mass_change.mass_kg = 90;  // base mass set: 90, minus the ramp's 20
  drop.actions = {a};
  m.events = {drop};
  m.integrator.max_time_s = 20;
  for (const Sample& s : RunAll(m)) {
    double expected = 100;
    if (s.altitude_m < 9900) expected -= 20 * std::min(1.0, (9900 - s.altitude_m) / 200);
    if (s.altitude_m < 9500 - 1e-6) expected = 70;
    EXPECT_NEAR(s.mass_kg, expected, 1e-9) << "h = " << s.altitude_m;
  }
}

// A timed event between two samples, in a smooth fall where IDA's steps are longer than the
// sample interval: it fires at its own time, not at the next sample, and the mass it sets acts
// from there on. Closed form for constant density and drag: v' = g - k v^2 / m.
TEST(SimulationTest, TimedEventBetweenSamplesFiresAtItsOwnTime) {
  physics::LongitudinalCoefficients c;
  c.cx = 0.9;
  mission::Mission m = testing::BallisticMission(1.0, c);
  m.initial.airspeed_m_s = 0;
  m.integrator.relative_tolerance = 1e-6;
  m.integrator.absolute_tolerance = 1e-6;
  m.integrator.output_interval_s = 0.01;
  m.integrator.max_time_s = 6;
  mission::Event drop;
  drop.name = "drop";
  drop.trigger.kind = mission::TriggerKind::kTime;
  drop.trigger.time_s = 2.537;
  mission::Action a;
  a.kind = mission::ActionKind::kMassChange;
  a.mass_change.mass_kg = 50;
  drop.actions = {a};
  m.events = {drop};
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  std::vector<Sample> samples;
  ASSERT_TRUE(simulation.Run([&](const Sample& s) { samples.push_back(s); }).ok());
  ASSERT_EQ(simulation.events().size(), 1u);
  EXPECT_DOUBLE_EQ(simulation.events()[0].time_s, 2.537);
  EXPECT_GT(simulation.solver_stats().steps, 0);

  // v(t) = v_t tanh(g t / v_t) from rest, v_t = sqrt(m g / k), k = 1/2 rho S C_X; after the
  // drop the same law continues from v(2.537) with the new mass.
  const double g = 9.80665;
  const double k = 0.5 * 1.0 * (M_PI / 4) * 0.9;
  const double vt1 = std::sqrt(100 * g / k), vt2 = std::sqrt(50 * g / k);
  const double v_drop = vt1 * std::tanh(g * 2.537 / vt1);
  for (const Sample& s : samples) {
    double v = 0;
    if (s.time_s <= 2.537) {
      v = vt1 * std::tanh(g * s.time_s / vt1);
    } else {  // v' = (g/vt2^2)(vt2^2 - v^2): v = vt2 tanh(g (t - t0) / vt2 + atanh(v0 / vt2))
      v = vt2 * std::tanh(g * (s.time_s - 2.537) / vt2 + std::atanh(v_drop / vt2));
    }
    EXPECT_NEAR(s.v_down_m_s, v, 1e-3) << "t = " << s.time_s;
  }
}

TEST(SimulationTest, AtmosphereLayerBoundaryIsAnIntegratorStop) {
  physics::LongitudinalCoefficients c;
  c.cx = 0.9;
  mission::Mission m = testing::BallisticMission(1.0, c);
  m.environment.atmosphere = physics::MakeUsStandard1976();
  m.initial.altitude_m = 11300;  // above the tropopause at 11019 m
  m.initial.airspeed_m_s = 100;
  m.initial.flight_path_angle_deg = -90;
  m.integrator.max_time_s = 6;
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  ASSERT_TRUE(simulation.Run(nullptr).ok());
  EXPECT_LT(simulation.current().altitude_m, 11000);
  EXPECT_EQ(simulation.solver_stats().restarts, 2) << "start, and the layer boundary";
}

TEST(SimulationTest, TrimmedStartStaysTrimmed) {
  mission::Mission m = testing::BallisticMission(1.0, {});
  std::vector<physics::AeroTableRow> rows;
  for (int a = 90; a <= 270; a += 5) {
    const double eps = (a - 180) * M_PI / 180;
    rows.push_back({double(a),
                    {0.9 - 0.6 * std::sin(eps) * std::sin(eps), -0.2 * std::sin(eps),
                     -0.15 * std::sin(eps), 0, 0, -0.3, 0}});
  }
  m.vehicle.aero.table = physics::AeroTable(rows);
  m.vehicle.mass.cg_B_m = Eigen::Vector3d(0, 0, 0.04);  // trims away from 180 deg
  m.initial.trim = true;
  m.integrator.max_time_s = 5;
  const std::vector<Sample> samples = RunAll(m);
  const double alpha0 = samples.front().alpha_deg;
  EXPECT_LT(alpha0, 179.0);
  for (const Sample& s : samples) {
    EXPECT_NEAR(s.alpha_deg, alpha0, 1e-3) << s.time_s;  // constant density: a true equilibrium
    EXPECT_NEAR(s.airspeed_m_s, samples.front().airspeed_m_s, 1e-4 * s.airspeed_m_s);
    EXPECT_NEAR(s.load_factor_g, 1.0, 1e-6);
  }
}


// What the sensors respond to (Sample::specific_force_B_m_s2, angular_acceleration_B_rad_s2,
// static_pressure_Pa): against the trajectory itself. The specific force is C_BE (a - g) with a
// the velocity's central difference; the angular acceleration the body rates'.
TEST(SimulationTest, TheSensorTruthIsTheTrajectorysOwnAcceleration) {
  auto mission = std::make_shared<const mission::Mission>(
      mission::LoadMission(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml"));
  SimulationOptions options;
  options.output_interval_s = 0.001;
  options.max_time_s = 3.0;  // before the drogue's snatch: smooth
  Simulation sim(mission, options);
  std::vector<Sample> samples;
  ASSERT_TRUE(sim.Run([&](const Sample& s) { samples.push_back(s); }).ok());
  ASSERT_GT(samples.size(), 2000u);
  const std::unique_ptr<physics::Atmosphere> us1976 = physics::MakeUsStandard1976();
  constexpr double kDegToRad = 3.14159265358979323846 / 180;
  for (size_t k = 100; k + 1 < samples.size(); k += 97) {
    const Sample& a = samples[k - 1];
    const Sample& b = samples[k];
    const Sample& c = samples[k + 1];
    const double dt = c.time_s - a.time_s;
    const Eigen::Vector3d accel_E((c.v_north_m_s - a.v_north_m_s) / dt,
                                  (c.v_east_m_s - a.v_east_m_s) / dt,
                                  (c.v_down_m_s - a.v_down_m_s) / dt);
    const Eigen::Matrix3d C_BE = physics::EarthToBody(physics::Quaternion(b.e0, b.e1, b.e2, b.e3));
    const Eigen::Vector3d f = C_BE * (accel_E - Eigen::Vector3d(0, 0, 9.80665));
    EXPECT_NEAR((f - b.specific_force_B_m_s2).norm(), 0, 1e-3 * f.norm()) << b.time_s;
    const Eigen::Vector3d w_dot =
        Eigen::Vector3d(c.p_deg_s - a.p_deg_s, c.q_deg_s - a.q_deg_s, c.r_deg_s - a.r_deg_s) *
        kDegToRad / dt;
    EXPECT_NEAR((w_dot - b.angular_acceleration_B_rad_s2).norm(), 0,
                1e-3 * std::max(1.0, w_dot.norm()))
        << b.time_s;
    EXPECT_NEAR(b.static_pressure_Pa, us1976->At(b.altitude_m).pressure_Pa, 1e-9);
    EXPECT_EQ(b.cg_B_m, mission->vehicle.mass.cg_B_m);
  }
}

}  // namespace
}  // namespace parasim::sim
