// Tests of server/sim/results.cc's CSV time history: every number CsvWriter writes reads back
// (ReadTimeHistoryCsv) as the identical double, the text is std::to_chars' shortest form, rows
// are written whole (a failed write names its reason; the file's whole rows are known), and a
// row cut short at the end (a recording whose server was killed) is dropped with a warning.
#include "sim/results.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"

namespace parasim::sim {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::uint64_t Bits(double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

// Every double-valued field of a sample, in the order of the columns (the payload's, each
// parachute's block, SM2's canopy columns, the geodetic ones).
std::vector<double*> Fields(Sample& s, bool canopy_attitude, bool geodetic) {
  std::vector<double*> f = {&s.time_s,
                            &s.north_m,
                            &s.east_m,
                            &s.altitude_m,
                            &s.v_north_m_s,
                            &s.v_east_m_s,
                            &s.v_down_m_s,
                            &s.airspeed_m_s,
                            &s.mach,
                            &s.dynamic_pressure_Pa,
                            &s.density_kg_m3,
                            &s.alpha_deg,
                            &s.beta_deg,
                            &s.flight_path_deg,
                            &s.roll_deg,
                            &s.pitch_deg,
                            &s.yaw_deg,
                            &s.e0,
                            &s.e1,
                            &s.e2,
                            &s.e3,
                            &s.p_deg_s,
                            &s.q_deg_s,
                            &s.r_deg_s,
                            &s.load_factor_g,
                            &s.mass_kg,
                            &s.path_length_m};
  for (ParachuteSample& p : s.parachutes) {
    for (double* v : {&p.drag_area_m2, &p.canopy_force_N, &p.riser_force_N, &p.strain, &p.speed_m_s,
                      &p.added_mass_kg}) {
      f.push_back(v);
    }
  }
  if (canopy_attitude) {
    for (ParachuteSample& p : s.parachutes) {
      for (double* v : {&p.canopy_alpha_deg, &p.canopy_roll_deg, &p.canopy_pitch_deg,
                        &p.canopy_yaw_deg, &p.bridle_force_N}) {
        f.push_back(v);
      }
    }
  }
  if (geodetic) {
    f.push_back(&s.latitude_deg);
    f.push_back(&s.longitude_deg);
  }
  return f;
}

// A finite double of any kind: random bits (subnormals and extremes included), and the values
// a time history repeats (0, -0, the same value as the row before: the writer reuses that text).
double AnyFinite(std::mt19937_64& rng, double previous) {
  switch (rng() % 8) {
    case 0:
      return 0.0;
    case 1:
      return -0.0;
    case 2:
    case 3:
      return previous;
    case 4: {
      std::uniform_real_distribution<double> unit(-1, 1);
      return unit(rng) * std::pow(10.0, static_cast<int>(rng() % 61) - 30);
    }
    default: {
      for (;;) {
        double v;
        const std::uint64_t bits = rng();
        std::memcpy(&v, &bits, sizeof v);
        if (std::isfinite(v)) return v;
      }
    }
  }
}

// Rows of random values for the given columns, written by a CsvWriter (with the given buffer).
std::vector<Sample> RandomSamples(int rows, bool canopy_attitude, bool geodetic, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<Sample> samples;
  Sample s;
  s.parachutes.resize(2);
  s.has_geodetic = geodetic;
  for (ParachuteSample& p : s.parachutes) p.has_canopy_attitude = canopy_attitude;
  for (int i = 0; i < rows; ++i) {
    for (double* v : Fields(s, canopy_attitude, geodetic)) *v = AnyFinite(rng, *v);
    for (ParachuteSample& p : s.parachutes) {
      p.status = static_cast<physics::CanopyStatus>(rng() % 4);
      p.stage = static_cast<int>(rng() % 5);
    }
    samples.push_back(s);
  }
  return samples;
}

// flush_every: Flush after so many rows (0: only at the end), as a recording flushes.
std::string WriteSamples(const std::string& name, const std::vector<Sample>& samples,
                         bool canopy_attitude, bool geodetic,
                         std::size_t buffer_bytes = CsvWriter::kDefaultBufferBytes,
                         std::size_t flush_every = 0) {
  const std::string path = ::testing::TempDir() + "/results_test_" + name + ".csv";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  EXPECT_GE(fd, 0) << path;
  CsvWriter writer(fd, {"drogue", "main"}, canopy_attitude, geodetic, buffer_bytes);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_TRUE(writer.Write(samples[i]));
    if (flush_every > 0 && (i + 1) % flush_every == 0) {
      EXPECT_TRUE(writer.Flush());
      EXPECT_EQ(writer.whole_row_bytes(), fs::file_size(path));
    }
  }
  EXPECT_TRUE(writer.Flush());
  EXPECT_EQ(writer.whole_row_bytes(), fs::file_size(path));
  ::close(fd);
  return path;
}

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
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  EXPECT_GE(fd, 0);
  {
    CsvWriter writer(fd, {"drogue"});
    for (int i = 0; i < rows; ++i) EXPECT_TRUE(writer.Write(SampleAt(0.01 * i)));
    EXPECT_TRUE(writer.Flush());
  }
  ::close(fd);
  return path;
}

