// The campaign file, the sampling of runs against the distributions' closed-form moments, and
// the application of a run's values to a mission document.
#include "campaign/campaign.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "campaign/random.h"
#include "common/error.h"

namespace parasim::campaign {
namespace {

constexpr char kOrigin[] = "test.campaign.yaml";

Campaign Parse(const std::string& text) { return ParseCampaign(text, kOrigin, "/base"); }

std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "parsed without error:\n" << text;
  return "";
}

constexpr char kHead[] = "mission: m.yaml\nruns: 20000\nseed: 7\n";

// Mean and variance of column j over n runs.
std::pair<double, double> Moments(const Campaign& c, std::size_t j, int n) {
  double sum = 0, squares = 0;
  for (int i = 0; i < n; ++i) {
    const double x = SampleRun(c, static_cast<std::uint64_t>(i))[j];
    sum += x;
    squares += x * x;
  }
  const double mean = sum / n;
  return {mean, squares / n - mean * mean};
}

TEST(CampaignSampling, EveryRunDependsOnTheSeedAndItsIndexAlone) {
  const Campaign c = Parse(std::string(kHead) +
                           "dispersions:\n  - {path: a, normal: {sigma: 1}}\n"
                           "  - {path: b, uniform: {min: 0, max: 1}}\n");
  EXPECT_EQ(SampleRun(c, 12345), SampleRun(c, 12345));
  EXPECT_NE(SampleRun(c, 12345), SampleRun(c, 12346));
  Campaign other = c;
  other.seed = 8;
  EXPECT_NE(SampleRun(c, 3), SampleRun(other, 3));
  // Seeds of neighbouring runs are unrelated (no shared bits beyond chance).
  EXPECT_NE(RunSeed(7, 0), RunSeed(7, 1));
}

TEST(CampaignSampling, MomentsMatchTheDistributions) {
  const Campaign c = Parse(std::string(kHead) +
                           "dispersions:\n"
                           "  - {path: n, normal: {sigma: 2}}\n"
                           "  - {path: t, normal: {sigma: 1, truncate_sigma: 1}}\n"
                           "  - {path: u, uniform: {min: -1, max: 3}}\n"
                           "  - {path: tri, triangular: {min: 0, mode: 1, max: 4}}\n");
  const int n = 20000;
  // Tolerances: 5 standard errors of the estimates.
  const auto [nm, nv] = Moments(c, 0, n);
  EXPECT_NEAR(nm, 0.0, 5 * 2 / std::sqrt(n));
  EXPECT_NEAR(nv, 4.0, 5 * 4.0 * std::sqrt(2.0 / n));
  // A normal truncated at +-1 sigma: variance 1 - 2 phi(1) / (2 Phi(1) - 1) = 0.291125.
  const auto [tm, tv] = Moments(c, 1, n);
  EXPECT_NEAR(tm, 0.0, 5 * std::sqrt(0.291125 / n));
  EXPECT_NEAR(tv, 0.291125, 0.01);
  for (int i = 0; i < 2000; ++i) EXPECT_LE(std::abs(SampleRun(c, i)[1]), 1.0);
  // Uniform on [-1, 3]: mean 1, variance 16 / 12.
  const auto [um, uv] = Moments(c, 2, n);
  EXPECT_NEAR(um, 1.0, 5 * std::sqrt(16.0 / 12 / n));
  EXPECT_NEAR(uv, 16.0 / 12, 0.03);
  // Triangular (0, 1, 4): mean (a + b + c) / 3, variance (a^2 + b^2 + c^2 - ab - ac - bc) / 18.
  const auto [rm, rv] = Moments(c, 3, n);
  EXPECT_NEAR(rm, 5.0 / 3, 5 * std::sqrt(13.0 / 18 / n));
  EXPECT_NEAR(rv, 13.0 / 18, 0.02);
}

TEST(CampaignSampling, ChoicesFollowTheirWeightsAndCorrelatedPairsTheirRho) {
  const Campaign c = Parse(std::string(kHead) +
                           "dispersions:\n"
                           "  - {path: c, choice: {values: [10, 20, 30], weights: [1, 2, 1]}}\n"
                           "  - {path: x, normal: {sigma: 1}}\n"
                           "  - {path: y, normal: {sigma: 3}}\n"
                           "correlations:\n  - {between: [x, y], rho: 0.6}\n");
  const int n = 20000;
  int counts[3] = {0, 0, 0};
  double sxy = 0, sxx = 0, syy = 0;
  for (int i = 0; i < n; ++i) {
    const std::vector<double> s = SampleRun(c, static_cast<std::uint64_t>(i));
    ++counts[static_cast<int>(s[0] / 10) - 1];
    sxy += s[1] * s[2];
    sxx += s[1] * s[1];
    syy += s[2] * s[2];
  }
  EXPECT_NEAR(counts[0] / double(n), 0.25, 0.015);
  EXPECT_NEAR(counts[1] / double(n), 0.50, 0.015);
  EXPECT_NEAR(counts[2] / double(n), 0.25, 0.015);
  EXPECT_NEAR(sxy / std::sqrt(sxx * syy), 0.6, 0.02);
  EXPECT_NEAR(std::sqrt(syy / n), 3.0, 0.1) << "the correlated member keeps its sigma";
}

TEST(CampaignSampling, ASeedIsAWholeNumberOfItsOwnPerRun) {
  const Campaign c = Parse(std::string(kHead) + "dispersions:\n  - {path: s, seed: {}}\n");
  std::set<double> seen;
  for (int i = 0; i < 1000; ++i) {
    const double s = SampleRun(c, static_cast<std::uint64_t>(i))[0];
    EXPECT_EQ(s, std::floor(s));
    EXPECT_GE(s, 0);
    EXPECT_LE(s, 2147483647.0);
    seen.insert(s);
  }
  EXPECT_EQ(seen.size(), 1000u) << "31-bit seeds of 1000 runs: a repeat has odds of 2e-4";
  EXPECT_NE(ErrorOf(std::string(kHead) + "dispersions:\n  - {path: s, seed: {max: 3}}\n")
                .find("expected {}"),
            std::string::npos);
}

TEST(CampaignFile, ErrorsNameTheFileLineFieldAndWhatIsAllowed) {
  const std::string d = "dispersions:\n  - {path: a, normal: {sigma: 1}}\n";
  auto expect = [](const std::string& message, const std::vector<std::string>& parts) {
    EXPECT_EQ(message.rfind(kOrigin, 0), 0u) << message;
    for (const std::string& p : parts) EXPECT_NE(message.find(p), std::string::npos) << message;
  };
  expect(ErrorOf("mission: m.yaml\nseed: 1\n" + d), {"runs", "missing"});
  expect(ErrorOf("mission: m.yaml\nruns: 2.5\nseed: 1\n" + d), {":2:", "runs", "integer"});
  expect(ErrorOf(std::string(kHead) + "dispersion:\n  - {}\n"), {"dispersion", "allowed"});
  expect(
      ErrorOf(std::string(kHead) + "dispersions:\n  - {path: a, gauss: {sigma: 1}}\n"),
      {":5:", "dispersions[0].gauss", "allowed: path, normal, uniform, triangular, choice, seed"});
  expect(ErrorOf(std::string(kHead) + "dispersions:\n  - {path: a}\n"),
         {"exactly one distribution"});
  expect(ErrorOf(std::string(kHead) + "dispersions:\n  - {path: a, uniform: {min: 2, max: 1}}\n"),
         {"min < max"});
  expect(ErrorOf(std::string(kHead) + "model: sm3\n" + d), {"model", "sm1, sm2"});
  expect(ErrorOf(std::string(kHead) + d + "correlations:\n  - {between: [a, b], rho: 0.5}\n"),
         {"'b' is not among the dispersions"});
  expect(ErrorOf(std::string(kHead) + d +
                 "  - {path: b, normal: {sigma: 1}}\n"
                 "correlations:\n  - {between: [a, b], rho: 1}\n"),
         {"rho", "(-1, 1)"});
  expect(ErrorOf(std::string(kHead) + "dispersions:\n  - {path: a, normal: {sigma: 1}}\n"
                                      "  - {path: a, normal: {sigma: 2}}\n"),
         {"dispersed twice"});
}

constexpr char kMission[] = R"(
vehicle:
  mass: {mass_kg: 100, cg_m: [0.5, 0, 0.1]}
parachutes:
  - name: drogue
    drag_area_m2: 10
    stages:
      - {fraction: 0.3}
      - {fraction: 0.7}
events:
  - name: snatch
    at: {time_s: 3.0}
)";

