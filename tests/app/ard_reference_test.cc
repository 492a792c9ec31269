// The reference mission against the published ARD descent sequence (Guglieri 2012, table 1;
// spec ARD.md) and the paper's load ranges.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mission/mission_loader.h"
#include "sim/simulation.h"

namespace parasim {
namespace {

class ArdReferenceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    mission_ = std::make_shared<const mission::Mission>(
        mission::LoadMission(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml"));
    simulation_ = new sim::Simulation(mission_);
    status_ = simulation_->Run(nullptr);
  }
  static void TearDownTestSuite() { delete simulation_; }

  const sim::EventRecord* Event(const std::string& name) const {
    for (const sim::EventRecord& e : simulation_->events()) {
      if (e.name == name) return &e;
    }
    return nullptr;
  }

  static std::shared_ptr<const mission::Mission> mission_;
  static sim::Simulation* simulation_;
  static Status status_;
};

std::shared_ptr<const mission::Mission> ArdReferenceTest::mission_;
sim::Simulation* ArdReferenceTest::simulation_ = nullptr;
Status ArdReferenceTest::status_;

TEST_F(ArdReferenceTest, RunsToTheGround) {
  ASSERT_TRUE(status_.ok()) << status_.ToString();
  EXPECT_EQ(simulation_->finish_reason(), "ground reached");
  EXPECT_NEAR(simulation_->current().altitude_m, 0.0, 1e-3);
}

TEST_F(ArdReferenceTest, TimedEventsAreWithinHalfAPercentOfThePublishedAltitudes) {
  const std::map<std::string, std::pair<double, double>> published = {
      {"drogue_snatch", {3.34, 13430}},
      {"drogue_disreef", {9.34, 12546}},
      {"main_snatch", {82.30, 6364}},
      {"main_stage2", {88.30, 6092}},
      {"main_stage3", {94.55, 5950}}};
  for (const auto& [name, time_altitude] : published) {
    const sim::EventRecord* e = Event(name);
    ASSERT_NE(e, nullptr) << name;
    EXPECT_NEAR(e->time_s, time_altitude.first, 1e-9) << name;
    EXPECT_NEAR(e->altitude_m, time_altitude.second, 0.005 * time_altitude.second) << name;
  }
  const sim::EventRecord* start = Event("mortar_fire");
  ASSERT_NE(start, nullptr);
  EXPECT_DOUBLE_EQ(start->altitude_m, 13994);
}

TEST_F(ArdReferenceTest, EventsFireInThePublishedOrder) {
  const std::vector<std::string> order = {
      "mortar_fire", "cover_separation", "drogue_snatch", "drogue_disreef",   "drogue_bridles_cut",
      "main_snatch", "main_stage2",      "main_stage3",   "main_bridle1_cut", "ground"};
  std::vector<std::string> fired;
  // The run's log (the parachutes' own records, deployed, inflated..., are in events() too).
  for (const sim::EventRecord& e : simulation_->events()) {
    if (sim::IsRunLogKind(e.kind)) fired.push_back(e.name);
  }
  EXPECT_EQ(fired, order);
  // The altitude-triggered ones fire at their altitudes.
  EXPECT_NEAR(Event("cover_separation")->altitude_m, 13666, 1e-3);
  EXPECT_NEAR(Event("drogue_bridles_cut")->altitude_m, 6461, 1e-3);
  EXPECT_NEAR(Event("main_bridle1_cut")->altitude_m, 5360, 1e-3);
}

TEST_F(ArdReferenceTest, PeakLoadsStayInThePublishedRanges) {
  // The paper's simulated loads stay below about 50 kN for the drogue and 200 kN for the mains;
  // load-factor peaks of a few g at each snatch and disreef.
  const sim::Peaks& peaks = simulation_->peaks();
  ASSERT_EQ(peaks.riser_force_N.size(), 2u);
  EXPECT_LT(peaks.riser_force_N[0].value, 50e3);
  EXPECT_LT(peaks.canopy_force_N[0].value, 50e3);
  EXPECT_LT(peaks.riser_force_N[1].value, 200e3);
  EXPECT_LT(peaks.canopy_force_N[1].value, 200e3);
  EXPECT_GT(peaks.riser_force_N[0].value, 10e3);  // the drogue really decelerated the capsule
  EXPECT_GT(peaks.riser_force_N[1].value, 50e3);
  EXPECT_GT(peaks.load_factor_g.value, 1.5);
  EXPECT_LT(peaks.load_factor_g.value, 10.0);
}

TEST_F(ArdReferenceTest, SplashdownSpeedIsThatOfTheMainCluster) {
  // Steady descent: drag of the cluster (and the capsule) carries the weight at sea level.
  const mission::Parachute& main = mission_->parachutes[1];
  const double area = main.canopy_count * main.drag_area_m2 * main.cluster_efficiency;
  const double mass = simulation_->current().mass_kg + main.mass_kg;
  const double v_canopy_only = std::sqrt(2 * mass * 9.80665 / (1.225 * area));
  EXPECT_LT(simulation_->current().airspeed_m_s, v_canopy_only);
  EXPECT_GT(simulation_->current().airspeed_m_s, 0.9 * v_canopy_only);
}

TEST_F(ArdReferenceTest, NoAnomalies) { EXPECT_TRUE(simulation_->anomalies().empty()); }

// The capsule's angle of attack under the mains, after the openings: it hangs from the apex, so
// the riser's line passes through the CG: alpha = 180 deg - atan(z_cg / (x_P - x_cg)).
class ArdAttitudeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto mission = std::make_shared<const mission::Mission>(
        mission::LoadMission(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml"));
    const Eigen::Vector3d cg = mission->vehicle.mass.cg_B_m;
    const Eigen::Vector3d attachment = mission->parachutes[1].suspension.attachment_B_m;
    hang_alpha_deg_ = 180 - std::atan2(cg[2], attachment[0] - cg[0]) * 180 / M_PI;
    sim::Simulation simulation(mission);
    status_ = simulation.Run([](const sim::Sample& s) { samples_.push_back(s); });
  }
  // The largest |alpha - hang| and |q| over [from_s, to_s).
  static std::pair<double, double> Swing(double from_s, double to_s) {
    double alpha = 0, q = 0;
    for (const sim::Sample& s : samples_) {
      if (s.time_s < from_s || s.time_s >= to_s) continue;
      alpha = std::max(alpha, std::abs(s.alpha_deg - hang_alpha_deg_));
      q = std::max(q, std::abs(s.q_deg_s));
    }
    return {alpha, q};
  }
  static inline std::vector<sim::Sample> samples_;
  static inline double hang_alpha_deg_ = 0;
  static inline Status status_;
};

TEST_F(ArdAttitudeTest, UnderTheMainsTheCapsuleSwingsAboutItsHangAndTheSwingDecays) {
  ASSERT_TRUE(status_.ok()) << status_.ToString();
  EXPECT_NEAR(hang_alpha_deg_, 174.8, 0.1);
  // The last opening ends at 94.55 + 14.5 s. Measured with the trailing riser (MODEL.md,
  // "Riser"): within 5.9 deg of the hang over 110-150 s, 4.3 deg over 150-300 s, 2.5 deg over
  // 300-500 s, 1.8 deg to the ground. (With the riser along the flight path, the paper's, it was
  // 7.3, 5 and 4.4 deg; with the stretch at the CG as well, +-65 deg to the ground.)
  const auto [alpha_110, q_110] = Swing(110, 150);
  const auto [alpha_150, q_150] = Swing(150, 300);
  const auto [alpha_300, q_300] = Swing(300, 500);
  const auto [alpha_500, q_500] = Swing(500, 1e9);
  EXPECT_LT(alpha_110, 6.5);
  EXPECT_LT(alpha_150, 4.8);
  EXPECT_LT(alpha_300, 3.0);
  EXPECT_LT(alpha_500, 2.2);
  EXPECT_LT(alpha_500, alpha_300);
  EXPECT_LT(alpha_300, alpha_150);
  EXPECT_LT(q_150, 22.0);
}

TEST_F(ArdAttitudeTest, UnderTheDrogueTheCapsuleHangsNearItsTrim) {
  // The drogue hangs from the same apex. With the riser along the flight path the capsule's
  // negative lift slope fed a swing that grew to +-36 deg by the drogue's release
  // (Sm1SuspensionTest.ABluntCapsulesLiftFeedsTheSwingOnlyWithARiserAlongTheFlightPath); with
  // the trailing riser it stays within 4.6 deg of the hang over 30-80 s (measured).
  ASSERT_TRUE(status_.ok()) << status_.ToString();
  const auto [alpha_30, q_30] = Swing(30, 80);
  EXPECT_LT(alpha_30, 5.5);
  EXPECT_LT(q_30, 16.0);
}

// Every snatch loads its riser, whatever its timing and the capsule's state at that moment: the
// main snatch swept over 80-84 s (the drogue is released at 81 s: with and without it, and at every
// phase of the capsule's swing), with three inertias and three deployment deficits.
TEST(ArdSnatchSweepTest, EveryMainSnatchLoadsItsRiser) {
  const mission::Mission base =
      mission::LoadMission(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml");
  struct Case {
    double snatch_s, inertia_scale, deficit_m_s;
  };
  std::vector<Case> cases;
  for (int k = 0; k <= 40; ++k) cases.push_back({80.0 + 0.1 * k, 1.0, 0.0});
  for (double t : {81.40, 81.50, 83.50}) {
    for (double scale : {0.5, 2.0}) cases.push_back({t, scale, 0.0});
    for (double deficit : {2.0, 6.0}) cases.push_back({t, 1.0, deficit});
  }
  for (const Case& c : cases) {
    mission::Mission m = base;
    for (mission::Event& e : m.events) {
      if (e.name == "main_snatch") e.trigger.time_s = c.snatch_s;
    }
    m.vehicle.mass.inertia_kg_m2 *= c.inertia_scale;
    m.parachutes[1].deployment_velocity_deficit_m_s = c.deficit_m_s;
    sim::SimulationOptions options;
    options.stop_altitude_m = 5000;
    options.output_interval_s = 0.05;
    sim::Simulation simulation(std::make_shared<const mission::Mission>(m), options);
    double loaded_at_s = -1, max_strain = 0;
    const Status s = simulation.Run([&](const sim::Sample& sample) {
      const sim::ParachuteSample& main = sample.parachutes[1];
      if (loaded_at_s < 0 && main.riser_force_N > 1e3) loaded_at_s = sample.time_s;
      max_strain = std::max(max_strain, main.strain);
    });
    const std::string label = "snatch at " + std::to_string(c.snatch_s) + " s, inertia x" +
                              std::to_string(c.inertia_scale) + ", deficit " +
                              std::to_string(c.deficit_m_s) + " m/s";
    ASSERT_TRUE(s.ok()) << label << ": " << s.ToString();
    EXPECT_GE(loaded_at_s, c.snatch_s) << label;
    EXPECT_LT(loaded_at_s, c.snatch_s + 3.0) << label;
    EXPECT_LT(max_strain, 0.1) << label;
    EXPECT_TRUE(simulation.anomalies().empty()) << label;
    // Under the mains at 5 km the capsule falls at about their terminal speed, not at 130 m/s.
    EXPECT_LT(simulation.current().airspeed_m_s, 15.0) << label;
  }
}

}  // namespace
}  // namespace parasim
