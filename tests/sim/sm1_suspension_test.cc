// SM1's suspension over whole runs: the riser's energy account (MODEL.md, "Riser": the stretch
// measured at the attachment point), the capsule's swing in the riser, and the snatch that must
// load its riser whatever its timing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "physics/parachute.h"
#include "physics/quaternion.h"
#include "physics/riser.h"
#include "sim/simulation.h"
#include "test_utilities/missions.h"

namespace parasim::sim {
namespace {

constexpr double kG = 9.80665;
constexpr double kDegToRad = M_PI / 180;

// A capsule-like body (CG off the axis, the riser attached at the apex) that deploys one
// parachute at t = 0.5 s with a deployment deficit, so that its riser loads at once and the
// capsule starts swinging in it. Aerodynamic moments are off throughout.
mission::Mission SwingMission(double gravity_m_s2, double capsule_cx, double canopy_drag_area_m2,
                              double canopy_mass_kg, double damping_N_s_m) {
  physics::LongitudinalCoefficients c;
  c.cx = capsule_cx;
  mission::Mission m = testing::BallisticMission(0.6, c);
  m.environment.gravity_m_s2 = gravity_m_s2;
  m.vehicle.mass.mass_kg = 2600;
  m.vehicle.mass.inertia_kg_m2 = Eigen::Vector3d(1970, 1750, 1570).asDiagonal();
  m.vehicle.mass.cg_B_m = Eigen::Vector3d(0.8, 0.05, 0.11);
  m.vehicle.aero.reference_diameter_m = 2.8;
  m.initial.airspeed_m_s = 60;
  m.initial.flight_path_angle_deg = -70;
  // The axis 25 deg off the flow, rolling and yawing a little: a 3-D swing.
  m.initial.euler_deg = Eigen::Vector3d(5, -70 + 180 - 25, 10);
  m.initial.body_rates_rad_s = Eigen::Vector3d(0.2, 0.4, -0.3);
  m.integrator.max_time_s = 40;
  m.integrator.output_interval_s = 0.01;
  mission::Parachute p;
  p.name = "main";
  p.nominal_diameter_m = 20;
  p.drag_area_m2 = canopy_drag_area_m2;
  p.porosity = 0.2;
  p.inflated_radius_m = 7;
  p.inflated_height_m = 4;
  p.mass_kg = canopy_mass_kg;
  p.deployment_velocity_deficit_m_s = 8;
  p.stages = {{1.0, 2.0, 2.0}};
  p.suspension.unstretched_length_m = 50;
  p.suspension.riser_stiffness_N_m = 2e5;
  p.suspension.bridle_stiffness_N_m = 4e5;
  p.suspension.bridle_count = 3;
  p.suspension.damping_N_s_m = damping_N_s_m;
  p.suspension.attachment_B_m = Eigen::Vector3d(2.05, 0, 0);
  m.parachutes.push_back(p);
  mission::Event deploy;
  deploy.name = "snatch";
  deploy.trigger.time_s = 0.5;
  deploy.actions = {mission::Action{mission::ActionKind::kSnatch, "main", 1, {}}};
  m.events = {deploy};
  return m;
}

struct RunResult {
  std::vector<Sample> samples;
  long riser_switches = 0;
  std::vector<std::string> anomalies;
};

RunResult RunAll(const mission::Mission& m) {
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  RunResult run;
  const Status s = simulation.Run([&](const Sample& sample) { run.samples.push_back(sample); });
  EXPECT_TRUE(s.ok()) << s.ToString();
  run.riser_switches = simulation.riser_switches();
  run.anomalies = simulation.anomalies();
  return run;
}

// Translational and rotational kinetic energy of the payload, its potential energy, the
// parachute's kinetic energy with its added mass, and the spring's energy 1/2 k delta^2 (taut
// side only: the riser is tension-only). The parachute's own weight is left out: the missions
// below give it no mass of its own (its inertia is the added mass alone), so gravity does no work
// on it.
double MechanicalEnergyJ(const mission::Mission& m, const Sample& s) {
  const Eigen::Vector3d v_E(s.v_north_m_s, s.v_east_m_s, s.v_down_m_s);
  const Eigen::Vector3d w_B = Eigen::Vector3d(s.p_deg_s, s.q_deg_s, s.r_deg_s) * kDegToRad;
  const Eigen::Matrix3d& I = m.vehicle.mass.inertia_kg_m2;
  double energy = 0.5 * s.mass_kg * v_E.squaredNorm() + 0.5 * w_B.dot(I * w_B) +
                  s.mass_kg * m.environment.gravity_m_s2 * s.altitude_m;
  const mission::Parachute& chute = m.parachutes[0];
  const ParachuteSample& p = s.parachutes[0];
  if (p.status != physics::CanopyStatus::kStowed) {
    const double k = physics::SeriesStiffnessN_m(chute.suspension.riser_stiffness_N_m,
                                                 chute.suspension.bridle_stiffness_N_m,
                                                 chute.suspension.bridle_count);
    const double stretch_m = std::max(0.0, p.strain * chute.suspension.unstretched_length_m);
    energy += 0.5 * (chute.mass_kg + p.added_mass_kg) * p.speed_m_s * p.speed_m_s +
              0.5 * k * stretch_m * stretch_m;
  }
  return energy;
}

// The samples from the snatch on.
std::vector<Sample> Deployed(const std::vector<Sample>& samples) {
  std::vector<Sample> out;
  for (const Sample& s : samples) {
    if (s.parachutes[0].status != physics::CanopyStatus::kStowed) out.push_back(s);
  }
  return out;
}

double MaxRateDegS(const std::vector<Sample>& samples) {
  double max_rate = 0;
  for (const Sample& s : samples) {
    max_rate = std::max(max_rate, Eigen::Vector3d(s.p_deg_s, s.q_deg_s, s.r_deg_s).norm());
  }
  return max_rate;
}

TEST(Sm1SuspensionTest, UndampedRiserConservesTheMechanicalEnergyOfTheSwing) {
  // No gravity, no aerodynamic force or moment, a canopy without drag: payload and parachute
  // exchange energy through the riser's spring alone, while the capsule swings and tumbles in it.
  const mission::Mission m = SwingMission(0.0, 0.0, 0.0, 0.0, 0.0);
  const RunResult run = RunAll(m);
  ASSERT_GT(run.samples.size(), 3000u);
  // From line stretch on (the canopy's added mass enters the account at the snatch).
  const std::vector<Sample> open = Deployed(run.samples);
  const double e0 = MechanicalEnergyJ(m, open.front());
  double max_spring_share = 0;
  for (const Sample& s : open) {
    ASSERT_NEAR(MechanicalEnergyJ(m, s), e0, 1e-6 * e0) << "t = " << s.time_s;
    const ParachuteSample& p = s.parachutes[0];
    max_spring_share = std::max(max_spring_share, p.riser_force_N);
  }
  EXPECT_GT(max_spring_share, 1e3) << "the riser carried load";
  EXPECT_GE(run.riser_switches, 1) << "it also recoiled slack at least once";
  EXPECT_TRUE(run.anomalies.empty());
}

TEST(Sm1SuspensionTest, WithTheCgReferenceTheRiserPutsEnergyIntoTheSwing) {
  // The check above can fail: with the paper's stretch at the CG, the riser's torque on the
  // capsule is a follower torque that no spring stores (the spec's earlier, wrong riser).
  mission::Mission m = SwingMission(0.0, 0.0, 0.0, 0.0, 0.0);
  m.parachutes[0].suspension.stretch_measured_at_cg = true;
  const RunResult run = RunAll(m);
  const std::vector<Sample> open = Deployed(run.samples);
  const double e0 = MechanicalEnergyJ(m, open.front());
  double worst = 0;
  for (const Sample& s : open) worst = std::max(worst, std::abs(MechanicalEnergyJ(m, s) - e0));
  EXPECT_GT(worst, 1e-5 * e0);  // 100 times the tolerance above (measured: 1.1e-4)
}

TEST(Sm1SuspensionTest, EnergyNeverIncreasesUnderDragAndDampingWithAerodynamicMomentsOff) {
  // Gravity, the capsule's axial drag, the canopy's drag and the riser's damper: every force
  // but gravity and the spring dissipates, so the mechanical energy falls at every sample (to the
  // integrator's tolerance) over 40 s of deployment, swing and steady descent.
  const mission::Mission m = SwingMission(kG, 0.9, 300.0, 0.0, 5000.0);
  const RunResult run = RunAll(m);
  ASSERT_GT(run.samples.size(), 3000u);
  const std::vector<Sample> open = Deployed(run.samples);
  double previous = MechanicalEnergyJ(m, open.front());
  const double scale = previous;
  for (const Sample& s : open) {
    const double energy = MechanicalEnergyJ(m, s);
    ASSERT_LE(energy, previous + 1e-9 * scale) << "t = " << s.time_s;
    previous = energy;
  }
  EXPECT_LT(MaxRateDegS(run.samples), 200.0) << "no spin-up";
  EXPECT_TRUE(run.anomalies.empty());
}

TEST(Sm1SuspensionTest, SmallSwingHasThePendulumFrequencyAboutTheCgAndDoesNotGrow) {
  // In a steady vertical descent with the capsule's aerodynamics off, the riser carries the
  // payload's weight, F_R = m g, and always pulls along the (vertical) path: no force moves the
  // CG sideways, so the capsule swings about its CG under the restoring torque F_R l sin(theta),
  // l = |r_P - r_CG|: omega = sqrt(F_R l / I_yy) for a swing in the pitch plane. (A pendulum
  // about a fixed P, sqrt(F_R l / I_P), would need the riser's end to stay put, not the CG.)
  mission::Mission m = SwingMission(kG, 0.0, 300.0, 0.0, 5000.0);
  m.vehicle.mass.cg_B_m = Eigen::Vector3d(0.8, 0, 0);
  m.initial.flight_path_angle_deg = -90;
  m.initial.euler_deg = Eigen::Vector3d(0, -90 + 180 - 3, 0);  // 3 deg off the vertical
  m.initial.body_rates_rad_s = Eigen::Vector3d::Zero();
  const double v_terminal = std::sqrt(2 * 2600 * kG / (0.6 * 300.0));
  m.initial.airspeed_m_s = v_terminal;
  m.parachutes[0].deployment_velocity_deficit_m_s = 0;
  m.parachutes[0].stages = {{1.0, 1e-3, 2.0}};
  m.integrator.max_time_s = 60;
  const RunResult run = RunAll(m);
  const double l = 2.05 - 0.8;
  const double omega = std::sqrt(2600 * kG * l / 1750);
  // Upward zero crossings of q after the opening transient (t > 20 s).
  std::vector<double> crossings;
  double amplitude_early = 0, amplitude_late = 0;
  for (size_t i = 1; i < run.samples.size(); ++i) {
    const Sample& a = run.samples[i - 1];
    const Sample& b = run.samples[i];
    if (b.time_s < 20) continue;
    if (a.q_deg_s < 0 && b.q_deg_s >= 0) {
      crossings.push_back(a.time_s + (b.time_s - a.time_s) * -a.q_deg_s / (b.q_deg_s - a.q_deg_s));
    }
    (b.time_s < 30 ? amplitude_early : amplitude_late) =
        std::max(b.time_s < 30 ? amplitude_early : amplitude_late, std::abs(b.q_deg_s));
  }
  ASSERT_GE(crossings.size(), 10u);
  const double period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  EXPECT_NEAR(period, 2 * M_PI / omega, 0.01 * 2 * M_PI / omega);
  EXPECT_GT(amplitude_early, 0.5) << "it swings";
  EXPECT_LE(amplitude_late, amplitude_early * 1.001) << "and the swing does not grow";
  // The riser carries the weight (the canopy has no mass of its own), to the swing's
  // second-order modulation of the tension.
  EXPECT_NEAR(run.samples.back().parachutes[0].riser_force_N, 2600 * kG, 5e-3 * 2600 * kG);
}

// A snatch on the switching surface with nothing to tell slack from taut: no gravity, no
// aerodynamics on the capsule, no deficit, and a canopy whose drag starts from zero (t^2 fill).
// Payload and canopy have the same speed and acceleration at line stretch, so the snatch guesses
// slack; then the canopy's drag grows and the riser stretches from the first instant (delta ~
// t^4), never dipping below zero: a root function starting at exactly zero would never be seen to
// cross it, and the riser would stretch without load for the rest of the flight.
mission::Mission SnatchOnTheSurfaceMission() {
  mission::Mission m = SwingMission(0.0, 0.0, 300.0, 0.0, 5000.0);
  m.initial.euler_deg = Eigen::Vector3d(0, -70 + 180, 0);  // on the flow
  m.initial.body_rates_rad_s = Eigen::Vector3d::Zero();
  m.vehicle.mass.cg_B_m = Eigen::Vector3d(0.8, 0, 0);
  m.parachutes[0].deployment_velocity_deficit_m_s = 0;
  m.integrator.max_time_s = 20;
  return m;
}

TEST(Sm1SuspensionTest, SnatchOnTheSwitchingSurfaceLoadsTheRiserAtOnce) {
  const RunResult run = RunAll(SnatchOnTheSurfaceMission());
  double loaded_at_s = -1, max_strain = 0;
  for (const Sample& s : run.samples) {
    const ParachuteSample& p = s.parachutes[0];
    if (loaded_at_s < 0 && p.riser_force_N > 100) loaded_at_s = s.time_s;
    max_strain = std::max(max_strain, p.strain);
  }
  EXPECT_GT(loaded_at_s, 0.5);
  EXPECT_LT(loaded_at_s, 1.0);
  EXPECT_LT(max_strain, 0.01);
  EXPECT_TRUE(run.anomalies.empty());
}

TEST(Sm1SuspensionTest, AParachuteThatNeverLoadsIsAnAnomaly) {
  // The same snatch with a canopy of no drag at all: nothing ever separates payload and canopy,
  // so the riser never carries a load; the run says so.
  mission::Mission m = SnatchOnTheSurfaceMission();
  m.parachutes[0].drag_area_m2 = 0;
  const RunResult run = RunAll(m);
  ASSERT_EQ(run.anomalies.size(), 1u);
  EXPECT_NE(run.anomalies[0].find("main was deployed at t = 0.5 s but its riser never carried"),
            std::string::npos)
      << run.anomalies[0];
}

TEST(Sm1SuspensionTest, ARiserStretchedBeyondFiftyPercentIsAnAnomaly) {
  mission::Mission m = SnatchOnTheSurfaceMission();
  m.parachutes[0].suspension.riser_stiffness_N_m = 50;  // a rubber band
  m.parachutes[0].suspension.bridle_stiffness_N_m = 1e5;
  m.parachutes[0].suspension.damping_N_s_m = 50;
  m.integrator.max_time_s = 3;  // 25 m of stretch come within a second
  Simulation simulation(std::make_shared<const mission::Mission>(m));
  ASSERT_TRUE(simulation.Run(nullptr).ok());
  ASSERT_EQ(simulation.anomalies().size(), 1u);
  EXPECT_NE(simulation.anomalies()[0].find("main riser stretched to"), std::string::npos)
      << simulation.anomalies()[0];
  // It is in the event table too.
  int anomaly_events = 0;
  for (const EventRecord& e : simulation.events()) anomaly_events += e.name == "anomaly";
  EXPECT_EQ(anomaly_events, 1);
}

}  // namespace
}  // namespace parasim::sim
