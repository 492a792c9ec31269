// The `parasim` executable as a user runs it: a separate process, its exit code, its output.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sim/results.h"
#include "test_utilities/run_command.h"

namespace {

const std::string kExe = PARASIM_EXE;
const std::string kSource = PARASIM_SOURCE_DIR;

using Result = parasim::testing::CommandResult;
using parasim::testing::TempPath;

Result RunParasim(const std::string& args) { return parasim::testing::RunCommand(kExe, args); }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ParasimCliTest, HelpListsTheCommands) {
  const Result r = RunParasim("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("run"), std::string::npos);
  EXPECT_NE(r.output.find("calibrate"), std::string::npos);
  const Result run_help = RunParasim("run --help");
  EXPECT_EQ(run_help.exit_code, 0);
  for (const char* option : {"--model", "--out", "--rate", "--until-altitude", "--plot"}) {
    EXPECT_NE(run_help.output.find(option), std::string::npos) << option;
  }
  for (const char* model : {"sm1", "sm2"}) {
    EXPECT_NE(run_help.output.find(model), std::string::npos) << model << "\n" << run_help.output;
  }
}

TEST(ParasimCliTest, BallisticRunWritesTheTimeHistoryAndTheTables) {
  const std::string csv = TempPath("ballistic.csv");
  const Result r =
      RunParasim("run " + kSource + "/config/missions/ballistic.yaml --out " + csv + " --rate 10");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Events"), std::string::npos);
  EXPECT_NE(r.output.find("ground"), std::string::npos);
  EXPECT_NE(r.output.find("Peaks"), std::string::npos);
  const std::string text = ReadFile(csv);
  const std::string header = text.substr(0, text.find('\n'));
  for (const char* column : {"time_s", "altitude_m", "airspeed_m_s", "load_factor_g",
                             "flight_path_deg", "alpha_deg", "beta_deg", "north_m", "east_m"}) {
    EXPECT_NE(header.find(column), std::string::npos) << column;
  }
  // 10 Hz: the second data line is at t = 0.1 s.
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("0.000000,", 0), 0u) << line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("0.100000,", 0), 0u) << line;
}

