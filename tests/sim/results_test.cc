// Tests of server/sim/results.cc's CSV time history: each column holds the quantity its name says,
// every number CsvWriter writes reads back (ReadTimeHistoryCsv) as the identical double, the text
// is std::to_chars' shortest form, rows are written whole (a failed write names its reason; the
// file's whole rows are known), and a row cut short at the end (a recording whose server was
// killed) is dropped with a warning.
#include "sim/results.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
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
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "test_utilities/text_files.h"

namespace parasim::sim {
namespace {

namespace fs = std::filesystem;

using parasim::test::ReadFile;

std::uint64_t Bits(double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

// The quantity each number column holds, by the column's name: the reference the written text is
// checked against. Only names: the order of the columns is the writer's and the tests take it
// from the file's header, so a column whose name does not say what it holds is found. Written
// out here on purpose, apart from sim/results.h's column tables, which it checks.
struct PayloadColumn {
  const char* name;
  double Sample::*field;
};
const PayloadColumn kExpectedPayloadColumns[] = {
    {"time_s", &Sample::time_s},
    {"north_m", &Sample::north_m},
    {"east_m", &Sample::east_m},
    {"altitude_m", &Sample::altitude_m},
    {"v_north_m_s", &Sample::v_north_m_s},
    {"v_east_m_s", &Sample::v_east_m_s},
    {"v_down_m_s", &Sample::v_down_m_s},
    {"airspeed_m_s", &Sample::airspeed_m_s},
    {"mach", &Sample::mach},
    {"dynamic_pressure_Pa", &Sample::dynamic_pressure_Pa},
    {"density_kg_m3", &Sample::density_kg_m3},
    {"alpha_deg", &Sample::alpha_deg},
    {"beta_deg", &Sample::beta_deg},
    {"flight_path_deg", &Sample::flight_path_deg},
    {"roll_deg", &Sample::roll_deg},
    {"pitch_deg", &Sample::pitch_deg},
    {"yaw_deg", &Sample::yaw_deg},
    {"e0", &Sample::e0},
    {"e1", &Sample::e1},
    {"e2", &Sample::e2},
    {"e3", &Sample::e3},
    {"p_deg_s", &Sample::p_deg_s},
    {"q_deg_s", &Sample::q_deg_s},
    {"r_deg_s", &Sample::r_deg_s},
    {"load_factor_g", &Sample::load_factor_g},
    {"mass_kg", &Sample::mass_kg},
    {"path_length_m", &Sample::path_length_m},
};
const PayloadColumn kExpectedGeodeticColumns[] = {{"latitude_deg", &Sample::latitude_deg},
                                                  {"longitude_deg", &Sample::longitude_deg}};
struct ParachuteColumn {
  const char* suffix;  ///< after "<parachute name>"
  double ParachuteSample::*field;
};
const ParachuteColumn kExpectedParachuteColumns[] = {
    {".drag_area_m2", &ParachuteSample::drag_area_m2},
    {".canopy_force_N", &ParachuteSample::canopy_force_N},
    {".riser_force_N", &ParachuteSample::riser_force_N},
    {".strain", &ParachuteSample::strain},
    {".speed_m_s", &ParachuteSample::speed_m_s},
    {".added_mass_kg", &ParachuteSample::added_mass_kg},
};
const ParachuteColumn kExpectedCanopyColumns[] = {
    {".canopy_alpha_deg", &ParachuteSample::canopy_alpha_deg},
    {".canopy_roll_deg", &ParachuteSample::canopy_roll_deg},
    {".canopy_pitch_deg", &ParachuteSample::canopy_pitch_deg},
    {".canopy_yaw_deg", &ParachuteSample::canopy_yaw_deg},
    {".bridle_force_N", &ParachuteSample::bridle_force_N},
};

const std::vector<std::string> kChutes = {"drogue", "main"};

// Every number column of a sample with parachutes kChutes, by name (SM2's canopy columns and the
// geodetic ones if asked for).
std::map<std::string, double*> NumberColumns(Sample& s, bool canopy_attitude, bool geodetic) {
  std::map<std::string, double*> f;
  for (const PayloadColumn& c : kExpectedPayloadColumns) f[c.name] = &(s.*c.field);
  for (std::size_t i = 0; i < s.parachutes.size(); ++i) {
    for (const ParachuteColumn& c : kExpectedParachuteColumns) {
      f[kChutes.at(i) + c.suffix] = &(s.parachutes[i].*c.field);
    }
    if (canopy_attitude) {
      for (const ParachuteColumn& c : kExpectedCanopyColumns) {
        f[kChutes.at(i) + c.suffix] = &(s.parachutes[i].*c.field);
      }
    }
  }
  if (geodetic) {
    for (const PayloadColumn& c : kExpectedGeodeticColumns) f[c.name] = &(s.*c.field);
  }
  return f;
}

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string::size_type begin = 0;
  while (true) {
    const std::string::size_type end = text.find(separator, begin);
    parts.push_back(text.substr(begin, end - begin));
    if (end == std::string::npos) return parts;
    begin = end + 1;
  }
}

std::string ShortestText(double v) {
  char text[64];
  return std::string(text, std::to_chars(text, text + sizeof text, v).ptr);
}

// The text a CSV time history of `samples` (parachutes kChutes) must be, column by column in the
// order of `header`: each number column the shortest text of the quantity its name says, a
// status column the status's name, a stage column the stage. A column of no other name: "?".
std::string ExpectedText(const std::vector<std::string>& header, std::vector<Sample> samples,
                         bool canopy_attitude, bool geodetic) {
  std::string text;
  for (std::size_t i = 0; i < header.size(); ++i) {
    text += header[i] + (i + 1 < header.size() ? "," : "\n");
  }
  for (Sample& s : samples) {
    const std::map<std::string, double*> numbers = NumberColumns(s, canopy_attitude, geodetic);
    for (std::size_t i = 0; i < header.size(); ++i) {
      std::string cell = "?";
      if (const auto it = numbers.find(header[i]); it != numbers.end()) {
        cell = ShortestText(*it->second);
      }
      for (std::size_t p = 0; p < kChutes.size(); ++p) {
        if (header[i] == kChutes[p] + ".status") cell = CanopyStatusName(s.parachutes[p].status);
        if (header[i] == kChutes[p] + ".stage") cell = std::to_string(s.parachutes[p].stage);
      }
      text += cell + (i + 1 < header.size() ? "," : "\n");
    }
  }
  return text;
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
    for (const auto& [name, v] : NumberColumns(s, canopy_attitude, geodetic)) {
      *v = AnyFinite(rng, *v);
    }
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
  CsvWriter writer(fd, kChutes, canopy_attitude, geodetic, buffer_bytes);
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
      const std::map<std::string, double*> expected =
          NumberColumns(samples[i], layout.canopy_attitude, layout.geodetic);
      const std::map<std::string, double*> got =
          NumberColumns(read, layout.canopy_attitude, layout.geodetic);
      ASSERT_EQ(got.size(), expected.size());
      for (const auto& [name, value] : expected) {
        ASSERT_EQ(Bits(*got.at(name)), Bits(*value))
            << "row " << i << " " << name << ": " << std::hexfloat << *got.at(name) << " read, "
            << *value << " written";
      }
      for (std::size_t p = 0; p < 2; ++p) {
        EXPECT_EQ(read.parachutes[p].status, samples[i].parachutes[p].status);
        EXPECT_EQ(read.parachutes[p].stage, samples[i].parachutes[p].stage);
      }
    }
  }
}

