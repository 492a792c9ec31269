// The reference mission against the published ARD descent sequence (Guglieri 2012, table 1;
// spec ARD.md) and the paper's load ranges.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>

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

TEST_F(ArdReferenceTest, TimedEventsAreWithinOnePercentOfThePublishedAltitudes) {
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
    EXPECT_NEAR(e->altitude_m, time_altitude.second, 0.01 * time_altitude.second) << name;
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
  for (const sim::EventRecord& e : simulation_->events()) fired.push_back(e.name);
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

}  // namespace
}  // namespace parasim
