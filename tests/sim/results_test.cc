// Tests of server/sim/results.cc's CSV time history: what CsvWriter writes reads back, and a row
// cut short at the end (a recording whose server was killed) is dropped with a warning.
#include "sim/results.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "common/error.h"

namespace parasim::sim {
namespace {

namespace fs = std::filesystem;

Sample SampleAt(double t) {
  Sample s;
  s.time_s = t;
  s.altitude_m = 1000 - 10 * t;
  s.airspeed_m_s = 50 + t;
  ParachuteSample p;
  p.status = physics::CanopyStatus::kOpen;
  p.stage = 2;
  p.riser_force_N = 1234.5 + t;
  s.parachutes.push_back(p);
  return s;
}

// A file of the header and rows at t = 0, 0.01, ..., written by CsvWriter.
std::string WriteHistory(const std::string& name, int rows) {
  const std::string path = ::testing::TempDir() + "/results_test_" + name + ".csv";
  std::FILE* file = std::fopen(path.c_str(), "w");
  EXPECT_NE(file, nullptr);
  {
    CsvWriter writer(file, {"drogue"});
    for (int i = 0; i < rows; ++i) EXPECT_TRUE(writer.Write(SampleAt(0.01 * i)));
  }
  std::fclose(file);
  return path;
}

TEST(TimeHistoryCsv, WholeRowsReadBack) {
  const std::string path = WriteHistory("whole", 3);
  const TimeHistory h = ReadTimeHistoryCsv(path);
  EXPECT_EQ(h.parachute_names, std::vector<std::string>{"drogue"});
  ASSERT_EQ(h.samples.size(), 3u);
  EXPECT_DOUBLE_EQ(h.samples[2].time_s, 0.02);
  EXPECT_DOUBLE_EQ(h.samples[2].parachutes[0].riser_force_N, 1234.52);
  EXPECT_TRUE(h.warnings.empty());
}

TEST(TimeHistoryCsv, ATornLastLineIsDroppedWithAWarning) {
  const std::string path = WriteHistory("torn", 3);
  // Cut the file inside its last row, wherever: every cut keeps the first two rows exactly.
  const auto size = fs::file_size(path);
  for (const std::uintmax_t cut : {std::uintmax_t{1}, std::uintmax_t{7}, std::uintmax_t{40}}) {
    const std::string copy = path + ".cut" + std::to_string(cut);
    fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
    fs::resize_file(copy, size - cut);
    const TimeHistory h = ReadTimeHistoryCsv(copy);
    ASSERT_EQ(h.samples.size(), 2u) << "cut " << cut;
    EXPECT_DOUBLE_EQ(h.samples[1].time_s, 0.01);
    ASSERT_EQ(h.warnings.size(), 1u);
    EXPECT_NE(h.warnings[0].find(copy + ":4"), std::string::npos) << h.warnings[0];
    EXPECT_NE(h.warnings[0].find("dropped"), std::string::npos) << h.warnings[0];
  }
}

TEST(TimeHistoryCsv, ABadRowThatEndsItsLineIsStillAnError) {
  const std::string path = WriteHistory("bad", 2);
  std::FILE* file = std::fopen(path.c_str(), "a");
  std::fputs("0.5,1,2\n", file);
  std::fclose(file);
  EXPECT_THROW(ReadTimeHistoryCsv(path), InputError);
}

}  // namespace
}  // namespace parasim::sim
