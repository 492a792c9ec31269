#include "app/calibrate_command.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <utility>

#include "common/error.h"
#include "mission/mission_loader.h"

namespace parasim::app {
namespace {

const std::string kSpecPath =
    std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.calibration.yaml";

TEST(CalibrateTest, TheReferenceMissionHoldsTheCalibratedValues) {
  const CalibrationSpec spec = LoadCalibrationSpec(kSpecPath);
  ASSERT_EQ(spec.targets.size(), 5u);
  const mission::Mission mission = mission::LoadMission(spec.mission_path);
  StatusOr<CalibrationResult> result = Calibrate(spec, mission);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->converged);
  for (size_t i = 0; i < spec.targets.size(); ++i) {
    EXPECT_NEAR(result->values[i], result->initial_values[i], 1e-3 * result->initial_values[i])
        << spec.targets[i].parameter << ": the mission file is not calibrated";
    EXPECT_NEAR(result->altitudes_m[i], spec.targets[i].altitude_m, spec.tolerance_m);
  }
}

// SM2's calibration (model: sm2) against the values SM2 runs with: the mission's sm2.calibration.
TEST(CalibrateTest, TheReferenceMissionHoldsSm2sOwnCalibration) {
  const CalibrationSpec spec = LoadCalibrationSpec(std::string(PARASIM_SOURCE_DIR) +
                                                   "/config/missions/ard.sm2.calibration.yaml");
  ASSERT_EQ(spec.model, sim::ModelKind::kSm2);
  ASSERT_EQ(spec.targets.size(), 5u);
  const mission::Mission mission = mission::LoadMission(spec.mission_path);
  ASSERT_EQ(mission.sm2.calibration.size(), spec.targets.size());
  StatusOr<CalibrationResult> result = Calibrate(spec, mission);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->converged);
  for (size_t i = 0; i < spec.targets.size(); ++i) {
    // The starting values are SM2's: the map's, not the file's SM1 values.
    EXPECT_EQ(mission.sm2.calibration[i].first, spec.targets[i].parameter);
    EXPECT_DOUBLE_EQ(result->initial_values[i], mission.sm2.calibration[i].second);
    EXPECT_NEAR(result->values[i], result->initial_values[i], 1e-3 * result->initial_values[i])
        << spec.targets[i].parameter << ": the mission's sm2.calibration is not SM2's result";
    EXPECT_NEAR(result->altitudes_m[i], spec.targets[i].altitude_m, spec.tolerance_m);
  }
}

TEST(CalibrateTest, ModelMustBeSm1OrSm2) {
  const std::string path = ::testing::TempDir() + "/bad_model_calibration.yaml";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("mission: ard.yaml\nmodel: sm3\ntargets: []\n", f);
  std::fclose(f);
  try {
    LoadCalibrationSpec(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad_model_calibration.yaml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("allowed: sm1, sm2"), std::string::npos) << m;
  }
}

TEST(CalibrateTest, ReproducesTheValuesFromAPerturbedStart) {
  const CalibrationSpec spec = LoadCalibrationSpec(kSpecPath);
  const mission::Mission reference = mission::LoadMission(spec.mission_path);
  mission::Mission perturbed = reference;
  for (const CalibrationTarget& t : spec.targets) {
    ASSERT_TRUE(
        SetParameter(&perturbed, t.parameter, 0.97 * *GetParameter(reference, t.parameter)).ok());
  }
  StatusOr<CalibrationResult> result = Calibrate(spec, perturbed);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_TRUE(result->converged);
  for (size_t i = 0; i < spec.targets.size(); ++i) {
    const double expected = *GetParameter(reference, spec.targets[i].parameter);
    EXPECT_NEAR(result->values[i], expected, 5e-3 * expected) << spec.targets[i].parameter;
  }
}

