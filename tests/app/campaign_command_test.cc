// `parasim campaign` end to end on the ballistic check mission: the rows do not depend on how
// many runs go at once, any run re-runs alone to the same row, and bad input exits 2.
#include "app/campaign_command.h"
#include "campaign/hdf5_table.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace parasim::app {
namespace {

namespace fs = std::filesystem;

class CampaignCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("campaign_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string WriteCampaign(const std::string& dispersions, int runs = 12) {
    const fs::path path = dir_ / "c.yaml";
    std::ofstream(path) << "mission: " << PARASIM_SOURCE_DIR << "/config/missions/ballistic.yaml\n"
                        << "runs: " << runs << "\nseed: 42\ndispersions:\n"
                        << dispersions;
    return path.string();
  }
  int Run(CampaignOptions o, const std::string& out) {
    o.out_dir = (dir_ / out).string();
    o.quiet = true;
    return RunCampaign(o, out_, err_);
  }
  static std::string Read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // The cells of a CSV row without quoted commas (the statuses here are "ok").
  static std::vector<std::string> Split(const std::string& row) {
    std::vector<std::string> cells;
    std::stringstream s(row);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    return cells;
  }
  static std::vector<std::string> Lines(const std::string& text) {
    std::vector<std::string> lines;
    std::stringstream s(text);
    for (std::string line; std::getline(s, line);) lines.push_back(line);
    return lines;
  }

  fs::path dir_;
  std::ostringstream out_, err_;
};

constexpr char kDispersions[] =
    "  - {path: vehicle.mass.mass_kg, normal: {sigma: 10, truncate_sigma: 3}}\n"
    "  - {path: initial_state.flight_path_angle_deg, uniform: {min: 5, max: 15}}\n"
    "  - {path: initial_state.airspeed_m_s, triangular: {min: -5, mode: 0, max: 10}}\n";

TEST_F(CampaignCommandTest, RowsDoNotDependOnTheNumberOfJobs) {
  CampaignOptions o;
  o.campaign_path = WriteCampaign(kDispersions);
  o.jobs = 1;
  ASSERT_EQ(Run(o, "one"), 0) << err_.str();
  o.jobs = 3;
  ASSERT_EQ(Run(o, "three"), 0) << err_.str();
  const std::string one = Read(dir_ / "one" / "runs.csv");
  EXPECT_EQ(one, Read(dir_ / "three" / "runs.csv"));
  const std::vector<std::string> rows = Lines(one);
  ASSERT_EQ(rows.size(), 13u);  // header and 12 runs
  EXPECT_EQ(rows[0].rfind("run,seed,status,anomalies,vehicle.mass.mass_kg,", 0), 0u) << rows[0];
  // Every run reached the ground, at different distances (the path angle is dispersed).
  std::vector<std::string> distances;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_NE(rows[i].find(",\"ok\",0,"), std::string::npos) << rows[i];
    distances.push_back(rows[i]);
  }
  EXPECT_NE(distances[0], distances[1]);
  // runs.h5 holds the same numbers, bit for bit (CSV numbers are shortest round-trip text).
  const auto h5 = campaign::ReadHdf5Column((dir_ / "one" / "runs.h5").string(), "ground_north_m");
  ASSERT_TRUE(h5.ok()) << h5.status().ToString();
  ASSERT_EQ(h5->size(), 12u);
  const std::vector<std::string> header = Split(rows[0]);
  const std::size_t north = static_cast<std::size_t>(
      std::find(header.begin(), header.end(), "ground_north_m") - header.begin());
  ASSERT_LT(north, header.size());
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(std::stod(Split(rows[i + 1])[north]), (*h5)[i]) << "run " << i;
  }
  EXPECT_FALSE(campaign::ReadHdf5Column((dir_ / "one" / "runs.h5").string(), "nothing").ok());
  const std::string summary = Read(dir_ / "one" / "summary.md");
  EXPECT_NE(summary.find("Landing 3-sigma ellipse (12 runs on the ground)"), std::string::npos)
      << summary;
  EXPECT_NE(summary.find("| vehicle.mass.mass_kg | 12 |"), std::string::npos) << summary;
}