// The solver line reports the time spent writing the time history apart, and the simulation's
// own speed without it; a run without --out writes nothing and says nothing of it.
TEST(ParasimCliTest, SolverLineReportsTheWritingApart) {
  const std::string csv = TempPath("ballistic_timing.csv");
  const Result r = RunParasim("run " + kSource + "/config/missions/ballistic.yaml --out " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const size_t at = r.output.find("Solver:");
  ASSERT_NE(at, std::string::npos) << r.output;
  const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
  const size_t wall_at = line.find("restarts; ");
  ASSERT_NE(wall_at, std::string::npos) << line;
  double wall_s = 0, total_rate = 0, writing_s = 0, alone_rate = 0;
  ASSERT_EQ(std::sscanf(line.c_str() + wall_at,
                        "restarts; %lf s wall, %lf simulated s per wall s (%lf s of it writing "
                        "the time history; the simulation alone %lf)",
                        &wall_s, &total_rate, &writing_s, &alone_rate),
            4)
      << line;
  EXPECT_GT(writing_s, 0.0) << line;
  EXPECT_LE(writing_s, wall_s) << line;
  EXPECT_GE(alone_rate, total_rate) << line;

  const Result quiet_disk = RunParasim("run " + kSource + "/config/missions/ballistic.yaml");
  ASSERT_EQ(quiet_disk.exit_code, 0) << quiet_disk.output;
  EXPECT_EQ(quiet_disk.output.find("writing the time history"), std::string::npos)
      << quiet_disk.output;
}

TEST(ParasimCliTest, TwoIdenticalRunsGiveBitIdenticalOutput) {
  const std::string a = TempPath("ard_a.csv"), b = TempPath("ard_b.csv");
  const std::string mission = kSource + "/config/missions/ard.yaml --until-altitude 5000 -q";
  ASSERT_EQ(RunParasim("run " + mission + " --out " + a).exit_code, 0);
  ASSERT_EQ(RunParasim("run " + mission + " --out " + b).exit_code, 0);
  const std::string text_a = ReadFile(a);
  EXPECT_GT(text_a.size(), 100000u);
  EXPECT_TRUE(text_a == ReadFile(b)) << "the two time histories differ";
}

TEST(ParasimCliTest, BadMissionIsExitCodeTwoWithFileLineAndField) {
  const std::string path = TempPath("bad.yaml");
  std::string text = ReadFile(kSource + "/config/missions/ballistic.yaml");
  text.replace(text.find("mass_kg: 100"), 12, "mass_kg: -100");
  std::ofstream(path) << text;
  const Result r = RunParasim("run " + path);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.yaml:12"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("vehicle.mass.mass_kg"), std::string::npos) << r.output;
}

TEST(ParasimCliTest, BadOptionsAreExitCodeTwo) {
  EXPECT_EQ(RunParasim("run /no/such/mission.yaml").exit_code, 2);
  EXPECT_EQ(RunParasim("run " + kSource + "/config/missions/ballistic.yaml --model sm9").exit_code,
            2);
  EXPECT_EQ(RunParasim("run " + kSource + "/config/missions/ballistic.yaml --rate -5").exit_code,
            2);
  EXPECT_EQ(RunParasim("fly").exit_code, 2);
}

TEST(ParasimCliTest, Sm2RunWritesTheCanopyColumns) {
  const std::string csv = TempPath("ard_sm2.csv");
  const Result r =
      RunParasim("run " + kSource +
                 "/config/missions/ard.yaml --model sm2 --until-altitude 12000 --out " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("model SM2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stop altitude reached"), std::string::npos) << r.output;
  const std::string text = ReadFile(csv);
  std::istringstream lines(text);
  std::string header, line, last;
  std::getline(lines, header);
  for (const char* parachute : {"drogue", "main"}) {
    for (const char* column : {".canopy_alpha_deg", ".canopy_roll_deg", ".canopy_pitch_deg",
                               ".canopy_yaw_deg", ".bridle_force_N", ".riser_force_N"}) {
      EXPECT_NE(header.find(std::string(parachute) + column), std::string::npos)
          << parachute << column << " not in\n"
          << header;
    }
  }
  int rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    last = line;
  }
  EXPECT_GT(rows, 100);
  // Every row has a value for every column.
  const auto fields = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
  EXPECT_EQ(fields(last), fields(header)) << last;
}

TEST(ParasimCliTest, UnknownModelIsRefusedWithTheAllowedValues) {
  const Result r = RunParasim("run " + kSource + "/config/missions/ballistic.yaml --model sm3");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  for (const char* text : {"sm3", "sm1", "sm2"}) {
    EXPECT_NE(r.output.find(text), std::string::npos) << text << " not in\n" << r.output;
  }
}

// The ARD mission with its `sm2` maps taken out (file paths made absolute).
std::string ArdWithoutSm2Maps() {
  std::istringstream in(ReadFile(kSource + "/config/missions/ard.yaml"));
  std::string text, line;
  bool in_sm2 = false;
  while (std::getline(in, line)) {
    if (line.rfind("    sm2:", 0) == 0) {
      in_sm2 = true;
      continue;
    }
    if (in_sm2 && line.rfind("      ", 0) == 0) continue;
    in_sm2 = false;
    for (std::size_t at = line.find("../aero/"); at != std::string::npos;
         at = line.find("../aero/")) {
      line.replace(at, 8, kSource + "/config/aero/");
    }
    text += line + "\n";
  }
  EXPECT_EQ(text.find("sm2:"), std::string::npos);
  EXPECT_EQ(text.find("aero_table"), std::string::npos);
  const std::string path = TempPath("ard_no_sm2.yaml");
  std::ofstream(path) << text;
  return path;
}