TEST(CampaignApply, PathsByKeyIndexAndNameAndTheLastStageTakesTheRest) {
  const Campaign c =
      Parse(std::string(kHead) +
            "dispersions:\n"
            "  - {path: vehicle.mass.mass_kg, normal: {sigma: 1}}\n"
            "  - {path: 'vehicle.mass.cg_m[2]', normal: {sigma: 1}}\n"
            "  - {path: parachutes.drogue.drag_area_m2, normal: {sigma: 0.1, relative: true}}\n"
            "  - {path: 'parachutes[0].stages[0].fraction', uniform: {min: -0.1, max: 0.1}}\n"
            "  - {path: events.snatch.at.time_s, choice: {values: [4.5]}}\n");
  const YAML::Node mission = YAML::Load(kMission);
  const std::vector<double> offsets = {2.0, -0.05, 0.1, 0.05, 4.5};
  std::vector<double> values;
  const YAML::Node doc = ApplyRun(c, mission, offsets, &values);
  EXPECT_DOUBLE_EQ(doc["vehicle"]["mass"]["mass_kg"].as<double>(), 102.0);
  EXPECT_DOUBLE_EQ(doc["vehicle"]["mass"]["cg_m"][2].as<double>(), 0.1 - 0.05);
  EXPECT_DOUBLE_EQ(doc["parachutes"][0]["drag_area_m2"].as<double>(), 11.0);  // x (1 + 0.1)
  EXPECT_DOUBLE_EQ(doc["parachutes"][0]["stages"][0]["fraction"].as<double>(), 0.35);
  EXPECT_DOUBLE_EQ(doc["parachutes"][0]["stages"][1]["fraction"].as<double>(), 0.65);
  EXPECT_DOUBLE_EQ(doc["events"][0]["at"]["time_s"].as<double>(), 4.5);
  EXPECT_EQ(values, (std::vector<double>{102.0, 0.05, 11.0, 0.35, 4.5}));
  // The base document is left alone.
  EXPECT_DOUBLE_EQ(mission["vehicle"]["mass"]["mass_kg"].as<double>(), 100.0);
  EXPECT_DOUBLE_EQ(mission["parachutes"][0]["stages"][1]["fraction"].as<double>(), 0.7);
}