// Every layout: each number of every row reads back bit for bit through the project's reader.
TEST(TimeHistoryCsv, EveryNumberReadsBackAsTheIdenticalDouble) {
  struct Layout {
    const char* name;
    bool canopy_attitude, geodetic;
  };
  for (const Layout layout :
       {Layout{"sm1", false, false}, Layout{"sm2", true, false}, Layout{"geodetic", false, true}}) {
    SCOPED_TRACE(layout.name);
    std::vector<Sample> samples = RandomSamples(3000, layout.canopy_attitude, layout.geodetic, 11);
    const std::string path = WriteSamples(std::string("bits_") + layout.name, samples,
                                          layout.canopy_attitude, layout.geodetic);
    const TimeHistory h = ReadTimeHistoryCsv(path);
    EXPECT_TRUE(h.warnings.empty());
    ASSERT_EQ(h.parachute_names, (std::vector<std::string>{"drogue", "main"}));
    ASSERT_EQ(h.samples.size(), samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      Sample read = h.samples[i];
      const std::vector<double*> expected =
          Fields(samples[i], layout.canopy_attitude, layout.geodetic);
      const std::vector<double*> got = Fields(read, layout.canopy_attitude, layout.geodetic);
      ASSERT_EQ(got.size(), expected.size());
      for (std::size_t k = 0; k < got.size(); ++k) {
        ASSERT_EQ(Bits(*got[k]), Bits(*expected[k]))
            << "row " << i << " number " << k << ": " << std::hexfloat << *got[k] << " read, "
            << *expected[k] << " written";
      }
      for (std::size_t p = 0; p < 2; ++p) {
        EXPECT_EQ(read.parachutes[p].status, samples[i].parachutes[p].status);
        EXPECT_EQ(read.parachutes[p].stage, samples[i].parachutes[p].stage);
      }
    }
  }
}

// The text itself, against an independent formatting: the column names, then each number as
// std::to_chars' shortest form, the status names and stages, commas, one line a row. The same
// bytes whatever the buffer's size (it is written out only between rows) and however often it
// is flushed (a recording flushes every few rows).
TEST(TimeHistoryCsv, RowsAreToCharsShortestTextWhateverTheBufferAndFlushes) {
  const std::vector<Sample> samples = RandomSamples(2000, true, false, 5);
  std::string expected;
  const std::vector<std::string> columns = CsvWriter::ColumnNames({"drogue", "main"}, true);
  for (std::size_t i = 0; i < columns.size(); ++i) {
    expected += columns[i] + (i + 1 < columns.size() ? "," : "\n");
  }
  for (Sample s : samples) {
    const std::vector<double*> fields = Fields(s, true, false);
    std::string row;
    auto number = [&row](double v) {
      char text[64];
      row.append(text, std::to_chars(text, text + sizeof text, v).ptr);
      row += ',';
    };
    for (std::size_t k = 0; k < 27; ++k) number(*fields[k]);
    for (std::size_t p = 0; p < 2; ++p) {
      row += std::string(CanopyStatusName(s.parachutes[p].status)) + "," +
             std::to_string(s.parachutes[p].stage) + ",";
      for (std::size_t k = 0; k < 6; ++k) number(*fields[27 + 6 * p + k]);
    }
    for (std::size_t k = 39; k < fields.size(); ++k) number(*fields[k]);
    row.back() = '\n';
    expected += row;
  }
  EXPECT_TRUE(ReadFile(WriteSamples("text", samples, true, false)) == expected);
  // 1 byte asked: raised to three rows' worth, so the buffer is written out every row or two.
  EXPECT_TRUE(ReadFile(WriteSamples("text_small", samples, true, false, 1)) == expected);
  for (const std::size_t every : {1, 2, 3, 128}) {
    SCOPED_TRACE(every);
    EXPECT_TRUE(ReadFile(WriteSamples("text_flushed", samples, true, false,
                                      CsvWriter::kDefaultBufferBytes, every)) == expected);
    EXPECT_TRUE(ReadFile(WriteSamples("text_flushed_small", samples, true, false, 1, every)) ==
                expected);
  }
}