TEST(CalibrateTest, StageFractionsKeepSummingToOne) {
  mission::Mission m =
      mission::LoadMission(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml");
  ASSERT_TRUE(SetParameter(&m, "parachutes.main.stages[0].fraction", 0.1).ok());
  double sum = 0;
  for (const auto& s : m.parachutes[1].stages) sum += s.fraction;
  EXPECT_NEAR(sum, 1.0, 1e-15);
  EXPECT_EQ(SetParameter(&m, "parachutes.main.stages[0].fraction", 0.95).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(SetParameter(&m, "parachutes.main.stages[2].fraction", 0.1).code(),
            StatusCode::kInvalidArgument);  // the last stage takes the remainder
  EXPECT_EQ(GetParameter(m, "parachutes.pilot.drag_area_m2").status().code(),
            StatusCode::kNotFound);
  const Status unknown = SetParameter(&m, "vehicle.mass_kg", 1);
  EXPECT_EQ(unknown.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.message().find("allowed: initial_state.airspeed_m_s"), std::string::npos);
}

TEST(CalibrateTest, BadCalibrationFileNamesFileLineAndField) {
  const std::string path = ::testing::TempDir() + "/bad_calibration.yaml";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("mission: ard.yaml\ntargets:\n  - {event: x, altitude_m: 1, paramter: y}\n", f);
  std::fclose(f);
  try {
    LoadCalibrationSpec(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad_calibration.yaml:3"), std::string::npos) << m;
    EXPECT_NE(m.find("targets[0].paramter"), std::string::npos) << m;
    EXPECT_NE(m.find("allowed: event, altitude_m, parameter"), std::string::npos) << m;
  }
}

// The InputError message of LoadCalibrationSpec(path) ("" if it loads).
std::string ErrorOf(const std::string& path) {
  try {
    LoadCalibrationSpec(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void ExpectContains(const std::string& message, std::initializer_list<std::string> fragments) {
  for (const std::string& fragment : fragments) {
    EXPECT_NE(message.find(fragment), std::string::npos) << "expected `" << fragment << "` in:\n"
                                                         << message;
  }
}

// Each would block or never end if read (a FIFO without a writer, /dev/zero): refused from its
// type before a byte is read, as a mission file is, with the file's name.
TEST(CalibrateTest, ACalibrationFileThatIsNotARegularFileIsNotRead) {
  ExpectContains(ErrorOf("/dev/zero"), {"/dev/zero: is a character device",
                                        "the calibration file must be a regular file"});
  const std::filesystem::path dir = ::testing::TempDir() + "/calibrate_special";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "folder.yaml");
  ExpectContains(ErrorOf((dir / "folder.yaml").string()),
                 {(dir / "folder.yaml").string() + ": is a folder", "must be a regular file"});
  const std::string fifo = (dir / "fifo.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);  // no writer: an open for reading would wait
  ExpectContains(ErrorOf(fifo), {fifo + ": is a FIFO (named pipe)", "must be a regular file"});
  const std::string huge = (dir / "huge.yaml").string();
  std::ofstream(huge) << "mission: ard.yaml\n";
  std::filesystem::resize_file(huge, kMaxCalibrationFileBytes + 1);  // sparse
  ExpectContains(ErrorOf(huge), {huge + ": the calibration file is 1048577 bytes; at most 1 MiB"});
  std::filesystem::remove_all(dir);
}

// Keys that are no names, and a sweep count that is no int, are bad input (exit code 2) with the
// line, not an abort from yaml-cpp's conversion or an undefined one.
TEST(CalibrateTest, KeysThatAreNoNamesAndSweepsBeyondTheRangeAreBadInput) {
  const std::string path = ::testing::TempDir() + "/calibrate_keys.yaml";
  auto run = [&](const std::string& yaml) {
    std::ofstream(path) << yaml;
    std::ostringstream out, err;
    const int code = RunCalibrate(path, out, err);
    return std::make_pair(code, err.str());
  };
  const auto [map_code, map_key] = run("mission: ard.yaml\n{a: 1}: 2\n");
  EXPECT_EQ(map_code, 2);
  ExpectContains(map_key, {"calibrate_keys.yaml:2: keys must be names, got a map"});
  const auto [list_code, list_key] =
      run("mission: ard.yaml\ntargets:\n  - event: x\n    ? [p]\n    : 1\n");
  EXPECT_EQ(list_code, 2);
  ExpectContains(list_key, {"calibrate_keys.yaml:4: targets[0]: keys must be names, got a list"});
  for (const char* sweeps : {"1e30", "0", "2.5", "-3"}) {
    const auto [code, message] =
        run(std::string("mission: ard.yaml\nmax_sweeps: ") + sweeps + "\n");
    EXPECT_EQ(code, 2) << sweeps;
    ExpectContains(message,
                   {"calibrate_keys.yaml:2: max_sweeps: must be an integer from 1 to 1000"});
  }
}

}  // namespace
}  // namespace parasim::app