TEST(CampaignApply, ABadPathSaysWhatTheMissionHas) {
  const YAML::Node mission = YAML::Load(kMission);
  auto error = [&](const std::string& path) {
    try {
      FindNumber(mission, path, kOrigin, 9);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("vehicle.mass.mas_kg")
                .find("test.campaign.yaml:9: path: 'vehicle.mass.mas_kg': the mission has no "
                      "'vehicle.mass.mas_kg'"),
            std::string::npos)
      << error("vehicle.mass.mas_kg");
  EXPECT_NE(error("parachutes.main.drag_area_m2").find("no 'parachutes.main'"), std::string::npos);
  EXPECT_NE(error("vehicle.mass.cg_m[3]").find("has no element [3] (it has 3)"), std::string::npos);
  EXPECT_NE(error("vehicle.mass").find("is not a number"), std::string::npos);
  EXPECT_NE(error("parachutes.drogue.name").find("is not a number"), std::string::npos);
  const Campaign last = Parse(
      std::string(kHead) +
      "dispersions:\n  - {path: 'parachutes.drogue.stages[1].fraction', normal: {sigma: 0.01}}\n");
  std::vector<double> values;
  EXPECT_THROW(ApplyRun(last, mission, {0.01}, &values), InputError);
}

// A mission with a two-row wind profile: 10 m/s towards north at sea level, 5 m/s towards
// north-north-east-ish (3 north, 4 east) at 1000 m.
constexpr char kWindyMission[] = R"(
environment:
  wind:
    - {altitude_m: 0, north_m_s: 10}
    - {altitude_m: 1000, north_m_s: 3, east_m_s: 4}
sm2:
  turbulence: {seed: 1, exceedance: light, intensity_scale: 1}
)";

