// Tests of server/app/background_csv_writer.cc: the rows written on the writer's thread are the
// bytes sim::CsvWriter writes itself (over several batches, and a last batch cut short), and a
// failed write (a full disk) is reported with its reason.
#include "app/background_csv_writer.h"
#include "test_utilities/text_files.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace parasim::app {
namespace {

using parasim::test::ReadFile;

// Samples whose numbers change from row to row, some of them only now and then.
std::vector<sim::Sample> Samples(int rows) {
  std::vector<sim::Sample> samples;
  sim::Sample s;
  s.parachutes.resize(2);
  for (sim::ParachuteSample& p : s.parachutes) p.has_canopy_attitude = true;
  for (int i = 0; i < rows; ++i) {
    s.time_s = 0.01 * i;
    s.altitude_m = 14000 - 17.3 * i + std::sin(i);
    s.airspeed_m_s = 170 / (1 + 0.001 * i);
    s.mass_kg = i < rows / 2 ? 2680 : 2600.5;
    s.q_deg_s = std::cos(0.1 * i) * 1e-7;
    for (std::size_t k = 0; k < 2; ++k) {
      sim::ParachuteSample& p = s.parachutes[k];
      p.status = static_cast<physics::CanopyStatus>((i / 700 + k) % 4);
      p.stage = (i / 300) % 3;
      p.riser_force_N = i % 7 == 0 ? 0 : 1e4 * std::exp(-1e-3 * i) * (1 + k);
      p.canopy_alpha_deg = -0.0;
      p.bridle_force_N = std::ldexp(1.0, -1060 + i % 20);  // subnormals
    }
    samples.push_back(s);
  }
  return samples;
}

std::string Path(const std::string& name) {
  return ::testing::TempDir() + "/background_csv_writer_test_" + name + ".csv";
}

int Create(const std::string& path) {
  return ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
}

TEST(BackgroundCsvWriter, WritesTheBytesOfCsvWriter) {
  const std::vector<std::string> names = {"drogue", "main"};
  for (const int rows : {0, 1, static_cast<int>(BackgroundCsvWriter::kBatchRows),
                         static_cast<int>(5 * BackgroundCsvWriter::kBatchRows + 17)}) {
    SCOPED_TRACE(rows);
    const std::vector<sim::Sample> samples = Samples(rows);
    const std::string direct = Path("direct"), background = Path("background");
    {
      const int fd = Create(direct);
      ASSERT_GE(fd, 0);
      sim::CsvWriter writer(fd, names, true, false);
      for (const sim::Sample& s : samples) ASSERT_TRUE(writer.Write(s));
      ASSERT_TRUE(writer.Flush());
      ::close(fd);
    }
    {
      const int fd = Create(background);
      ASSERT_GE(fd, 0);
      BackgroundCsvWriter writer(fd, names, true, false);
      for (const sim::Sample& s : samples) ASSERT_TRUE(writer.Write(s));
      ASSERT_TRUE(writer.Finish());
      EXPECT_EQ(writer.error(), 0);
      EXPECT_FALSE(writer.Write(samples.empty() ? sim::Sample{} : samples[0]));  // finished
      ::close(fd);
    }
    const std::string text = ReadFile(background);
    EXPECT_EQ(static_cast<int>(std::count(text.begin(), text.end(), '\n')), rows + 1);
    EXPECT_TRUE(text == ReadFile(direct)) << "the files differ";
  }
}

TEST(BackgroundCsvWriter, AFullDiskIsReportedWithItsReason) {
  const int fd = ::open("/dev/full", O_WRONLY | O_CLOEXEC);
  ASSERT_GE(fd, 0) << std::strerror(errno);
  const std::vector<sim::Sample> samples = Samples(4000);  // far more than one buffer
  BackgroundCsvWriter writer(fd, {"drogue", "main"}, true, false);
  for (const sim::Sample& s : samples) {
    // False once the thread's failure has reached the caller (when depends on the threads'
    // timing): the caller stops there, as `parasim run` does.
    if (!writer.Write(s)) break;
  }
  EXPECT_FALSE(writer.Finish());
  EXPECT_EQ(writer.error(), ENOSPC);
  EXPECT_FALSE(writer.Finish());  // the same answer again
  EXPECT_FALSE(writer.Write(samples[0]));
  ::close(fd);
}

}  // namespace
}  // namespace parasim::app