// A full disk: the failure is reported (ENOSPC), the rows that could not be written are not
// counted as in the file, and nothing more is written.
TEST(TimeHistoryCsv, AWriteToAFullDiskFailsWithItsReason) {
  const int fd = ::open("/dev/full", O_WRONLY | O_CLOEXEC);
  ASSERT_GE(fd, 0) << std::strerror(errno);
  CsvWriter writer(fd, {"drogue"});
  EXPECT_TRUE(writer.Write(SampleAt(0)));  // buffered
  EXPECT_TRUE(writer.ok());
  EXPECT_FALSE(writer.Flush());
  EXPECT_EQ(writer.error(), ENOSPC);
  EXPECT_FALSE(writer.Write(SampleAt(0.01)));
  EXPECT_FALSE(writer.Flush());
  EXPECT_EQ(writer.whole_row_bytes(), 0u);
  ::close(fd);
}

// A write that stops inside a block of rows (a file size limit: the kernel writes up to it,
// then fails with EFBIG): whole_row_bytes is the end of the last row written whole, and the
// file cut back there reads without a warning.
TEST(TimeHistoryCsv, AShortWriteKnowsTheFilesLastWholeRow) {
  constexpr rlim_t kLimitBytes = 10000;
  rlimit before{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &before), 0);
  if (before.rlim_max != RLIM_INFINITY && before.rlim_max < kLimitBytes) GTEST_SKIP();
  const std::string path = ::testing::TempDir() + "/results_test_limit.csv";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  ASSERT_GE(fd, 0);
  const std::vector<Sample> samples = RandomSamples(400, false, false, 3);
  bool written = true;
  int error = 0;
  std::uint64_t whole = 0;
  {
    CsvWriter writer(fd, {"drogue", "main"}, false, false, 3000);
    const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limited = before;
    limited.rlim_cur = kLimitBytes;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limited), 0);
    for (const Sample& s : samples) written = written && writer.Write(s);
    written = writer.Flush() && written;
    setrlimit(RLIMIT_FSIZE, &before);
    std::signal(SIGXFSZ, old_handler);
    error = writer.error();
    whole = writer.whole_row_bytes();
  }
  ::close(fd);
  EXPECT_FALSE(written);
  EXPECT_EQ(error, EFBIG);
  const std::string text = ReadFile(path);
  ASSERT_EQ(text.size(), kLimitBytes);  // the kernel wrote up to the limit, inside a row
  ASSERT_GT(whole, 0u);
  ASSERT_LT(whole, text.size());
  EXPECT_EQ(text[whole - 1], '\n');
  EXPECT_EQ(text.find('\n', whole), std::string::npos);  // no whole row after it
  fs::resize_file(path, whole);
  const TimeHistory h = ReadTimeHistoryCsv(path);
  EXPECT_TRUE(h.warnings.empty());
  ASSERT_FALSE(h.samples.empty());
  EXPECT_EQ(Bits(h.samples.back().altitude_m), Bits(samples[h.samples.size() - 1].altitude_m));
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