// A hand-built state whose every quantity has a value of its own, written in each layout and read
// back as text: every column the header names holds the quantity its name says (status and stage
// included), each is there once, and there is no other. The orders the documents state hold too:
// the payload's position first (docs/spectrum.md), each parachute's block of eight columns in its
// documented order and the geodetic pair last (docs/recording.md).
TEST(TimeHistoryCsv, EachColumnHoldsTheQuantityItsNameSays) {
  struct Layout {
    const char* name;
    bool canopy_attitude, geodetic;
  };
  for (const Layout layout :
       {Layout{"sm1", false, false}, Layout{"sm2", true, false}, Layout{"geodetic", false, true}}) {
    SCOPED_TRACE(layout.name);
    Sample s;
    s.parachutes.resize(2);
    s.parachutes[0].status = physics::CanopyStatus::kOpen;
    s.parachutes[0].stage = 3;
    s.parachutes[1].status = physics::CanopyStatus::kInflating;
    s.parachutes[1].stage = 1;
    s.has_geodetic = layout.geodetic;
    std::map<std::string, double> value;  // by column name: k + 0.25, each different
    int k = 0;
    for (const auto& [name, field] : NumberColumns(s, layout.canopy_attitude, layout.geodetic)) {
      *field = ++k + 0.25;
      value[name] = *field;
    }
    const std::string text = ReadFile(WriteSamples(std::string("named_") + layout.name, {s},
                                                   layout.canopy_attitude, layout.geodetic));
    const std::vector<std::string> lines = Split(text, '\n');
    ASSERT_EQ(lines.size(), 3u) << "a header, one row and the end of line:\n" << text;
    EXPECT_EQ(lines[2], "");
    const std::vector<std::string> header = Split(lines[0], ',');
    const std::vector<std::string> row = Split(lines[1], ',');
    ASSERT_EQ(row.size(), header.size());
    std::map<std::string, std::string> cell;
    for (std::size_t i = 0; i < header.size(); ++i) {
      EXPECT_TRUE(cell.emplace(header[i], row[i]).second) << header[i] << " twice";
    }
    EXPECT_EQ(cell.size(), value.size() + 4) << "the number columns, and status and stage twice";
    for (const auto& [name, v] : value) {
      ASSERT_EQ(cell.count(name), 1u) << name << " missing";
      EXPECT_EQ(std::strtod(cell[name].c_str(), nullptr), v) << name << ": " << cell[name];
    }
    EXPECT_EQ(cell["drogue.status"], "open");
    EXPECT_EQ(cell["drogue.stage"], "3");
    EXPECT_EQ(cell["main.status"], "inflating");
    EXPECT_EQ(cell["main.stage"], "1");
    ASSERT_GE(header.size(), 4u);
    EXPECT_EQ(std::vector<std::string>(header.begin(), header.begin() + 4),
              (std::vector<std::string>{"time_s", "north_m", "east_m", "altitude_m"}));
    for (const std::string& chute : kChutes) {
      const auto at = std::find(header.begin(), header.end(), chute + ".status");
      ASSERT_LE(at + 8, header.end()) << chute;
      std::vector<std::string> block;
      for (const char* c : {".status", ".stage", ".drag_area_m2", ".canopy_force_N",
                            ".riser_force_N", ".strain", ".speed_m_s", ".added_mass_kg"}) {
        block.push_back(chute + c);
      }
      EXPECT_EQ(std::vector<std::string>(at, at + 8), block);
    }
    if (layout.geodetic) {
      EXPECT_EQ(std::vector<std::string>(header.end() - 2, header.end()),
                (std::vector<std::string>{"latitude_deg", "longitude_deg"}));
    }
  }
}