TEST(ParasimCliTest, Sm2WithoutSm2MapsIsBadInputNamingTheField) {
  const std::string mission = ArdWithoutSm2Maps();
  const Result r = RunParasim("run " + mission + " --model sm2 -q");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("ard_no_sm2.yaml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("parachutes[0] (drogue): sm2.aero_table"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("required by the SM2 model"), std::string::npos) << r.output;
  // The file name once, not twice.
  EXPECT_EQ(r.output.find("ard_no_sm2.yaml", r.output.find("ard_no_sm2.yaml") + 1),
            std::string::npos)
      << r.output;
  // SM1 ignores the sm2 maps: the same file runs.
  const Result sm1 = RunParasim("run " + mission + " --model sm1 --until-altitude 13000 -q");
  EXPECT_EQ(sm1.exit_code, 0) << sm1.output;
}

TEST(ParasimCliTest, RoundEarthRunWritesGeodeticColumnsAndSm2RefusesIt) {
  const std::string mission = kSource + "/config/validation/nesc_06_sphere_with_drag.yaml";
  const std::string csv = TempPath("nesc_06.csv");
  const Result r = RunParasim("run " + mission + " -q --out " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const parasim::sim::TimeHistory history = parasim::sim::ReadTimeHistoryCsv(csv);
  ASSERT_GT(history.samples.size(), 100u);
  const parasim::sim::Sample& end = history.samples.back();
  EXPECT_TRUE(end.has_geodetic);
  // Dropped over the equator and the prime meridian: the Coriolis drift is eastward, so the
  // longitude grows from 0 and the latitude stays 0 (J2 pulls in the meridian plane only).
  EXPECT_GT(end.longitude_deg, 0.0);
  EXPECT_NEAR(end.latitude_deg, 0.0, 1e-9);
  EXPECT_NEAR(end.east_m, end.longitude_deg * M_PI / 180 * (6378137.0 + end.altitude_m), 1e-6);
  const Result sm2 = RunParasim("run " + mission + " --model sm2 -q");
  EXPECT_EQ(sm2.exit_code, 2) << sm2.output;
  EXPECT_NE(sm2.output.find("environment.earth.model: SM2 runs over a flat Earth only"),
            std::string::npos)
      << sm2.output;
}

TEST(ParasimCliTest, UntilAltitudeStopsThere) {
  const Result r =
      RunParasim("run " + kSource + "/config/missions/ballistic.yaml --until-altitude 2000");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("stop altitude reached"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("h = 2000.0 m"), std::string::npos) << r.output;
}

TEST(ParasimCliTest, PlotWritesTheFigures) {
  const std::string dir = TempPath("plots");
  std::filesystem::remove_all(dir);
  const Result r =
      RunParasim("run " + kSource + "/config/missions/ard.yaml --rate 10 -q --plot " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int png = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".png" && entry.file_size() > 10000) ++png;
  }
  EXPECT_GE(png, 6) << "airspeed, load factor, flight path, loads, ground track, angles";
  EXPECT_FALSE(std::filesystem::exists(dir + "/canopy_drogue_vs_time.png")) << "SM2 only";
}

TEST(ParasimCliTest, PlotOfAnSm2RunAddsTheCanopyAttitude) {
  const std::string dir = TempPath("plots_sm2");
  std::filesystem::remove_all(dir);
  const Result r = RunParasim("run " + kSource +
                              "/config/missions/ard.yaml --model sm2 --until-altitude 6000 "
                              "--rate 10 -q --plot " +
                              dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* figure :
       {"canopy_drogue_vs_time.png", "canopy_main_vs_time.png", "alpha_beta_vs_time.png"}) {
    const std::string path = dir + "/" + figure;
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_GT(std::filesystem::file_size(path), 10000u) << path;
  }
}

}  // namespace
