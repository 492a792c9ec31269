// Tests of server/analysis/spectrum.cc: the transform against the definition, amplitude spectra
// and the index of similarity against closed forms (sines), the CSV reader and its errors, and
// resampling of signals with different or irregular sample times.
#include "analysis/spectrum.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <complex>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"

namespace parasim::analysis {
namespace {

constexpr double kPi = 3.14159265358979323846;

Signal Sampled(const std::vector<double>& times, double (*f)(double), const std::string& name) {
  Signal s;
  s.source = name;
  s.column = "q_deg_s";
  s.time_s = times;
  for (double t : times) s.value.push_back(f(t));
  return s;
}

std::vector<double> UniformTimes(double t0, double dt, std::size_t n) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = t0 + static_cast<double>(i) * dt;
  return t;
}

std::vector<double> Sine(double amplitude, double f_hz, double dt, std::size_t n,
                         double phase = 0.3) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = amplitude * std::sin(2 * kPi * f_hz * static_cast<double>(i) * dt + phase) + 4.0;
  }
  return x;
}

// What the reader reports for a CSV text, or the InputError's message.
std::string ErrorOf(const std::string& text, const std::string& signal = "q") {
  try {
    ParseSignalCsv(text, "log.csv", signal);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// --- the transform -----------------------------------------------------------------------------

TEST(SignalCsv, OnlyARegularFileIsRead) {
  // A FIFO without a writer would block a reader for ever, a device never end: both are refused
  // before any byte is read, naming the file and what it is.
  const std::string fifo = ::testing::TempDir() + "/spectrum_test_fifo_" + std::to_string(getpid());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    ReadSignalCsv(fifo, "q_deg_s");
    ADD_FAILURE() << "a FIFO was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fifo), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("FIFO"), std::string::npos) << e.what();
  }
  ::unlink(fifo.c_str());
  EXPECT_THROW(ReadSignalCsv("/dev/zero", "q_deg_s"), InputError);
  EXPECT_THROW(ReadSignalCsv(::testing::TempDir(), "q_deg_s"), InputError);
}

TEST(Dft, MatchesTheDefinitionForAnyLength) {
  for (std::size_t n : {1u, 2u, 3u, 5u, 8u, 12u, 17u, 64u, 100u, 1000u, 1024u}) {
    std::vector<std::complex<double>> x(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = {std::sin(0.7 * static_cast<double>(i * i % 13)),
              std::cos(1.3 * static_cast<double>(i))};
    }
    const std::vector<std::complex<double>> fast = Dft(x);
    ASSERT_EQ(fast.size(), n);
    double worst = 0, scale = 0;
    for (std::size_t k = 0; k < n; ++k) {
      std::complex<double> sum = 0;
      for (std::size_t j = 0; j < n; ++j) {
        sum += x[j] * std::polar(1.0, -2 * kPi * static_cast<double>((j * k) % n) /
                                          static_cast<double>(n));
      }
      worst = std::max(worst, std::abs(sum - fast[k]));
      scale = std::max(scale, std::abs(sum));
    }
    EXPECT_LT(worst, 1e-12 * scale * std::log2(static_cast<double>(n) + 1) + 1e-14) << n;
  }
}

// --- spectra and indices -----------------------------------------------------------------------

TEST(AmplitudeSpectrum, ASineOnALineHasItsAmplitude) {
  // 2000 samples at 100 Hz (Bluestein) and 2048 (radix 2); sine of amplitude 3 on line k0 = 30
  // resp. 32, with an offset of 4 that the mean removal takes out.
  for (std::size_t n : {2000u, 2048u}) {
    const double dt = 0.01;
    const std::size_t k0 = n == 2000 ? 30 : 32;
    const double f = static_cast<double>(k0) / (static_cast<double>(n) * dt);
    const AmplitudeSpectrum none = ComputeAmplitudeSpectrum(Sine(3, f, dt, n), dt, Window::kNone);
    const AmplitudeSpectrum hann = ComputeAmplitudeSpectrum(Sine(3, f, dt, n), dt, Window::kHann);
    ASSERT_EQ(none.amplitude.size(), n / 2);
    EXPECT_NEAR(none.omega_rad_s[k0 - 1], 2 * kPi * f, 1e-12);
    EXPECT_NEAR(none.amplitude[k0 - 1], 3.0, 1e-10) << n;
    EXPECT_NEAR(hann.amplitude[k0 - 1], 3.0, 1e-10) << n;
    EXPECT_NEAR(hann.amplitude[k0 - 2], 1.5, 1e-10) << n;  // Hann: a/2 beside the line
    EXPECT_NEAR(hann.amplitude[k0], 1.5, 1e-10) << n;
    for (std::size_t i = 0; i < n / 2; ++i) {
      if (i + 1 != k0) {
        EXPECT_NEAR(none.amplitude[i], 0.0, 1e-10) << i;
      }
    }
  }
}

TEST(SpectralIndices, APureSineGivesItsAngularFrequency) {
  // eta2 = eta3 = 2 pi f within the line spacing d_omega = 2 pi / (n dt) = 0.314 rad/s (here
  // n dt = 20 s). On a line, Hann gives exactly eta2 = w0 and eta3 = sqrt(w0^2 + d_omega^2 / 2);
  // between lines, leakage moves both by a fraction of d_omega.
  const double dt = 0.01;
  const std::size_t n = 2000;
  const double d_omega = 2 * kPi / (static_cast<double>(n) * dt);
  for (double f : {1.5, 1.537, 0.8, 7.77}) {
    const SpectralIndices eta = ComputeIndices(ComputeAmplitudeSpectrum(Sine(2, f, dt, n), dt));
    EXPECT_NEAR(eta.eta2_rad_s, 2 * kPi * f, d_omega) << f;
    EXPECT_NEAR(eta.eta3_rad_s, 2 * kPi * f, d_omega) << f;
    EXPECT_EQ(eta.lines, n / 2);
  }
  const SpectralIndices on_line = ComputeIndices(ComputeAmplitudeSpectrum(Sine(2, 1.5, dt, n), dt));
  EXPECT_NEAR(on_line.eta2_rad_s, 3 * kPi, 1e-9);
  EXPECT_NEAR(on_line.eta3_rad_s, std::sqrt(9 * kPi * kPi + d_omega * d_omega / 2), 1e-9);
  EXPECT_NEAR(on_line.eta1, 2 * 2.0 / (n / 2), 1e-12);  // lines 2 (1/2 + 1 + 1/2) over N
}

TEST(Similarity, IdenticalSignalsGiveExactlyOne) {
  const std::vector<double> t = UniformTimes(0, 0.01, 3001);
  const Signal a = Sampled(
      t, [](double x) { return std::sin(3 * x) + 0.2 * std::cos(11 * x); }, "a");
  Signal b = a;
  b.source = "b";
  const Comparison c = CompareSignals(a, b, {2.0, 27.0, std::nullopt, Window::kHann, std::nullopt});
  EXPECT_EQ(c.similarity.i1, 1.0);
  EXPECT_EQ(c.similarity.i2, 1.0);
  EXPECT_EQ(c.similarity.i3, 1.0);
  EXPECT_EQ(c.samples, 2501u);
  EXPECT_NEAR(c.dt_s, 0.01, 1e-15);
}

TEST(Similarity, SinesAtFAndTwiceFGiveOneHalf) {
  // The ratios of mean and rms frequency are 1/2 up to the line spacing over the frequencies:
  // with 2 pi f = 6.3 rad/s and d_omega = 0.25 rad/s, within 1 %.
  const std::vector<double> t = UniformTimes(0, 0.005, 6001);  // 30 s at 200 Hz
  const Signal a = Sampled(
      t, [](double x) { return std::sin(2 * kPi * 1.0 * x); }, "a");
  const Signal b = Sampled(
      t, [](double x) { return std::sin(2 * kPi * 2.0 * x + 1); }, "b");
  const Comparison c = CompareSignals(a, b, {1.0, 26.0, std::nullopt, Window::kHann, std::nullopt});
  EXPECT_NEAR(c.similarity.i2, 0.5, 0.005);
  EXPECT_NEAR(c.similarity.i3, 0.5, 0.005);
  EXPECT_NEAR(c.similarity.i1, 1.0, 0.05);  // same amplitude
  // Two tones at (f, 3f) against the same shape twice as fast.
  const Signal a2 = Sampled(
      t, [](double x) { return std::sin(2 * kPi * x) + 0.5 * std::sin(6 * kPi * x); }, "a2");
  const Signal b2 = Sampled(
      t, [](double x) { return std::sin(4 * kPi * x) + 0.5 * std::sin(12 * kPi * x); }, "b2");
  const Comparison c2 =
      CompareSignals(a2, b2, {1.0, 26.0, std::nullopt, Window::kHann, std::nullopt});
  EXPECT_NEAR(c2.similarity.i2, 0.5, 0.005);
  EXPECT_NEAR(c2.similarity.i3, 0.5, 0.005);
}

TEST(Similarity, ScalingByCGivesI1EqualToCAndUnitFrequencyIndices) {
  const std::vector<double> t = UniformTimes(0, 0.01, 2001);
  const Signal a = Sampled(
      t, [](double x) { return std::sin(2.1 * x) * std::exp(-0.05 * x) + 0.3 * std::sin(17 * x); },
      "a");
  for (double scale : {2.5, 0.01, 4.0}) {
    Signal b = a;
    for (double& v : b.value) v *= scale;
    const Comparison c =
        CompareSignals(b, a, {0.5, 19.5, std::nullopt, Window::kHann, std::nullopt});
    EXPECT_NEAR(c.similarity.i1, scale, 1e-12 * scale) << scale;
    EXPECT_NEAR(c.similarity.i2, 1.0, 1e-12) << scale;
    EXPECT_NEAR(c.similarity.i3, 1.0, 1e-12) << scale;
  }
}

TEST(Similarity, MismatchedAndIrregularSampleTimesAreResampledOntoOneGrid) {
  // The same signal sampled uniformly at 100 Hz and irregularly at about 250 Hz (jitter 1 ms):
  // the grid takes the coarser interval, 0.01 s, where the first signal is used as it is and the
  // second is interpolated with an error of (w h)^2 / 8 < 1e-3 of its content. That error is
  // broadband, and the indices weigh every line by A w^2 up to 314 rad/s: over all lines it moves
  // I3 by 5 %. Over the band of the motion (up to 5 Hz) the indices agree within 0.5 %.
  auto f = [](double x) { return std::sin(2 * kPi * x) + 0.4 * std::sin(2 * kPi * 2.3 * x + 0.5); };
  const Signal a = Sampled(UniformTimes(0, 0.01, 4001), f, "a");
  std::vector<double> irregular;
  for (int i = 0; i <= 10000; ++i) irregular.push_back(0.004 * i + 0.001 * std::sin(1.7 * i));
  const Signal b = Sampled(irregular, f, "b");
  const double band = 2 * kPi * 5.0;
  const Comparison c = CompareSignals(a, b, {3.0, 37.0, std::nullopt, Window::kHann, band});
  EXPECT_NEAR(c.dt_s, 0.01, 1e-12);
  EXPECT_EQ(c.samples, 3401u);
  EXPECT_EQ(c.eta_a.lines, 170u);  // lines 2 pi i / 34.01 s up to 31.4 rad/s
  EXPECT_NEAR(c.similarity.i1, 1.0, 0.005);
  EXPECT_NEAR(c.similarity.i2, 1.0, 0.005);
  EXPECT_NEAR(c.similarity.i3, 1.0, 0.005);
  const Comparison all_lines =
      CompareSignals(a, b, {3.0, 37.0, std::nullopt, Window::kHann, std::nullopt});
  EXPECT_EQ(all_lines.eta_a.lines, 1700u);
  EXPECT_NEAR(all_lines.similarity.i2, 1.0, 0.05);
  // Swapping the two swaps nothing but the roles: the grid is the same.
  const Comparison swapped = CompareSignals(b, a, {3.0, 37.0, std::nullopt, Window::kHann, band});
  EXPECT_NEAR(swapped.similarity.i2 * c.similarity.i2, 1.0, 1e-12);
  // A given interval is used (adjusted so that whole intervals span the window).
  const Comparison fine = CompareSignals(a, b, {3.0, 37.0, 0.0333, Window::kHann, std::nullopt});
  EXPECT_EQ(fine.samples, 1022u);  // round(34 / 0.0333) = 1021 intervals
  EXPECT_NEAR(fine.dt_s, 34.0 / 1021, 1e-15);
}

TEST(Resample, ReproducesSamplesOnTheGridAndInterpolatesBetween) {
  Signal s;
  s.time_s = {0.0, 0.125, 0.25, 0.5};  // exact binary fractions: the grid hits them exactly
  s.value = {1.0, 0.3, -2.0, 7.0};
  EXPECT_EQ(ResampleLinear(s, 0.0, 0.125, 3), (std::vector<double>{1.0, 0.3, -2.0}));
  EXPECT_EQ(ResampleLinear(s, 0.25, 0.25, 2), (std::vector<double>{-2.0, 7.0}));
  const std::vector<double> between = ResampleLinear(s, 0.0625, 0.3125, 2);  // 0.0625, 0.375
  EXPECT_NEAR(between[0], 0.65, 1e-15);
  EXPECT_NEAR(between[1], 2.5, 1e-15);
}

TEST(Similarity, ErrorsNameTheProblem) {
  const Signal a = Sampled(
      UniformTimes(0, 0.01, 1001), [](double x) { return std::sin(x); }, "a.csv");
  const Signal flat = Sampled(
      UniformTimes(0, 0.01, 1001), [](double) { return 0.7; }, "flat.csv");
  auto message = [&](const Signal& x, const Signal& y, ComparisonOptions o) -> std::string {
    try {
      CompareSignals(x, y, o);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string outside = message(a, a, {-1.0, 5.0, std::nullopt, Window::kHann, std::nullopt});
  EXPECT_NE(outside.find("a.csv: window [-1, 5] s is outside the data"), std::string::npos)
      << outside;
  EXPECT_NE(outside.find("from 0 to 10 s"), std::string::npos) << outside;
  EXPECT_NE(message(a, a, {5.0, 20.0, std::nullopt, Window::kHann, std::nullopt}).find("outside"),
            std::string::npos);
  EXPECT_NE(message(a, a, {5.0, 5.0, std::nullopt, Window::kHann, std::nullopt})
                .find("--to after --from"),
            std::string::npos);
  EXPECT_NE(
      message(a, a, {5.0, 5.05, std::nullopt, Window::kHann, std::nullopt}).find("at least 8"),
      std::string::npos);
  EXPECT_NE(message(a, flat, {1.0, 9.0, std::nullopt, Window::kHann, std::nullopt})
                .find("flat.csv: q_deg_s is constant"),
            std::string::npos);
  EXPECT_NE(message(a, a, {1.0, 9.0, std::nullopt, Window::kHann, 0.1})
                .find("no spectral line at or below 0.1 rad/s"),
            std::string::npos);
}

// --- files -------------------------------------------------------------------------------------

TEST(SignalCsv, ReadsParasimTimeHistoriesByShortName) {
  const std::string text =
      "time_s,altitude_m,p_deg_s,q_deg_s,r_deg_s,drogue.status,drogue.riser_force_N\n"
      "0.000000,1000,0.1,1.5,0.2,stowed,0\n"
      "0.010000,999.5,0.1,-2.25e-1,0.2,inflating,12.5\n"
      "0.020000,999.0,0.1,3,0.2,open,13\n";
  const Signal q = ParseSignalCsv(text, "run.csv", "q");
  EXPECT_EQ(q.column, "q_deg_s");
  EXPECT_EQ(q.time_s, (std::vector<double>{0.0, 0.01, 0.02}));
  EXPECT_EQ(q.value, (std::vector<double>{1.5, -0.225, 3.0}));
  EXPECT_EQ(ParseSignalCsv(text, "run.csv", "q_deg_s").column, "q_deg_s");
  EXPECT_EQ(ParseSignalCsv(text, "run.csv", "drogue.riser_force").value.back(), 13.0);
  EXPECT_EQ(ParseSignalCsv(text, "run.csv", "altitude").column, "altitude_m");
}

TEST(SignalCsv, ReadsTheFlightLogLayout) {
  const std::string text =
      "# ARD flight log, pitch rate from the IMU\r\n"
      "# deg/s\r\n"
      "\r\n"
      "time_s, q\r\n"
      "10.0, 0.5\r\n"
      "  # a comment between rows\r\n"
      "10.02, -0.25\r\n"
      "10.05, 1e-3\r\n";
  const Signal q = ParseSignalCsv(text, "log.csv", "q");
  EXPECT_EQ(q.column, "q");
  EXPECT_EQ(q.time_s, (std::vector<double>{10.0, 10.02, 10.05}));
  EXPECT_EQ(q.value, (std::vector<double>{0.5, -0.25, 0.001}));
}

TEST(SignalCsv, MissingColumnListsTheColumns) {
  const std::string m = ErrorOf("# header next\ntime_s,p_deg_s,r_deg_s\n0,1,2\n1,2,3\n");
  EXPECT_NE(m.find("log.csv:2: --signal q: no such column"), std::string::npos) << m;
  EXPECT_NE(m.find("columns: time_s, p_deg_s, r_deg_s"), std::string::npos) << m;
  const std::string no_time = ErrorOf("t,q\n0,1\n1,2\n");
  EXPECT_NE(no_time.find("log.csv:1: no column 'time_s'"), std::string::npos) << no_time;
  const std::string ambiguous = ErrorOf("time_s,x_m,x_m_s\n0,1,2\n1,2,3\n", "x");
  EXPECT_NE(ambiguous.find("ambiguous, matches x_m, x_m_s"), std::string::npos) << ambiguous;
}

TEST(SignalCsv, BadFieldsGiveFileLineAndColumn) {
  const std::string bad = ErrorOf("time_s,p,q\n0,1,2\n0.1,1,abc\n");
  EXPECT_NE(bad.find("log.csv:3:3: q: expected a number, got 'abc'"), std::string::npos) << bad;
  const std::string empty = ErrorOf("time_s,q\n0,1\n0.1,\n");
  EXPECT_NE(empty.find("log.csv:3:2: q: expected a number, got ''"), std::string::npos) << empty;
  const std::string nan = ErrorOf("time_s,q\n0,1\n0.1,nan\n");
  EXPECT_NE(nan.find("log.csv:3:2: q: expected a finite number"), std::string::npos) << nan;
  const std::string order = ErrorOf("time_s,q\n0,1\n0.2,1\n0.2,3\n");
  EXPECT_NE(order.find("log.csv:4:1: time_s: times must increase strictly, got 0.2 after 0.2"),
            std::string::npos)
      << order;
  const std::string fields = ErrorOf("time_s,q\n0,1\n0.1,2,3\n");
  EXPECT_NE(fields.find("log.csv:3: expected 2 fields"), std::string::npos) << fields;
  EXPECT_NE(ErrorOf("time_s,q\n0,1\n").find("fewer than two data rows"), std::string::npos);
  EXPECT_NE(ErrorOf("# nothing\n").find("no header line"), std::string::npos);
}

TEST(SignalCsv, ARowCutShortAtTheEndIsDroppedWithAWarning) {
  const std::string whole =
      "time_s,altitude_m,q_deg_s\n"
      "0.000000,1000,1.5\n"
      "0.010000,999.5,2\n";
  // Cut inside the last row (a recording whose server was killed): too few fields.
  const Signal cut = ParseSignalCsv(whole + "0.020000,99", "state.csv", "q");
  EXPECT_EQ(cut.time_s, (std::vector<double>{0.0, 0.01}));
  ASSERT_EQ(cut.warnings.size(), 1u);
  EXPECT_NE(cut.warnings[0].find("state.csv:4"), std::string::npos) << cut.warnings[0];
  EXPECT_NE(cut.warnings[0].find("dropped"), std::string::npos) << cut.warnings[0];
  // A complete last row without its newline (a hand-written file) is kept, silently.
  const Signal kept = ParseSignalCsv(whole + "0.020000,999,3", "log.csv", "q");
  EXPECT_EQ(kept.value, (std::vector<double>{1.5, 2.0, 3.0}));
  EXPECT_TRUE(kept.warnings.empty());
  // A bad row that does end with its newline is still an error.
  EXPECT_THROW(ParseSignalCsv(whole + "0.020000,99\n", "state.csv", "q"), InputError);
}

TEST(SignalCsv, MissingFileIsAnInputError) {
  EXPECT_THROW(ReadSignalCsv("/no/such/file.csv", "q"), InputError);
}

TEST(SpectrumCsv, OneLinePerSpectralLine) {
  const std::vector<double> t = UniformTimes(0, 0.1, 101);
  const Signal a = Sampled(
      t, [](double x) { return std::sin(x); }, "a");
  const Comparison c = CompareSignals(a, a, {0.0, 10.0, std::nullopt, Window::kNone, std::nullopt});
  std::ostringstream os;
  WriteSpectrumCsv(os, c);
  std::istringstream lines(os.str());
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "omega_rad_s,frequency_Hz,amplitude_a,amplitude_b");
  int rows = 0;
  while (std::getline(lines, line)) ++rows;
  EXPECT_EQ(rows, 50);  // 101 samples: lines 1..50
}

}  // namespace
}  // namespace parasim::analysis