// The text itself, against an independent formatting: the header's columns, then in each row the
// quantity each column's name says as std::to_chars' shortest form, the status names and stages,
// commas, one line a row. The same bytes whatever the buffer's size (it is written out only
// between rows) and however often it is flushed (a recording flushes every few rows).
TEST(TimeHistoryCsv, RowsAreToCharsShortestTextWhateverTheBufferAndFlushes) {
  const std::vector<Sample> samples = RandomSamples(2000, true, false, 5);
  const std::string text = ReadFile(WriteSamples("text", samples, true, false));
  const std::vector<std::string> header = Split(text.substr(0, text.find('\n')), ',');
  ASSERT_EQ(header.size(), 27u + 2 * (8 + 5));
  const std::string expected = ExpectedText(header, samples, true, false);
  EXPECT_TRUE(text == expected);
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

// A writer flushed every few rows (a recording) goes back to the start of its buffer after each
// flush, so it touches a few pages of it, not all: counted as the process' first-touch page
// faults (the buffer is fresh memory of its own mapping, 4 MiB). The same rows written without
// flushes walk through the buffer: the count sees them.
TEST(TimeHistoryCsv, AWriterFlushedEveryFewRowsKeepsToTheStartOfItsBuffer) {
  const std::vector<Sample> samples = RandomSamples(4000, false, false, 8);
  auto page_faults_writing = [&](std::size_t flush_every) {
    const int fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    EXPECT_GE(fd, 0);
    rusage before{}, after{};
    getrusage(RUSAGE_SELF, &before);
    {
      CsvWriter writer(fd, kChutes, false, false, std::size_t{4} << 20);
      for (std::size_t i = 0; i < samples.size(); ++i) {
        EXPECT_TRUE(writer.Write(samples[i]));
        if (flush_every > 0 && (i + 1) % flush_every == 0) {
          EXPECT_TRUE(writer.Flush());
        }
      }
    }
    getrusage(RUSAGE_SELF, &after);
    ::close(fd);
    return after.ru_minflt - before.ru_minflt;
  };
  const long unflushed = page_faults_writing(0);
  const long flushed = page_faults_writing(10);
  // 4,000 rows of about 500 bytes are about 490 pages of 4 KiB.
  EXPECT_GT(unflushed, 300) << "the count does not see the pages the rows touch";
  EXPECT_LT(flushed, 40) << "unflushed: " << unflushed;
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

TEST(TimeHistoryCsv, OnlyARegularFileIsReadBack) {
  const std::string fifo = ::testing::TempDir() + "/results_test_fifo_" + std::to_string(getpid());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    ReadTimeHistoryCsv(fifo);
    ADD_FAILURE() << "a FIFO was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fifo), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("FIFO"), std::string::npos) << e.what();
  }
  ::unlink(fifo.c_str());
  EXPECT_THROW(ReadTimeHistoryCsv("/dev/zero"), InputError);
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
