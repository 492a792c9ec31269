// `parasim campaign` end to end on the ballistic check mission: the rows do not depend on how
// many runs go at once, any run re-runs alone to the same row, and bad input exits 2.
#include "app/campaign_command.h"
#include "app/run_command.h"
#include "campaign/hdf5_table.h"
#include "test_utilities/text_files.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace parasim::app {
namespace {

namespace fs = std::filesystem;
using parasim::test::Lines;
using parasim::test::ReadFile;
using parasim::test::Split;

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
  const std::string one = ReadFile(dir_ / "one" / "runs.csv");
  EXPECT_EQ(one, ReadFile(dir_ / "three" / "runs.csv"));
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
  const std::string summary = ReadFile(dir_ / "one" / "summary.md");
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
  const std::vector<std::string> all = Lines(ReadFile(dir_ / "all" / "runs.csv"));
  const std::vector<std::string> alone = Lines(ReadFile(dir_ / "seven" / "run-7-row.csv"));
  ASSERT_EQ(alone.size(), 2u);
  EXPECT_EQ(alone[0], all[0]);
  EXPECT_EQ(alone[1], all[8]);  // run 7 is the 8th row after the header
  const std::vector<std::string> history = Lines(ReadFile(dir_ / "seven" / "run-7.csv"));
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
    EXPECT_EQ(Lines(ReadFile(dir_ / name / "runs.csv")).size(), k == 0 ? 5u : 4u);  // 4, 3, 3 runs
  }
  CampaignOptions m = o;
  m.merge_dirs = shards;
  // In another second than the whole run: HDF5 would write the time into each object's header.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  ASSERT_EQ(Run(m, "merged"), 0) << err_.str();
  EXPECT_EQ(ReadFile(dir_ / "merged" / "runs.csv"), ReadFile(dir_ / "whole" / "runs.csv"));
  EXPECT_EQ(ReadFile(dir_ / "merged" / "summary.md"), ReadFile(dir_ / "whole" / "summary.md"));
  EXPECT_TRUE(ReadFile(dir_ / "merged" / "runs.h5") == ReadFile(dir_ / "whole" / "runs.h5"))
      << "runs.h5 differs";
  // A shard missing, or given twice: refused with the reason.
  m.merge_dirs = {shards[0], shards[1]};
  EXPECT_EQ(Run(m, "partial"), 2);
  EXPECT_NE(err_.str().find("run 2 is in none of the shards given to --merge"), std::string::npos)
      << err_.str();
  m.merge_dirs = {shards[0], shards[1], shards[2], shards[0]};
  EXPECT_EQ(Run(m, "twice"), 2);
  EXPECT_NE(err_.str().find("is in more than one shard"), std::string::npos) << err_.str();
}

TEST_F(CampaignCommandTest, AResumedCampaignTakesTheJournalsRowsAndRunsOnlyTheRest) {
  CampaignOptions o;
  o.campaign_path = WriteCampaign(kDispersions, 10);
  ASSERT_EQ(Run(o, "reference"), 0) << err_.str();
  const std::vector<std::string> reference = Lines(ReadFile(dir_ / "reference" / "runs.csv"));
  ASSERT_EQ(reference.size(), 11u);
  // As an interruption leaves it: three finished runs in the order they finished, run 5's
  // landing time marked (a run redone would not give it), and a last line cut short.
  std::string marked = reference[6];  // run 5
  const std::vector<std::string> cells = Split(reference[6]);
  const std::size_t ground_time = 4 + 3;  // run, seed, status, anomalies, 3 inputs
  marked.replace(marked.find(cells[ground_time]), cells[ground_time].size(), "12345");
  ASSERT_NE(marked, reference[6]);
  fs::create_directories(dir_ / "resumed");
  std::ofstream(dir_ / "resumed" / "runs.partial.csv") << reference[0] << "\n"
                                                       << reference[8] << "\n"
                                                       << marked << "\n"
                                                       << reference[3] << "\n"
                                                       << reference[4].substr(0, 20);
  o.jobs = 2;
  o.quiet = false;  // for the closing line
  o.out_dir = (dir_ / "resumed").string();
  ASSERT_EQ(RunCampaign(o, out_, err_), 0) << err_.str();
  EXPECT_NE(out_.str().find("3 of the runs from"), std::string::npos) << out_.str();
  const std::vector<std::string> resumed = Lines(ReadFile(dir_ / "resumed" / "runs.csv"));
  ASSERT_EQ(resumed.size(), reference.size());
  for (std::size_t i = 0; i < resumed.size(); ++i) {
    EXPECT_EQ(resumed[i], i == 6 ? marked : reference[i]) << "line " << i;
  }
  EXPECT_FALSE(fs::exists(dir_ / "resumed" / "runs.partial.csv")) << "the journal has served";
  // A journal of another campaign (other columns) is refused, and left alone.
  fs::create_directories(dir_ / "other");
  std::ofstream(dir_ / "other" / "runs.partial.csv") << "run,seed,status,anomalies,x\n";
  EXPECT_EQ(Run(o, "other"), 2);
  EXPECT_NE(err_.str().find("runs.partial.csv:1: the journal of another campaign"),
            std::string::npos)
      << err_.str();
  EXPECT_TRUE(fs::exists(dir_ / "other" / "runs.partial.csv"));
}