TEST_F(CampaignCommandTest, AnyRunReRunsAloneToTheSameRowAndWritesItsTimeHistory) {
  CampaignOptions o;
  o.campaign_path = WriteCampaign(kDispersions);
  ASSERT_EQ(Run(o, "all"), 0) << err_.str();
  o.only = 7;
  ASSERT_EQ(Run(o, "seven"), 0) << err_.str();
  const std::vector<std::string> all = Lines(Read(dir_ / "all" / "runs.csv"));
  const std::vector<std::string> alone = Lines(Read(dir_ / "seven" / "run-7-row.csv"));
  ASSERT_EQ(alone.size(), 2u);
  EXPECT_EQ(alone[0], all[0]);
  EXPECT_EQ(alone[1], all[8]);  // run 7 is the 8th row after the header
  const std::vector<std::string> history = Lines(Read(dir_ / "seven" / "run-7.csv"));
  ASSERT_GT(history.size(), 100u);
  EXPECT_EQ(history[0].rfind("time_s,", 0), 0u) << history[0];
  o.only = 12;
  EXPECT_EQ(Run(o, "none"), 2);
  EXPECT_NE(err_.str().find("--only 12: the campaign has runs 0 to 11"), std::string::npos)
      << err_.str();
}

TEST_F(CampaignCommandTest, ShardsMergeIntoTheWholeCampaign) {
  // As a cluster runs it: three array jobs (--shard K/3), then one merge of their folders.
  CampaignOptions o;
  o.campaign_path = WriteCampaign(kDispersions, 10);
  ASSERT_EQ(Run(o, "whole"), 0) << err_.str();
  std::vector<std::string> shards;
  for (long k = 0; k < 3; ++k) {
    CampaignOptions s = o;
    s.shard_index = k;
    s.shard_count = 3;
    const std::string name = "shard" + std::to_string(k);
    ASSERT_EQ(Run(s, name), 0) << err_.str();
    shards.push_back((dir_ / name).string());
    EXPECT_EQ(Lines(Read(dir_ / name / "runs.csv")).size(), k == 0 ? 5u : 4u);  // 4, 3, 3 runs
  }
  CampaignOptions m = o;
  m.merge_dirs = shards;
  ASSERT_EQ(Run(m, "merged"), 0) << err_.str();
  EXPECT_EQ(Read(dir_ / "merged" / "runs.csv"), Read(dir_ / "whole" / "runs.csv"));
  EXPECT_EQ(Read(dir_ / "merged" / "summary.md"), Read(dir_ / "whole" / "summary.md"));
  // A shard missing, or given twice: refused with the reason.
  m.merge_dirs = {shards[0], shards[1]};
  EXPECT_EQ(Run(m, "partial"), 2);
  EXPECT_NE(err_.str().find("run 2 is in none of the shards given to --merge"), std::string::npos)
      << err_.str();
  m.merge_dirs = {shards[0], shards[1], shards[2], shards[0]};
  EXPECT_EQ(Run(m, "twice"), 2);
  EXPECT_NE(err_.str().find("is in more than one shard"), std::string::npos) << err_.str();
}

TEST_F(CampaignCommandTest, APathTheMissionDoesNotHaveIsBadInput) {
  CampaignOptions o;
  o.campaign_path = WriteCampaign("  - {path: vehicle.mass.mass_lb, normal: {sigma: 1}}\n");
  EXPECT_EQ(Run(o, "bad"), 2);
  EXPECT_NE(err_.str().find(o.campaign_path + ":5: path: 'vehicle.mass.mass_lb': the mission has "
                                              "no 'vehicle.mass.mass_lb'"),
            std::string::npos)
      << err_.str();
  EXPECT_FALSE(fs::exists(dir_ / "bad" / "runs.csv"));
}

TEST_F(CampaignCommandTest, TheArdCampaignFileNamesFieldsOfTheMissionAndItsRunsLand) {
  // config/campaigns/ard_dispersions.yaml: every path exists in the ARD mission (checked before
  // any run), and one of its runs lands with every event fired.
  CampaignOptions o;
  o.campaign_path = std::string(PARASIM_SOURCE_DIR) + "/config/campaigns/ard_dispersions.yaml";
  o.only = 3;
  ASSERT_EQ(Run(o, "ard"), 0) << err_.str();
  const std::vector<std::string> rows = Lines(Read(dir_ / "ard" / "run-3-row.csv"));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_NE(rows[1].find(",\"ok\",0,"), std::string::npos) << rows[1];
  EXPECT_EQ(rows[1].find(",,"), std::string::npos) << "no empty outcome: " << rows[1];
}

}  // namespace
}  // namespace parasim::app