// The (north, east) rows of a document's environment.wind.
std::vector<std::pair<double, double>> WindOf(const YAML::Node& doc) {
  std::vector<std::pair<double, double>> rows;
  for (const YAML::Node& row : doc["environment"]["wind"]) {
    rows.emplace_back(row["north_m_s"].as<double>(), row["east_m_s"].as<double>());
  }
  return rows;
}

TEST(CampaignWind, ARotationTurnsEveryRowFromNorthTowardsEast) {
  const Campaign c = Parse(std::string(kHead) +
                           "dispersions:\n  - {path: wind.rotation_deg, normal: {sigma: 20}}\n");
  const YAML::Node mission = YAML::Load(kWindyMission);
  std::vector<double> values;
  // 30 deg: (10, 0) -> (10 cos 30, 10 sin 30) = (8.660254, 5); (3, 4) -> (3 cos 30 - 4 sin 30,
  // 3 sin 30 + 4 cos 30) = (0.598076, 4.964102), still 5 m/s.
  auto rows = WindOf(ApplyRun(c, mission, {30.0}, &values));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_NEAR(rows[0].first, 8.6602540378, 1e-9);
  EXPECT_NEAR(rows[0].second, 5.0, 1e-12);
  EXPECT_NEAR(rows[1].first, 0.5980762114, 1e-9);
  EXPECT_NEAR(rows[1].second, 4.9641016151, 1e-9);
  EXPECT_EQ(values, std::vector<double>{30.0});
  // A quarter turn is exact: a wind towards north blows towards east, towards east to south.
  rows = WindOf(ApplyRun(c, mission, {90.0}, &values));
  EXPECT_EQ(rows[0], std::make_pair(0.0, 10.0));
  EXPECT_EQ(rows[1], std::make_pair(-4.0, 3.0));
  rows = WindOf(ApplyRun(c, mission, {-90.0}, &values));
  EXPECT_EQ(rows[1], std::make_pair(4.0, -3.0));
  rows = WindOf(ApplyRun(c, mission, {540.0}, &values));  // half a turn, once round
  EXPECT_EQ(rows[0], std::make_pair(-10.0, 0.0));
  EXPECT_EQ(rows[1], std::make_pair(-3.0, -4.0));
  // The altitudes are left as they were, and so is the base document.
  const YAML::Node doc = ApplyRun(c, mission, {45.0}, &values);
  EXPECT_EQ(doc["environment"]["wind"][1]["altitude_m"].as<double>(), 1000.0);
  EXPECT_EQ(mission["environment"]["wind"][0]["north_m_s"].as<double>(), 10.0);
  EXPECT_FALSE(mission["environment"]["wind"][0]["east_m_s"]);
}

TEST(CampaignWind, AScaleMultipliesEveryRowAndCommutesWithTheRotation) {
  const Campaign c = Parse(std::string(kHead) +
                           "dispersions:\n"
                           "  - {path: wind.scale, normal: {sigma: 0.2, relative: true}}\n"
                           "  - {path: wind.rotation_deg, uniform: {min: 0, max: 180}}\n");
  const YAML::Node mission = YAML::Load(kWindyMission);
  std::vector<double> values;
  // Scale 1 + 0.2 = 1.2, then a quarter turn: (12, 0) -> (0, 12); (3.6, 4.8) -> (-4.8, 3.6).
  const auto rows = WindOf(ApplyRun(c, mission, {0.2, 90.0}, &values));
  EXPECT_DOUBLE_EQ(rows[0].first, 0.0);
  EXPECT_DOUBLE_EQ(rows[0].second, 12.0);
  EXPECT_DOUBLE_EQ(rows[1].first, -4.8);
  EXPECT_DOUBLE_EQ(rows[1].second, 3.6);
  EXPECT_EQ(values, (std::vector<double>{1.2, 90.0}));
  // A draw below -100 % would reverse the wind: that run fails with the reason.
  try {
    ApplyRun(c, mission, {-1.5, 0.0}, &values);
    ADD_FAILURE() << "a negative scale was applied";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("wind.scale = -0.5"), std::string::npos) << e.what();
  }
}

class CampaignWindFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("campaign_wind_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "calm_aloft.csv") << "# a profile\naltitude_m,north_m_s,east_m_s\n"
                                              "0,2,0\n5000,0,0\n";
    std::ofstream(dir_ / "jet.csv") << "altitude_m, east_m_s\n0, 5\n3000, 20\n10000, 40\n";
    std::ofstream(dir_ / "bad.csv") << "altitude_m,east_m_s\n0,5\n0,6\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  Campaign ParseHere(const std::string& text) {
    return ParseCampaign(text, kOrigin, dir_.string());
  }
  std::string ErrorHere(const std::string& text) {
    try {
      ParseHere(text);
    } catch (const InputError& e) {
      return e.what();
    }
    return "parsed without error";
  }
  std::filesystem::path dir_;
};

TEST_F(CampaignWindFiles, AProfileIsPickedFromTheSetByItsWeightThenScaled) {
  const Campaign c =
      ParseHere(std::string(kHead) +
                "dispersions:\n"
                "  - {path: wind.scale, choice: {values: [2]}}\n"
                "  - {path: wind.profile,\n"
                "     choice: {files: [calm_aloft.csv, jet.csv], weights: [1, 3]}}\n");
  ASSERT_EQ(c.dispersions[1].profiles.size(), 2u);
  const YAML::Node mission = YAML::Load(kWindyMission);
  std::vector<double> values;
  // The file replaces the mission's rows (any number of them), and the scale (listed first)
  // applies to the rows picked; a column the file leaves out is 0.
  const YAML::Node doc = ApplyRun(c, mission, {2.0, 1.0}, &values);
  const auto rows = WindOf(doc);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], std::make_pair(0.0, 10.0));
  EXPECT_EQ(rows[2], std::make_pair(0.0, 80.0));
  EXPECT_EQ(doc["environment"]["wind"][1]["altitude_m"].as<double>(), 3000.0);
  EXPECT_EQ(values, (std::vector<double>{2.0, 1.0}));  // the scale, the index of the file
  EXPECT_EQ(WindOf(ApplyRun(c, mission, {2.0, 0.0}, &values))[0], std::make_pair(4.0, 0.0));
  // A mission with no environment at all takes the profile too.
  EXPECT_EQ(WindOf(ApplyRun(c, YAML::Load("vehicle: {}"), {2.0, 0.0}, &values)).size(), 2u);
  // Weights 1 : 3 over 8000 runs.
  int jets = 0;
  for (int i = 0; i < 8000; ++i) jets += SampleRun(c, static_cast<std::uint64_t>(i))[1] == 1.0;
  EXPECT_NEAR(jets / 8000.0, 0.75, 0.02);
}