TEST_F(CampaignCommandTest, ACampaignKilledMidwayResumesToTheSameBytes) {
  // ARD runs (a few tenths of a second each) in a child process, killed with SIGKILL once it has
  // journaled three of them; then resumed, to the outputs of an uninterrupted run, byte for byte.
  const fs::path path = dir_ / "ard.yaml";
  std::ofstream(path) << "mission: " << PARASIM_SOURCE_DIR << "/config/missions/ard.yaml\n"
                      << "runs: 8\nseed: 77\ndispersions:\n"
                         "  - {path: vehicle.mass.mass_kg, normal: {sigma: 27}}\n"
                         "  - {path: initial_state.airspeed_m_s, normal: {sigma: 5}}\n";
  CampaignOptions o;
  o.campaign_path = path.string();
  o.jobs = 2;
  ASSERT_EQ(Run(o, "whole"), 0) << err_.str();
  const fs::path out = dir_ / "killed";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    CampaignOptions c = o;
    c.jobs = 1;
    c.out_dir = out.string();
    c.quiet = true;
    std::ostringstream sink;
    _exit(RunCampaign(c, sink, sink));
  }
  const auto journaled = [&] {
    return static_cast<long>(Lines(ReadFile(out / "runs.partial.csv")).size()) - 1;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (journaled() < 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child ended before it was killed";
  const long done = journaled();
  EXPECT_GE(done, 3);
  EXPECT_LT(done, 8);
  EXPECT_FALSE(fs::exists(out / "runs.csv"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // another second for runs.h5
  ASSERT_EQ(Run(o, "killed"), 0) << err_.str();
  for (const char* table : {"runs.csv", "runs.h5", "summary.md"}) {
    EXPECT_TRUE(ReadFile(out / table) == ReadFile(dir_ / "whole" / table)) << table << " differs";
  }
}

TEST(CampaignShardTest, TheIndexIsANumberOrAnEnvironmentVariableOfTheJobArray) {
  CampaignOptions o;
  std::string error;
  ASSERT_TRUE(ParseShard("3/16", &o, &error)) << error;
  EXPECT_EQ(o.shard_index, 3);
  EXPECT_EQ(o.shard_count, 16);
  ::setenv("PARASIM_TEST_SHARD_INDEX", "5", 1);
  ASSERT_TRUE(ParseShard("PARASIM_TEST_SHARD_INDEX/8", &o, &error)) << error;
  EXPECT_EQ(o.shard_index, 5);
  EXPECT_EQ(o.shard_count, 8);
  ::setenv("PARASIM_TEST_SHARD_INDEX", "5x", 1);
  EXPECT_FALSE(ParseShard("PARASIM_TEST_SHARD_INDEX/8", &o, &error));
  EXPECT_NE(error.find("PARASIM_TEST_SHARD_INDEX='5x' is not a whole number"), std::string::npos)
      << error;
  ::unsetenv("PARASIM_TEST_SHARD_INDEX");
  EXPECT_FALSE(ParseShard("PARASIM_TEST_SHARD_INDEX/8", &o, &error));
  EXPECT_NE(error.find("PARASIM_TEST_SHARD_INDEX is not set"), std::string::npos) << error;
  for (const char* bad : {"3", "3/", "3/0", "/4", "3/4x", "3.5/4", "3-/4"}) {
    EXPECT_FALSE(ParseShard(bad, &o, &error)) << bad;
  }
  // Out of range is the campaign's check (it knows N): exit 2 with K/N in the message.
  ASSERT_TRUE(ParseShard("-1/4", &o, &error));
  EXPECT_EQ(o.shard_index, -1);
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
  const std::vector<std::string> rows = Lines(ReadFile(dir_ / "ard" / "run-3-row.csv"));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_NE(rows[1].find(",\"ok\",0,"), std::string::npos) << rows[1];
  EXPECT_EQ(rows[1].find(",,"), std::string::npos) << "no empty outcome: " << rows[1];
}

// The ARD mission's text with its tables named by absolute path (so that a copy in another
// folder loads) and, if given, these steady wind rows.
std::string ArdMissionText(const std::string& wind_rows) {
  std::ifstream in(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml");
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  const std::string aero = std::string(PARASIM_SOURCE_DIR) + "/config/aero/";
  for (std::size_t at = text.find("../aero/"); at != std::string::npos;
       at = text.find("../aero/", at)) {
    text.replace(at, 8, aero);
  }
  const std::string gravity = "  gravity: {model: constant, g0_m_s2: 9.80665}\n";
  const std::size_t g = text.find(gravity);
  EXPECT_NE(g, std::string::npos);
  if (!wind_rows.empty()) text.insert(g + gravity.size(), "  wind:\n" + wind_rows);
  return text;
}

TEST_F(CampaignCommandTest, APickedAndTurnedWindProfileFliesAsTheSameMissionWrittenByHand) {
  // Two profile files; every run turns the one it picks a quarter turn (north -> east).
  std::ofstream(dir_ / "west.csv") << "altitude_m,north_m_s,east_m_s\n0,0,-8\n8000,0,-25\n";
  std::ofstream(dir_ / "north.csv") << "altitude_m,north_m_s\n0,6\n14000,30\n";
  std::ofstream(dir_ / "base.yaml") << ArdMissionText("");
  const fs::path campaign = dir_ / "winds.yaml";
  std::ofstream(campaign) << "mission: base.yaml\nruns: 4\nseed: 3\ndispersions:\n"
                             "  - {path: wind.rotation_deg, choice: {values: [90]}}\n"
                             "  - {path: wind.profile, choice: {files: [west.csv, north.csv]}}\n";
  CampaignOptions o;
  o.campaign_path = campaign.string();
  o.jobs = 2;
  ASSERT_EQ(Run(o, "all"), 0) << err_.str();
  const std::vector<std::string> rows = Lines(ReadFile(dir_ / "all" / "runs.csv"));
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].rfind("run,seed,status,anomalies,wind.rotation_deg,wind.profile,", 0), 0u)
      << rows[0];
  // Which file each run picked (its index), and where it landed.
  std::vector<int> picked;
  std::vector<double> east;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> cells = Split(rows[i]);
    EXPECT_EQ(cells[4], "90");
    picked.push_back(std::stoi(cells[5]));
    east.push_back(std::stod(cells[8]));  // ground_north_m is cells[7], ground_east_m cells[8]
  }
  // The quarter-turned westerly (towards west) blows towards north, the northerly towards
  // east: only the latter carries the capsule east, by kilometres over its 15-minute descent.
  for (std::size_t i = 0; i < picked.size(); ++i) {
    if (picked[i] == 1) {
      EXPECT_GT(east[i], 5000.0) << "run " << i;
    } else {
      EXPECT_LT(std::abs(east[i]), 100.0) << "run " << i;
    }
  }
  // Seed 3 picks west, north, west, north; runs 0 and 1 re-run alone and fly as the same
  // mission with the picked rows turned a quarter by hand, (n, e) -> (-e, n).
  ASSERT_EQ(picked, (std::vector<int>{0, 1, 0, 1}));
  const char* const turned[] = {
      "    - {altitude_m: 0, north_m_s: 8, east_m_s: 0}\n"
      "    - {altitude_m: 8000, north_m_s: 25, east_m_s: 0}\n",
      "    - {altitude_m: 0, north_m_s: 0, east_m_s: 6}\n"
      "    - {altitude_m: 14000, north_m_s: 0, east_m_s: 30}\n"};
  for (int run = 0; run < 2; ++run) {
    o.only = run;
    ASSERT_EQ(Run(o, "alone"), 0) << err_.str();
    std::ofstream(dir_ / "by_hand.yaml") << ArdMissionText(turned[run]);
    RunOptions r;
    r.mission_path = (dir_ / "by_hand.yaml").string();
    r.csv_path = (dir_ / "by_hand.csv").string();
    r.quiet = true;
    ASSERT_EQ(RunMission(r, out_, err_), 0) << err_.str();
    const std::string history = ReadFile(dir_ / "alone" / ("run-" + std::to_string(run) + ".csv"));
    EXPECT_GT(history.size(), 10000u);
    EXPECT_TRUE(history == ReadFile(dir_ / "by_hand.csv")) << "run " << run << ": histories differ";
  }
}

TEST_F(CampaignCommandTest, TheTurbulenceSeedAndIntensityByNameAndScaleReachTheRuns) {
  // SM2 with the Dryden field on the ballistic body, flown at 60 deg below the horizon.
  std::ifstream in(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ballistic.yaml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string base = text.str() +
                           "sm2:\n  turbulence: {seed: 1, exceedance: light, "
                           "intensity_scale: 1}\n";
  std::ofstream(dir_ / "gusty.yaml") << base;
  std::ofstream(dir_ / "turb.yaml")
      << "mission: gusty.yaml\nruns: 3\nseed: 3\nmodel: sm2\ndispersions:\n"
         "  - {path: sm2.turbulence.seed, seed: {}}\n"
         "  - {path: sm2.turbulence.exceedance, choice: {names: [light, moderate, severe]}}\n"
         "  - {path: sm2.turbulence.intensity_scale, uniform: {min: -0.5, max: 0.5}}\n"
         "  - {path: initial_state.flight_path_angle_deg, choice: {values: [-60]}}\n";
  CampaignOptions o;
  o.campaign_path = (dir_ / "turb.yaml").string();
  o.only = 2;
  ASSERT_EQ(Run(o, "turb"), 0) << err_.str();
  const std::vector<std::string> cells = Split(Lines(ReadFile(dir_ / "turb" / "run-2-row.csv"))[1]);
  // The run's seed, the index of the curve's name, the intensity scale: flown by hand, the
  // mission with these values gives the same time history.
  const char* const names[] = {"light", "moderate", "severe"};
  const int curve = std::stoi(cells[5]);
  ASSERT_TRUE(curve >= 0 && curve <= 2) << cells[5];
  const auto by_hand = [&](const std::string& name, const std::string& intensity) {
    std::string m = base.substr(0, base.find("sm2:\n")) + "sm2:\n  turbulence: {seed: " + cells[4] +
                    ", exceedance: " + names[curve] + ", intensity_scale: " + intensity + "}\n";
    const std::string angle = "flight_path_angle_deg: -90";
    EXPECT_NE(m.find(angle), std::string::npos);
    m.replace(m.find(angle), angle.size(), "flight_path_angle_deg: -60");
    std::ofstream(dir_ / (name + ".yaml")) << m;
    RunOptions r;
    r.mission_path = (dir_ / (name + ".yaml")).string();
    r.model = "sm2";
    r.csv_path = (dir_ / (name + ".csv")).string();
    r.quiet = true;
    EXPECT_EQ(RunMission(r, out_, err_), 0) << err_.str();
    return ReadFile(r.csv_path);
  };
  const std::string history = ReadFile(dir_ / "turb" / "run-2.csv");
  EXPECT_TRUE(history == by_hand("by_hand", cells[6]));
  // Without the gusts the run flies otherwise: the turbulence is in the run.
  EXPECT_FALSE(history == by_hand("calm", "0"));
}

TEST_F(CampaignCommandTest, TheArdWindCampaignFileLoadsItsProfilesAndARunLands) {
  CampaignOptions o;
  o.campaign_path = std::string(PARASIM_SOURCE_DIR) + "/config/campaigns/ard_winds.yaml";
  o.only = 2;
  ASSERT_EQ(Run(o, "ard_winds"), 0) << err_.str();
  const std::vector<std::string> rows = Lines(ReadFile(dir_ / "ard_winds" / "run-2-row.csv"));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_NE(rows[1].find(",\"ok\",0,"), std::string::npos) << rows[1];
}

}  // namespace
}  // namespace parasim::app
