// `parasim spectrum` as a user runs it: a separate process on two synthetic CSV files, one in
// parasim's time-history layout and one in the flight-log layout; its output and exit code.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_utilities/run_command.h"

namespace {

const std::string kExe = PARASIM_EXE;
constexpr double kPi = 3.14159265358979323846;

using Result = parasim::testing::CommandResult;
using parasim::testing::TempPath;

Result RunParasim(const std::string& args) { return parasim::testing::RunCommand(kExe, args); }

// The number printed after "label = " in the output, NaN if absent.
double Printed(const std::string& output, const std::string& label) {
  const size_t at = output.find(label + " = ");
  if (at == std::string::npos) return std::nan("");
  return std::stod(output.substr(at + label.size() + 3));
}

// A parasim-like time history at 100 Hz over 0..20 s: q_deg_s = 3 sin(2 pi f t), with other
// columns around it (a text column included, as the parachute status is).
void WriteTimeHistory(const std::string& path, double f_hz) {
  std::ofstream out(path);
  out << "time_s,altitude_m,p_deg_s,q_deg_s,r_deg_s,drogue.status,drogue.riser_force_N\n";
  char line[256];
  for (int i = 0; i <= 2000; ++i) {
    const double t = 0.01 * i;
    std::snprintf(line, sizeof line, "%.6f,%.3f,0.1,%.9g,0.2,%s,%.3f\n", t, 5000 - 20 * t,
                  3 * std::sin(2 * kPi * f_hz * t), i < 500 ? "stowed" : "open",
                  i < 500 ? 0.0 : 1e4);
    out << line;
  }
}

// A flight log at 50 Hz over 0..20 s: comments, then time_s,q.
void WriteFlightLog(const std::string& path, double f_hz, double amplitude) {
  std::ofstream out(path);
  out << "# synthetic flight log\n# q in deg/s\ntime_s,q\n";
  char line[128];
  for (int i = 0; i <= 1000; ++i) {
    const double t = 0.02 * i;
    std::snprintf(line, sizeof line, "%.6f,%.9g\n", t,
                  amplitude * std::sin(2 * kPi * f_hz * t + 1));
    out << line;
  }
}

TEST(SpectrumCliTest, HelpListsTheOptions) {
  const Result r = RunParasim("spectrum --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option :
       {"--signal", "--from", "--to", "--out", "--dt", "--window", "--max-frequency"}) {
    EXPECT_NE(r.output.find(option), std::string::npos) << option;
  }
}

TEST(SpectrumCliTest, PrintsTheIndicesOfBothSignalsAndTheirRatios) {
  // a: a sine at 1 Hz, amplitude 3 (time history, 100 Hz); b: at 2 Hz, amplitude 1.5 (flight log,
  // 50 Hz). Grid 0.02 s over [2, 18] s, Hann: I2 = I3 = 1/2 within 1 %, I1 = 2 within 2 %.
  const std::string a = TempPath("history.csv"), b = TempPath("log.csv");
  const std::string out = TempPath("spectrum.csv");
  WriteTimeHistory(a, 1.0);
  WriteFlightLog(b, 2.0, 1.5);
  std::filesystem::remove(out);
  const Result r =
      RunParasim("spectrum " + a + " " + b + " --signal q --from 2 --to 18 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Spectral comparison of q_deg_s / q over [2, 18] s"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("801 samples, dt = 0.02 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("eta1"), std::string::npos) << r.output;
  EXPECT_NEAR(Printed(r.output, "I1"), 2.0, 0.04) << r.output;
  EXPECT_NEAR(Printed(r.output, "I2"), 0.5, 0.005) << r.output;
  EXPECT_NEAR(Printed(r.output, "I3"), 0.5, 0.005) << r.output;
  std::ifstream spectrum(out);
  std::string header;
  std::getline(spectrum, header);
  EXPECT_EQ(header, "omega_rad_s,frequency_Hz,amplitude_a,amplitude_b");

  // The same file against itself: exactly 1.
  const Result same = RunParasim("spectrum " + a + " " + a + " --signal q_deg_s --from 2 --to 18");
  ASSERT_EQ(same.exit_code, 0) << same.output;
  EXPECT_NE(same.output.find("I1 = 1.000000\n  I2 = 1.000000\n  I3 = 1.000000"), std::string::npos)
      << same.output;
}

TEST(SpectrumCliTest, BadInputIsExitCodeTwoWithTheReason) {
  const std::string a = TempPath("history2.csv"), b = TempPath("log2.csv");
  WriteTimeHistory(a, 1.0);
  WriteFlightLog(b, 2.0, 1.0);
  // A column that is not in the file: the message lists the columns there are.
  const Result missing = RunParasim("spectrum " + a + " " + b + " --signal alpha --from 2 --to 18");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("history2.csv:1: --signal alpha: no such column"),
            std::string::npos)
      << missing.output;
  EXPECT_NE(missing.output.find("columns: time_s, altitude_m, p_deg_s, q_deg_s"), std::string::npos)
      << missing.output;
  // A window outside the data.
  const Result outside = RunParasim("spectrum " + a + " " + b + " --from 5 --to 25");
  EXPECT_EQ(outside.exit_code, 2) << outside.output;
  EXPECT_NE(outside.output.find("outside the data"), std::string::npos) << outside.output;
  // Options and files CLI11 rejects.
  EXPECT_EQ(RunParasim("spectrum " + a + " /no/such.csv --from 2 --to 18").exit_code, 2);
  EXPECT_EQ(RunParasim("spectrum " + a + " " + b + " --from 2").exit_code, 2);
  EXPECT_EQ(RunParasim("spectrum " + a + " " + b + " --from 2 --to 18 --window flat").exit_code, 2);
  // A field that is not a number: file, line and column.
  const std::string bad = TempPath("bad.csv");
  std::ofstream(bad) << "time_s,q\n0,1\n0.5,x\n1,2\n";
  const Result garbled = RunParasim("spectrum " + bad + " " + b + " --from 0 --to 1");
  EXPECT_EQ(garbled.exit_code, 2) << garbled.output;
  EXPECT_NE(garbled.output.find("bad.csv:3:2: q: expected a number, got 'x'"), std::string::npos)
      << garbled.output;
}

}  // namespace
