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

// A steady vertical descent at the canopy's terminal speed with the capsule swing_deg off the
// vertical, no aerodynamic moment on the capsule, and the axial force coefficient `capsule_cx`
// (0: no aerodynamics at all).
mission::Mission VerticalSwingMission(double capsule_cx, bool riser_along_flight_path,
                                      double damping_N_s_m = 5000.0, double swing_deg = 3) {
  mission::Mission m = SwingMission(kG, capsule_cx, 300.0, 0.0, damping_N_s_m);
  m.vehicle.mass.cg_B_m = Eigen::Vector3d(0.8, 0, 0);
  m.initial.flight_path_angle_deg = -90;
  m.initial.euler_deg = Eigen::Vector3d(0, -90 + 180 - swing_deg, 0);  // off the vertical
  m.initial.body_rates_rad_s = Eigen::Vector3d::Zero();
  m.initial.airspeed_m_s = std::sqrt(2 * 2600 * kG / (0.6 * 300.0));
  m.parachutes[0].deployment_velocity_deficit_m_s = 0;
  m.parachutes[0].stages = {{1.0, 1e-3, 2.0}};
  m.parachutes[0].suspension.riser_along_flight_path = riser_along_flight_path;
  m.integrator.max_time_s = 60;
  return m;
}

// Upward zero crossings of q after t_from, and the largest |q| before and after t_split.
struct SwingFigures {
  std::vector<double> crossings;
  double amplitude_early = 0, amplitude_late = 0;
  double period() const {
    return (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  }
};
SwingFigures Swing(const std::vector<Sample>& samples, double t_from, double t_split,
                   double t_to = 1e9) {
  SwingFigures f;
  for (size_t i = 1; i < samples.size(); ++i) {
    const Sample& a = samples[i - 1];
    const Sample& b = samples[i];
    if (b.time_s < t_from || b.time_s > t_to) continue;
    if (a.q_deg_s < 0 && b.q_deg_s >= 0) {
      f.crossings.push_back(a.time_s +
                            (b.time_s - a.time_s) * -a.q_deg_s / (b.q_deg_s - a.q_deg_s));
    }
    double& amplitude = b.time_s < t_split ? f.amplitude_early : f.amplitude_late;
    amplitude = std::max(amplitude, std::abs(b.q_deg_s));
  }
  return f;
}

TEST(Sm1SuspensionTest, SmallSwingHasThePendulumFrequencyOfCapsuleAndRiserAndDoesNotGrow) {
  // With the capsule's aerodynamics off the riser carries the payload's weight, F_R = m g. The
  // parachute moves along its riser, so the riser turns only as P moves across it: by
  // phi = x_P / d, x_P = y - l theta the attachment point's lateral offset (y the CG's, l =
  // |r_P - r_CG|, d the riser's length). Two degrees of freedom, y and theta:
  //   m y''     = -F phi
  //   I theta'' = -F l (theta - phi)
  // whose swing mode is close to sqrt(F l (1 + l / d) / I), the capsule turning about its CG
  // (physics/README.md, "The riser's direction"). The closed form below is that 2x2 problem's.
  const mission::Mission m = VerticalSwingMission(0.0, false);
  const RunResult run = RunAll(m);
  const double l = 2.05 - 0.8, mass = 2600, I = 1750, F = mass * kG;
  const mission::Suspension& s = m.parachutes[0].suspension;
  const double k =
      physics::SeriesStiffnessN_m(s.riser_stiffness_N_m, s.bridle_stiffness_N_m, s.bridle_count);
  const double d = s.unstretched_length_m + F / k;
  // det(K - w^2 M) = 0, K = F [[1/d, -l/d], [-l/d, l (1 + l/d)]], M = diag(m, I).
  const double a = mass * I, b = -(F / d * I + F * l * (1 + l / d) * mass),
               c = (F / d) * F * l * (1 + l / d) - (F * l / d) * (F * l / d);
  const double omega = std::sqrt((-b + std::sqrt(b * b - 4 * a * c)) / (2 * a));
  const SwingFigures swing = Swing(run.samples, 20, 30);
  ASSERT_GE(swing.crossings.size(), 10u);
  EXPECT_NEAR(swing.period(), 2 * M_PI / omega, 1e-3 * 2 * M_PI / omega);
  EXPECT_GT(swing.amplitude_early, 0.5) << "it swings";
  EXPECT_LE(swing.amplitude_late, swing.amplitude_early * 1.001) << "and the swing does not grow";
  // The riser carries the weight (the canopy has no mass of its own), to the swing's
  // second-order modulation of the tension.
  EXPECT_NEAR(run.samples.back().parachutes[0].riser_force_N, F, 5e-3 * F);
}

TEST(Sm1SuspensionTest, AlongTheFlightPathTheSwingHasThePeriodAboutTheCg) {
  // The paper's riser, along the payload's air-relative velocity at every instant, never turns
  // with P: the capsule swings about its CG under F_R l sin(theta), omega = sqrt(F_R l / I_yy).
  const RunResult run = RunAll(VerticalSwingMission(0.0, true));
  const double l = 2.05 - 0.8;
  const double omega = std::sqrt(2600 * kG * l / 1750);
  const SwingFigures swing = Swing(run.samples, 20, 30);
  ASSERT_GE(swing.crossings.size(), 10u);
  EXPECT_NEAR(swing.period(), 2 * M_PI / omega, 1e-3 * 2 * M_PI / omega);
  EXPECT_LE(swing.amplitude_late, swing.amplitude_early * 1.001);
}

TEST(Sm1SuspensionTest, ABluntCapsulesLiftFeedsTheSwingOnlyWithARiserAlongTheFlightPath) {
  // A blunt capsule's axial force tilts with its axis: its lift slope is dC_L/dalpha = -C_X < 0.
  // When the riser lies along the flight path its restoring torque acts on the angle of attack
  // alpha = theta - gamma, and the path's wobble under that lift, gamma' = q S C_L / (m V),
  // feeds the swing: alpha'' - (|a| + M_q) alpha' + omega^2 alpha = 0 with a = q S C_X / (m V),
  // so the swing grows at sigma = q S C_X / (2 m V) = rho V S C_X / (4 m) (M_q = 0 here). With a
  // trailing riser the torque acts on theta against a riser that barely turns, and the same
  // capsule's swing does not grow. The riser's damper is off: its work on the swing is of
  // fourth order in the amplitude (c l^2 A^2 / (8 I), 15 % of sigma at 3 deg) and would blur
  // the first-order figure, as would the canopy drag's damping of the tension's modulation at
  // twice the swing frequency (also of fourth order): the swing starts 1 deg off the vertical.
  // Measured: 0.94 sigma (gravity's restoring of the path, g / V, takes 2 % at this omega).
  const double cx = 1.5;
  const mission::Mission m = VerticalSwingMission(cx, true, 0.0, 1.0);
  const RunResult along = RunAll(m);
  const Sample& steady = along.samples[along.samples.size() / 2];
  const double S = M_PI * 2.8 * 2.8 / 4;
  const double sigma = steady.density_kg_m3 * steady.airspeed_m_s * S * cx / (4 * 2600);
  // The growth of the swing's envelope between two windows of whole cycles, 20-30 s and 50-60 s.
  const SwingFigures early = Swing(along.samples, 20, 30, 30);
  const SwingFigures late = Swing(along.samples, 50, 50, 60);
  const double measured = std::log(late.amplitude_late / early.amplitude_early) / 30;
  EXPECT_NEAR(measured, sigma, 0.1 * sigma) << "hand estimate " << sigma << " 1/s";

  const RunResult trailing = RunAll(VerticalSwingMission(cx, false, 0.0, 1.0));
  const SwingFigures t_early = Swing(trailing.samples, 20, 30, 30);
  const SwingFigures t_late = Swing(trailing.samples, 50, 50, 60);
  EXPECT_LT(t_late.amplitude_late, t_early.amplitude_early) << "the trailing riser's swing decays";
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
