// The reference mission run with SM2 (its own calibration, the mission's sm2.calibration) against
// the published ARD descent sequence (Guglieri 2012, table 1; spec ARD.md): the events in the
// published order, the timed ones within 1 % of the published altitudes; and the capsule's
// attitude under the mains: near its hang after the openings, its roll rate bounded after the
// bridle cut (the suspension's torsion and the cluster's spin damping, docs/sm1-vs-sm2.md).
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

class ArdSm2ReferenceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto mission = std::make_shared<const mission::Mission>(
        mission::LoadMission(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml"));
    sim::SimulationOptions options;
    options.model = sim::ModelKind::kSm2;
    options.output_interval_s = 0.05;
    simulation_ = new sim::Simulation(mission, options);
    status_ = simulation_->Run([](const sim::Sample& s) { samples_.push_back(s); });
  }
  static void TearDownTestSuite() { delete simulation_; }

  static const sim::EventRecord* Event(const std::string& name) {
    for (const sim::EventRecord& e : simulation_->events()) {
      if (e.name == name) return &e;
    }
    return nullptr;
  }
  // The largest |f(sample)| over [from_s, to_s).
  template <typename F>
  static double Largest(double from_s, double to_s, F f) {
    double out = 0;
    for (const sim::Sample& s : samples_) {
      if (s.time_s >= from_s && s.time_s < to_s) out = std::max(out, std::abs(f(s)));
    }
    return out;
  }
  static double Mean(double from_s, double to_s, double (*f)(const sim::Sample&)) {
    double sum = 0;
    int n = 0;
    for (const sim::Sample& s : samples_) {
      if (s.time_s >= from_s && s.time_s < to_s) {
        sum += f(s);
        ++n;
      }
    }
    return n > 0 ? sum / n : 0;
  }

  static inline sim::Simulation* simulation_ = nullptr;
  static inline Status status_;
  static inline std::vector<sim::Sample> samples_;
};

TEST_F(ArdSm2ReferenceTest, RunsToTheGroundWithoutAnomalies) {
  ASSERT_TRUE(status_.ok()) << status_.ToString();
  EXPECT_EQ(simulation_->finish_reason(), "ground reached");
  EXPECT_TRUE(simulation_->anomalies().empty());
}

TEST_F(ArdSm2ReferenceTest, TimedEventsAreWithinOnePercentOfThePublishedAltitudes) {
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
}

TEST_F(ArdSm2ReferenceTest, EventsFireInThePublishedOrder) {
  // In particular the drogue is released before the mains are snatched.
  const std::vector<std::string> order = {
      "mortar_fire", "cover_separation", "drogue_snatch", "drogue_disreef",   "drogue_bridles_cut",
      "main_snatch", "main_stage2",      "main_stage3",   "main_bridle1_cut", "ground"};
  std::vector<std::string> fired;
  // The run's log (the parachutes' own records, deployed, inflated..., are in events() too).
  for (const sim::EventRecord& e : simulation_->events()) {
    if (sim::IsRunLogKind(e.kind)) fired.push_back(e.name);
  }
  EXPECT_EQ(fired, order);
  EXPECT_NEAR(Event("drogue_bridles_cut")->altitude_m, 6461, 1e-3);
  EXPECT_NEAR(Event("main_bridle1_cut")->altitude_m, 5360, 1e-3);
}

TEST_F(ArdSm2ReferenceTest, UnderTheMainsTheCapsuleStaysNearItsHang) {
  ASSERT_TRUE(status_.ok()) << status_.ToString();
  // After the last opening (94.55 s + its fill) and before the bridle cut: near the mean.
  const double cut_s = Event("main_bridle1_cut")->time_s;
  const double end_s = samples_.back().time_s;
  auto alpha = [](const sim::Sample& s) { return s.alpha_deg; };
  const double hang_deg = Mean(120, cut_s, +alpha);
  EXPECT_LT(Largest(120, cut_s, [&](const sim::Sample& s) { return s.alpha_deg - hang_deg; }), 3.0);
  // On two bridles it hangs at another angle: near that after the transient.
  const double tilted_deg = Mean(cut_s + 60, end_s, +alpha);
  EXPECT_LT(
      Largest(cut_s + 60, end_s, [&](const sim::Sample& s) { return s.alpha_deg - tilted_deg; }),
      3.0);
}

TEST_F(ArdSm2ReferenceTest, AfterTheBridleCutTheRollRateStaysBounded) {
  ASSERT_TRUE(status_.ok()) << status_.ToString();
  const double cut_s = Event("main_bridle1_cut")->time_s;
  const double end_s = samples_.back().time_s;
  auto p = [](const sim::Sample& s) { return s.p_deg_s; };
  // Without torsion it grew without limit (to 82 deg/s at the ground); now the last part of the
  // descent spins no faster than the transient after the cut, and slowly.
  const double transient = Largest(cut_s, cut_s + 100, p);
  const double late = Largest(end_s - 200, end_s, p);
  EXPECT_LT(late, 5.0);
  EXPECT_LE(late, transient + 0.1);
}

}  // namespace
}  // namespace parasim
