// The `parasim` executable as a user runs it: a separate process, its exit code, its output.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sim/results.h"
#include "test_utilities/run_command.h"
#include "test_utilities/text_files.h"

namespace {

const std::string kExe = PARASIM_EXE;
const std::string kSource = PARASIM_SOURCE_DIR;

using Result = parasim::testing::CommandResult;
using parasim::testing::TempPath;

Result RunParasim(const std::string& args) { return parasim::testing::RunCommand(kExe, args); }

using parasim::test::ReadFile;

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
  // 10 Hz: the second data line is at t = 0.1 s (the shortest text of each number).
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("0,", 0), 0u) << line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("0.1,", 0), 0u) << line;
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

// The ARD mission with its `sm2` maps taken out, the parachutes' and the top-level one (SM2's
// calibration); file paths made absolute.
std::string ArdWithoutSm2Maps() {
  std::istringstream in(ReadFile(kSource + "/config/missions/ard.yaml"));
  std::string text, line;
  bool in_sm2 = false, in_top_sm2 = false;
  while (std::getline(in, line)) {
    if (line.rfind("    sm2:", 0) == 0) {
      in_sm2 = true;
      continue;
    }
    if (in_sm2 && line.rfind("      ", 0) == 0) continue;
    in_sm2 = false;
    if (line.rfind("sm2:", 0) == 0) {
      in_top_sm2 = true;
      continue;
    }
    if (in_top_sm2 && line.rfind(" ", 0) == 0) continue;
    in_top_sm2 = false;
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

// A folder or file of this process alone: the machine's temporary folder is shared with other
// runs of these tests.
std::string OwnTempPath(const std::string& name) {
  return TempPath(name + "_" + std::to_string(getpid()));
}

// Removes its paths when the test ends, passed or not.
struct RemovedAtEnd {
  std::vector<std::string> paths;
  ~RemovedAtEnd() {
    std::error_code ec;
    for (const std::string& p : paths) std::filesystem::remove_all(p, ec);
  }
};

// A PNG file: the eight-byte signature, then an IHDR chunk (the PNG specification, 5.2-5.3).
bool IsPng(const std::string& path) {
  const std::string bytes = ReadFile(path);
  return bytes.size() > 10000 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 &&
         bytes.compare(12, 4, "IHDR") == 0;
}

std::vector<std::string> FilesIn(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += n + " ";
  return s;
}

// The figures of every run, whatever the model.
const char* const kFigures[] = {
    "airspeed_vs_altitude.png",  "load_factor_vs_altitude.png", "flight_path_vs_altitude.png",
    "altitude_vs_time.png",      "riser_force_vs_time.png",     "canopy_force_vs_time.png",
    "drag_area_vs_time.png",     "opening_drogue.png",          "opening_main.png",
    "forces_drogue_vs_time.png", "forces_main_vs_time.png",     "ground_track.png",
    "alpha_beta_vs_time.png"};

TEST(ParasimCliTest, PlotWritesTheFiguresAndNothingElse) {
  const std::string dir = OwnTempPath("plots");
  const std::string tmp = OwnTempPath("plots_tmpdir");  // where the run's temporary files go
  const RemovedAtEnd cleanup{{dir, tmp}};
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(tmp);
  std::filesystem::create_directories(tmp);
  const Result r = parasim::testing::RunCommand(
      "TMPDIR=" + tmp + " " + kExe,
      "run " + kSource + "/config/missions/ard.yaml --rate 10 -q --plot " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "") << "-q: the plotting prints nothing either";
  for (const std::string& name : FilesIn(tmp)) {
    EXPECT_NE(name.rfind("parasim-plot-", 0), 0u) << "temporary folder left behind: " << name;
  }
  const std::vector<std::string> files = FilesIn(dir);
  for (const char* figure : kFigures) {
    EXPECT_TRUE(IsPng(dir + "/" + figure)) << figure << " in " << Join(files);
  }
  EXPECT_EQ(files.size(), std::size(kFigures)) << "only the figures, no run.csv: " << Join(files);
  EXPECT_FALSE(std::filesystem::exists(dir + "/canopy_drogue_vs_time.png")) << "SM2 only";
}

TEST(ParasimCliTest, PlotWithoutQuietListsTheFiguresAndKeepsOutOnlyIfAsked) {
  const std::string dir = OwnTempPath("plots_listed");
  const std::string csv = OwnTempPath("plots_listed.csv");
  const RemovedAtEnd cleanup{{dir, csv}};
  std::filesystem::remove_all(dir);
  std::filesystem::remove(csv);
  const Result r = RunParasim("run " + kSource + "/config/missions/ard.yaml --rate 10 --out " +
                              csv + " --plot " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(dir + "/opening_main.png"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Figures: " + dir), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Time history: " + csv), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(csv));
  EXPECT_FALSE(std::filesystem::exists(dir + "/run.csv"));
  EXPECT_EQ(FilesIn(dir).size(), std::size(kFigures)) << Join(FilesIn(dir));
}

TEST(ParasimCliTest, PlotOfAnSm2RunAddsTheCanopyAttitude) {
  const std::string dir = OwnTempPath("plots_sm2");
  const RemovedAtEnd cleanup{{dir}};
  std::filesystem::remove_all(dir);
  const Result r = RunParasim("run " + kSource +
                              "/config/missions/ard.yaml --model sm2 --until-altitude 6000 "
                              "--rate 10 -q --plot " +
                              dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");
  for (const char* figure : {"canopy_drogue_vs_time.png", "canopy_main_vs_time.png",
                             "opening_main.png", "alpha_beta_vs_time.png"}) {
    EXPECT_TRUE(IsPng(dir + "/" + figure)) << figure << " in " << Join(FilesIn(dir));
  }
  EXPECT_EQ(FilesIn(dir).size(), std::size(kFigures) + 2) << Join(FilesIn(dir));
}

TEST(ParasimCliTest, QuietPlotFailureStillSaysWhy) {
  const std::string dir = OwnTempPath("plots_failing");
  std::filesystem::remove_all(dir);
  const std::string script = OwnTempPath("failing_plot.py");
  const RemovedAtEnd cleanup{{dir, script}};
  {
    std::ofstream out(script);
    out << "import sys\nprint('the failing script speaks', file=sys.stderr)\nsys.exit(2)\n";
  }
  const Result r = parasim::testing::RunCommand(
      "PARASIM_PLOT_SCRIPT=" + script + " " + kExe,
      "run " + kSource + "/config/missions/ballistic.yaml --rate 1 -q --plot " + dir);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("the failing script speaks"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("error: plotting failed"), std::string::npos) << r.output;
}

// ---- Issue 12: bad input and runs that never end. Every run is bounded in time by timeout(1)
// (exit 124 if it hangs), and every test asserts the exit code and the message. -------------

/// `parasim args` killed after `seconds` (exit 124 then): a hang fails the test, not the suite.
Result RunParasimWithin(int seconds, const std::string& args) {
  return parasim::testing::RunCommand("timeout -k 5 " + std::to_string(seconds) + " " + kExe, args);
}

void ExpectIn(const Result& r, std::initializer_list<std::string> fragments) {
  for (const std::string& fragment : fragments) {
    EXPECT_NE(r.output.find(fragment), std::string::npos) << "`" << fragment << "` not in\n"
                                                          << r.output;
  }
}

/// The ballistic check mission with `from` replaced by `to`, written as `name` in `dir`.
std::string BallisticWith(const std::string& from, const std::string& to, const std::string& name,
                          const std::string& dir = "") {
  std::string text = ReadFile(kSource + "/config/missions/ballistic.yaml");
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  const std::string folder = dir.empty() ? TempPath("issue12") : dir;
  std::filesystem::create_directories(folder);
  const std::string path = folder + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string Ballistic() { return kSource + "/config/missions/ballistic.yaml"; }

TEST(ParasimCliBadInput, EndlessOrSpecialFileAsMissionIsRefusedAtOnce) {
  const Result zero = RunParasimWithin(10, "run /dev/zero -q");
  EXPECT_EQ(zero.exit_code, 2) << zero.output;
  ExpectIn(zero, {"/dev/zero: is a character device", "must be a regular file"});
  const std::string fifo = TempPath("issue12_fifo.yaml");
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const Result pipe = RunParasimWithin(10, "run " + fifo + " -q");
  EXPECT_EQ(pipe.exit_code, 2) << pipe.output;
  ExpectIn(pipe, {fifo + ": is a FIFO (named pipe)", "must be a regular file"});
  std::filesystem::remove(fifo);
  const Result stdin_pipe = RunParasimWithin(10, "run /dev/stdin -q < /dev/zero");
  EXPECT_EQ(stdin_pipe.exit_code, 2) << stdin_pipe.output;
  ExpectIn(stdin_pipe, {"/dev/stdin: is a character device", "must be a regular file"});
}

// `parasim calibrate` reads its calibration file as `run` reads a mission: a folder, a FIFO or a
// device is refused at once (exit 2) with the file's name, never read.
TEST(ParasimCliBadInput, SpecialFileAsCalibrationFileIsRefusedAtOnce) {
  const std::string dir = TempPath("issue15_calibration");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/folder.yaml");
  const Result folder = RunParasimWithin(10, "calibrate " + dir + "/folder.yaml");
  EXPECT_EQ(folder.exit_code, 2) << folder.output;
  ExpectIn(folder, {"is actually a directory: " + dir + "/folder.yaml"});
  const std::string fifo = dir + "/fifo.yaml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const Result pipe = RunParasimWithin(10, "calibrate " + fifo);
  EXPECT_EQ(pipe.exit_code, 2) << pipe.output;
  ExpectIn(pipe,
           {fifo + ": is a FIFO (named pipe)", "the calibration file must be a regular file"});
  const Result zero = RunParasimWithin(10, "calibrate /dev/zero");
  EXPECT_EQ(zero.exit_code, 2) << zero.output;
  ExpectIn(zero, {"/dev/zero: is a character device", "must be a regular file"});
  std::filesystem::remove_all(dir);
}

TEST(ParasimCliBadInput, OversizedMissionNamesTheLimit) {
  const std::string path = TempPath("issue12_huge.yaml");
  std::ofstream(path) << ReadFile(Ballistic());
  std::filesystem::resize_file(path, (16u << 20) + 1);  // sparse
  const Result r = RunParasimWithin(10, "run " + path + " -q");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  ExpectIn(r, {path + ": the mission file is 16777217 bytes; at most 16 MiB is read"});
}

TEST(ParasimCliBadInput, TabOrNulInYamlNamesTheLine) {
  const Result tab = RunParasimWithin(
      10, "run " + BallisticWith("    mass_kg: 100", "\tmass_kg: 100", "tab.yaml"));
  EXPECT_EQ(tab.exit_code, 2) << tab.output;
  ExpectIn(tab, {"tab.yaml:12: a tab character in the indentation (column 1)",
                 "YAML indents with spaces only"});
  const Result nul = RunParasimWithin(
      10,
      "run " + BallisticWith("name: ballistic", std::string("name: ball\0istic", 16), "nul.yaml"));
  EXPECT_EQ(nul.exit_code, 2) << nul.output;
  ExpectIn(nul, {"nul.yaml:5: a NUL byte at column 11", "a mission file is YAML text"});
}

TEST(ParasimCliBadInput, TableThatIsAFolderOrASpecialFile) {
  const std::string dir = TempPath("issue12_tables");
  std::filesystem::create_directories(dir + "/folder.csv");
  const Result folder = RunParasimWithin(
      10, "run " + BallisticWith("coefficients: {CX: 0.5}", "table: folder.csv", "m.yaml", dir));
  EXPECT_EQ(folder.exit_code, 2) << folder.output;
  ExpectIn(folder, {"m.yaml:21: vehicle.aerodynamics.table: `folder.csv` (", "is a folder",
                    "a table must be a regular CSV file"});
  const Result device = RunParasimWithin(
      10, "run " + BallisticWith("coefficients: {CX: 0.5}", "table: /dev/zero", "d.yaml", dir));
  EXPECT_EQ(device.exit_code, 2) << device.output;
  ExpectIn(device, {"d.yaml:21: vehicle.aerodynamics.table: `/dev/zero` is a character device"});
}

TEST(ParasimCliBadInput, TableOutsideTheMissionFolderIsNamedNotEchoed) {
  const std::string root = TempPath("issue12_outside");
  std::filesystem::create_directories(root + "/shared");
  std::ofstream(root + "/shared/notes.csv") << std::string(500, 'z') << "\n1,2\n";
  const std::string mission =
      BallisticWith("coefficients: {CX: 0.5}", "table: ../shared/notes.csv", "m.yaml", root + "/m");
  const Result r = RunParasimWithin(10, "run " + mission + " -q");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  ExpectIn(r, {"notes.csv:1: " + std::string(40, 'z') + "...: unknown column",
               "allowed: alpha_deg, CX, CZ, CM",
               "the table is vehicle.aerodynamics.table at " + mission + ":21",
               "`../shared/notes.csv`, outside the mission's folder"});
  EXPECT_EQ(r.output.find(std::string(41, 'z')), std::string::npos) << r.output;
}

TEST(ParasimCliBadInput, OneRowTableIsRefused) {
  const std::string dir = TempPath("issue12_one_row");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/one.csv") << "alpha_deg,CX,CZ,CM\n180,0.5,0,0\n";
  const Result r = RunParasimWithin(
      10, "run " + BallisticWith("coefficients: {CX: 0.5}", "table: one.csv", "m.yaml", dir));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  ExpectIn(r, {"one.csv:2: only one data row; a table needs at least two rows",
               "the table is vehicle.aerodynamics.table at"});
}

TEST(ParasimCliBadInput, TableNotCoveringTheFlightIsAWarning) {
  // The ballistic body falls at alpha = 180 deg; a table of 170-175 deg leaves every sample
  // outside, with the same coefficients held: the run is meaningful, and says so.
  const std::string dir = TempPath("issue12_coverage");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/narrow.csv") << "alpha_deg,CX,CZ,CM\n170,0.5,0,0\n175,0.5,0,0\n";
  const Result r = RunParasimWithin(
      60, "run " + BallisticWith("coefficients: {CX: 0.5}", "table: narrow.csv", "m.yaml", dir) +
              " -q --until-altitude 2900 --rate 10");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  ExpectIn(r, {"warning: the payload's aerodynamic table", "narrow.csv covers alpha 170..175 deg",
               "angle was 180 deg at t = 0 s", "observed samples outside its range"});
}

/// The ballistic mission with each (from, to) replaced once, written as dir/name.
std::string BallisticWithAll(const std::vector<std::pair<std::string, std::string>>& edits,
                             const std::string& name, const std::string& dir) {
  std::string text = ReadFile(kSource + "/config/missions/ballistic.yaml");
  for (const auto& [from, to] : edits) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(ParasimCliBadInput, TableWhoseHeldEndRowsChatterEndsWithAnErrorAndTheRangeWarning) {
  // "Some tables hang the run" (issue 12): a 90-270 deg table with an unstable moment tips the
  // body apex first, where the held end rows meet with a jump at alpha = 0 = 360 deg and push
  // towards it from both sides. The run chatters there until the step limit ends it (exit 1),
  // and says that the table was left, and where.
  const std::string dir = TempPath("issue12_seam");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/unstable.csv") << "alpha_deg,CX,CZ,CM\n90,0.5,0,-0.5\n270,0.5,0,0.5\n";
  const std::string mission = BallisticWithAll({{"coefficients: {CX: 0.5}", "table: unstable.csv"},
                                                {"attitude_deg: {roll: 0, pitch: 90, yaw: 0}",
                                                 "attitude_deg: {roll: 0, pitch: 80, yaw: 5}"}},
                                               "m.yaml", dir);
  const Result r = RunParasimWithin(120, "run " + mission + " -q");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  ExpectIn(r, {"warning: the payload's aerodynamic table", "unstable.csv covers alpha 90..270 deg",
               "jump at alpha = 0 = 360 deg", "error: simulation failed: the step size collapsed"});
}

TEST(ParasimCliBadInput, TwoDimensionalTableRunsUnderSm1AndIsRefusedBySm2) {
  const std::string dir = TempPath("issue12_table_2d");
  std::filesystem::create_directories(dir);
  // CX = 0.5 over the whole grid: the ballistic body's drag, whatever the attitude.
  std::ofstream(dir + "/grid.csv") << "alpha_deg,beta_deg,CX,CY,CZ,Cl,Cm,Cn\n"
                                      "0,-90,0.5,0,0,0,0,0\n0,90,0.5,0,0,0,0,0\n"
                                      "360,-90,0.5,0,0,0,0,0\n360,90,0.5,0,0,0,0,0\n";
  const std::string mission =
      BallisticWith("coefficients: {CX: 0.5}", "table_2d: grid.csv", "m.yaml", dir);
  const Result sm1 = RunParasimWithin(60, "run " + mission + " -q --until-altitude 2900");
  EXPECT_EQ(sm1.exit_code, 0) << sm1.output;
  EXPECT_EQ(sm1.output.find("warning"), std::string::npos) << sm1.output;
  const Result sm2 = RunParasimWithin(60, "run " + mission + " --model sm2 -q");
  EXPECT_EQ(sm2.exit_code, 2) << sm2.output;
  ExpectIn(sm2, {"vehicle.aerodynamics.table_2d", "a 2-D (alpha, beta) table is SM1 only"});
}

TEST(ParasimCliBadInput, ToleranceOutsideItsRange) {
  const Result one = RunParasimWithin(
      10, "run " + BallisticWith("relative_tolerance: 1.0e-7", "relative_tolerance: 1", "r.yaml"));
  EXPECT_EQ(one.exit_code, 2) << one.output;
  ExpectIn(one, {"r.yaml:31: integrator.relative_tolerance: must be in [1e-14, 0.1], got 1"});
  const Result tiny = RunParasimWithin(
      10,
      "run " + BallisticWith("absolute_tolerance: 1.0e-7", "absolute_tolerance: 1e-17", "a.yaml"));
  EXPECT_EQ(tiny.exit_code, 2) << tiny.output;
  ExpectIn(tiny, {"a.yaml:32: integrator.absolute_tolerance: must be in [1e-14, 0.1], got 1e-17"});
}

TEST(ParasimCliBadInput, InertiaBreakingTheTriangleInequality) {
  const Result r = RunParasimWithin(
      10,
      "run " + BallisticWith("{Ixx: 10, Iyy: 10, Izz: 10}", "{Ixx: 1, Iyy: 1, Izz: 10}", "i.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  ExpectIn(r, {"i.yaml:14: vehicle.mass.inertia_kg_m2: the principal moments of inertia 1, 1 and "
               "10 kg m^2 break the triangle inequality"});
}

TEST(ParasimCliBadInput, AltitudeOutsideTheAtmosphere) {
  const Result r = RunParasimWithin(
      10, "run " + BallisticWith("altitude_m: 3000", "altitude_m: 90000", "h.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  ExpectIn(r, {"h.yaml:23: initial_state.altitude_m: must be inside the us1976 atmosphere's range "
               "[-5000, 86000] m, got 90000"});
}

TEST(ParasimCliBadInput, NonFiniteOptionsAreExitTwo) {
  for (const char* option : {"--rate nan", "--rate inf", "--rate -inf"}) {
    const Result r = RunParasimWithin(10, "run " + Ballistic() + " -q " + option);
    EXPECT_EQ(r.exit_code, 2) << option << "\n" << r.output;
    EXPECT_NE(r.output.find("--rate"), std::string::npos) << r.output;
  }
  // The flag's own check (common/cli_checks.h), in words: CLI11's PositiveNumber let NaN through
  // and printed infinity's refusal with the largest double in full.
  for (const char* value : {"nan", "inf", "0"}) {
    const Result r = RunParasimWithin(10, "run " + Ballistic() + " -q --rate " + value);
    ExpectIn(
        r, {"--rate: `" + std::string(value) + "` is not allowed: a finite number greater than 0"});
  }
  for (const char* value : {"inf", "nan", "-inf"}) {
    const Result r = RunParasimWithin(10, "run " + Ballistic() + " -q --until-altitude " + value);
    EXPECT_EQ(r.exit_code, 2) << value << "\n" << r.output;
    ExpectIn(r, {"--until-altitude " + std::string(value) + ": must be a finite altitude in m"});
  }
}

TEST(ParasimCliBadInput, AnUntilAltitudeAtOrAboveTheStartIsRefused) {
  // The ballistic check mission starts at 3 km; the run would have gone on to the ground.
  for (const char* value : {"3000", "1e6"}) {
    const Result r = RunParasimWithin(10, "run " + Ballistic() + " -q --until-altitude " + value);
    EXPECT_EQ(r.exit_code, 2) << value << "\n" << r.output;
    ExpectIn(r, {"--until-altitude", "must be below the mission's initial altitude",
                 "initial.altitude_m = 3000 m"});
  }
  EXPECT_EQ(RunParasimWithin(10, "run " + Ballistic() + " -q --until-altitude 2999").exit_code, 0);
}

TEST(ParasimCliBadInput, OutputSamplesAndStepsAreBounded) {
  const Result rate = RunParasimWithin(10, "run " + Ballistic() + " -q --rate 1e300");
  EXPECT_EQ(rate.exit_code, 2) << rate.output;
  ExpectIn(rate,
           {"--rate 1e+300:", "output samples over the mission's integrator.max_time_s (600 s)",
            "at most 1e+08 are allowed, so at most 166667 Hz"});
  const Result interval = RunParasimWithin(
      10, "run " + BallisticWith("output_interval_s: 0.01", "output_interval_s: 1e-300", "o.yaml"));
  EXPECT_EQ(interval.exit_code, 2) << interval.output;
  ExpectIn(interval, {"o.yaml:33: integrator.output_interval_s: max_time_s / output_interval_s",
                      "at most 100000000 are allowed"});
  const Result step = RunParasimWithin(
      10,
      "run " + BallisticWith("max_time_s: 600", "max_time_s: 600\n  max_step_s: 1e-300", "s.yaml"));
  EXPECT_EQ(step.exit_code, 2) << step.output;
  ExpectIn(step, {"s.yaml:35: integrator.max_step_s: must be 0 (no limit) or at least max_time_s / "
                  "100000000 = 6e-06 s"});
}

TEST(ParasimCliBadInput, WriteErrorOnOutIsExitOne) {
  const Result r = RunParasimWithin(30, "run " + Ballistic() + " -q --out /dev/full");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  ExpectIn(r, {"error: --out /dev/full: write failed at t = ", "No space left on device",
               "the time history is incomplete"});
}

// A file size limit fails the writes with EFBIG: reported like a full disk, not a kill.
TEST(ParasimCliBadInput, AFileSizeLimitOnOutIsExitOneNamingTheFile) {
  const std::string csv = TempPath("size_limited.csv");
  // 8 blocks of the shell's ulimit (512 or 1024 bytes): far less than the time history.
  const Result r = parasim::testing::RunCommand("ulimit -f 8; timeout -k 5 30 " + kExe,
                                                "run " + Ballistic() + " -q --out " + csv);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  ExpectIn(r, {"error: --out " + csv + ": write failed at t = ", std::strerror(EFBIG),
               "the time history is incomplete"});
}

TEST(ParasimCliBadInput, PlotNamingAFileIsExitTwo) {
  const std::string file = TempPath("issue12_plot_file.txt");
  std::ofstream(file) << "not a folder\n";
  const Result r = RunParasimWithin(10, "run " + Ballistic() + " -q --plot " + file);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  ExpectIn(r, {"error: --plot " + file + ": exists and is not a folder"});
  EXPECT_EQ(ReadFile(file), "not a folder\n");  // left alone
}

TEST(ParasimCliBadInput, CollapsedStepSizeEndsTheRunWithExitOne) {
  // A restoring pitching moment on a body of 1e-12 kg m^2: a pitch oscillation of about 1e7
  // rad/s that BDF must resolve; the step falls to ~1e-11 s. The run ends within seconds.
  const std::string dir = TempPath("issue12_stall");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/restoring.csv")
      << "alpha_deg,CX,CZ,CM\n90,0.5,0,0.5\n180,0.5,0,0\n270,0.5,0,-0.5\n";
  std::string text = ReadFile(Ballistic());
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"coefficients: {CX: 0.5}", "table: restoring.csv"},
           {"{Ixx: 10, Iyy: 10, Izz: 10}", "{Ixx: 1e-12, Iyy: 1e-12, Izz: 1e-12}"},
           {"pitch: 90", "pitch: 80"}}) {
    text.replace(text.find(from), from.size(), to);
  }
  std::ofstream(dir + "/stall.yaml") << text;
  const auto start = std::chrono::steady_clock::now();
  const Result r = RunParasimWithin(60, "run " + dir + "/stall.yaml -q");
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  ExpectIn(r, {"error: simulation failed: the step size collapsed: 200000 steps took the "
               "solution only from t = 0 s to ",
               "(last sample t = 0 s, h = 3000 m)"});
  EXPECT_LT(wall_s, 30.0);
}

}  // namespace