TEST_F(CampaignWindFiles, ErrorsNameTheFileLineAndWhatIsAllowed) {
  const std::string head = std::string(kHead) + "dispersions:\n";
  auto has = [](const std::string& message, const std::string& part) {
    return message.find(part) != std::string::npos;
  };
  std::string e = ErrorHere(head + "  - {path: wind.profile, choice: {files: [bad.csv]}}\n");
  EXPECT_TRUE(has(e, "test.campaign.yaml:5: dispersions[0].choice.files[0]")) << e;
  EXPECT_TRUE(has(e, "bad.csv:3: altitude_m: must increase strictly, got 0 after 0")) << e;
  e = ErrorHere(head + "  - {path: wind.profile, choice: {files: [nowhere.csv]}}\n");
  EXPECT_TRUE(has(e, "nowhere.csv")) << e;
  e = ErrorHere(head + "  - {path: wind.profile, normal: {sigma: 1}}\n");
  EXPECT_TRUE(has(e, "choice: {files:")) << e;
  e = ErrorHere(head + "  - {path: wind.profile, choice: {values: [1, 2]}}\n");
  EXPECT_TRUE(has(e, "give files only")) << e;
  e = ErrorHere(head + "  - {path: vehicle.mass.mass_kg, choice: {files: [jet.csv]}}\n");
  EXPECT_TRUE(has(e, "only wind.profile picks files")) << e;
  e = ErrorHere(head + "  - {path: wind.speed, normal: {sigma: 1}}\n");
  EXPECT_TRUE(has(e, "wind.scale, wind.rotation_deg or wind.profile")) << e;
  e = ErrorHere(head + "  - {path: wind.rotation_deg, normal: {sigma: 0.1, relative: true}}\n");
  EXPECT_TRUE(has(e, "give degrees")) << e;
  e = ErrorHere(head + "  - {path: wind.scale, seed: {}}\n");
  EXPECT_TRUE(has(e, "is not a seed")) << e;
  // A calm mission has nothing to scale or turn, unless a profile is picked.
  const Campaign turn = ParseHere(head + "  - {path: wind.rotation_deg, normal: {sigma: 1}}\n");
  try {
    CheckAgainstMission(turn, YAML::Load(kMission));
    ADD_FAILURE() << "a calm mission's wind was turned";
  } catch (const InputError& error) {
    EXPECT_TRUE(has(error.what(),
                    "test.campaign.yaml:5: path: 'wind.rotation_deg': the mission "
                    "is calm"))
        << error.what();
  }
  EXPECT_NO_THROW(CheckAgainstMission(turn, YAML::Load(kWindyMission)));
  const Campaign picked = ParseHere(head +
                                    "  - {path: wind.rotation_deg, normal: {sigma: 1}}\n"
                                    "  - {path: wind.profile, choice: {files: [jet.csv]}}\n");
  EXPECT_NO_THROW(CheckAgainstMission(picked, YAML::Load(kMission)));
}

TEST(CampaignTurbulence, TheIntensityByNameOrByScaleNextToTheSeed) {
  const Campaign c =
      Parse(std::string(kHead) +
            "dispersions:\n"
            "  - {path: sm2.turbulence.seed, seed: {}}\n"
            "  - {path: sm2.turbulence.exceedance,\n"
            "     choice: {names: [light, moderate, severe], weights: [2, 1, 1]}}\n"
            "  - {path: sm2.turbulence.intensity_scale, uniform: {min: -0.5, max: 0.5}}\n");
  const YAML::Node mission = YAML::Load(kWindyMission);
  EXPECT_NO_THROW(CheckAgainstMission(c, mission));
  std::vector<double> values;
  const YAML::Node doc = ApplyRun(c, mission, {12345.0, 2.0, 0.25}, &values);
  EXPECT_EQ(doc["sm2"]["turbulence"]["seed"].as<int>(), 12345);
  EXPECT_EQ(doc["sm2"]["turbulence"]["exceedance"].as<std::string>(), "severe");
  EXPECT_EQ(doc["sm2"]["turbulence"]["intensity_scale"].as<double>(), 1.25);
  EXPECT_EQ(values, (std::vector<double>{12345.0, 2.0, 1.25}));  // a name's value: its index
  int light = 0;
  for (int i = 0; i < 8000; ++i) {
    const double pick = SampleRun(c, static_cast<std::uint64_t>(i))[1];
    EXPECT_TRUE(pick == 0.0 || pick == 1.0 || pick == 2.0) << pick;
    light += pick == 0.0;
  }
  EXPECT_NEAR(light / 8000.0, 0.5, 0.02);
  // Names are for text fields, values for numbers.
  const Campaign wrong = Parse(std::string(kHead) +
                               "dispersions:\n  - {path: sm2.turbulence.intensity_scale, "
                               "choice: {names: [low, high]}}\n");
  try {
    CheckAgainstMission(wrong, mission);
    ADD_FAILURE() << "names were given for a number";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pick numbers with choice: {values: [...]}"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NE(ErrorOf(std::string(kHead) +
                    "dispersions:\n  - {path: a, choice: {names: [x], values: [1]}}\n")
                .find("not both"),
            std::string::npos);
}

}  // namespace
}  // namespace parasim::campaign
