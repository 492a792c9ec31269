// Tests of server/common/number_format.cc: FormatShortest's text reads back as the identical
// double (std::from_chars and strtod, compared bit for bit) and is byte for byte std::to_chars'
// shortest form, over random bit patterns (subnormals, infinities, NaNs included), random
// magnitudes from 1e-30 to 1e30, and the edges (zeros, the extremes, 2^53, notation switches).
#include "common/number_format.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace parasim {
namespace {

std::uint64_t Bits(double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

double FromBits(std::uint64_t bits) {
  double value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

std::string Shortest(double value) {
  char text[kShortestDoubleRoom];
  return std::string(text, FormatShortest(text, value));
}

std::string Library(double value) {
  char text[64];
  return std::string(text, std::to_chars(text, text + sizeof text, value).ptr);
}

// The text, parsed back by both readers the project's readers use, gives the same bits.
void ExpectRoundTrip(double value) {
  const std::string text = Shortest(value);
  ASSERT_LE(text.size(), kShortestDoubleMaxChars) << text;
  ASSERT_EQ(text, Library(value)) << std::hexfloat << value;
  if (std::isnan(value)) {
    char* end = nullptr;
    EXPECT_TRUE(std::isnan(std::strtod(text.c_str(), &end))) << text;
    return;
  }
  double parsed = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), parsed);
  ASSERT_EQ(ec, std::errc()) << text;
  ASSERT_EQ(end, text.data() + text.size()) << text;
  ASSERT_EQ(Bits(parsed), Bits(value))
      << text << " read back as " << std::hexfloat << parsed << ", not " << value;
  char* strtod_end = nullptr;
  const double by_strtod = std::strtod(text.c_str(), &strtod_end);
  ASSERT_EQ(*strtod_end, '\0') << text;
  ASSERT_EQ(Bits(by_strtod), Bits(value)) << text;
}

TEST(FormatShortest, Edges) {
  constexpr double kMax = std::numeric_limits<double>::max();
  constexpr double kMinNormal = std::numeric_limits<double>::min();
  constexpr double kMinSubnormal = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(Shortest(0.0), "0");
  EXPECT_EQ(Shortest(-0.0), "-0");
  EXPECT_EQ(Shortest(kMinSubnormal), "5e-324");
  EXPECT_EQ(Shortest(-kMinNormal), "-2.2250738585072014e-308");
  EXPECT_EQ(Shortest(kMax), "1.7976931348623157e+308");
  EXPECT_EQ(Shortest(0.1), "0.1");
  EXPECT_EQ(Shortest(0.07), "0.07");
  EXPECT_EQ(Shortest(3 * 0.1), "0.30000000000000004");  // not 0.3: a different double
  EXPECT_EQ(Shortest(2680), "2680");
  EXPECT_EQ(Shortest(1e6), "1e+06");  // shorter than 1000000
  EXPECT_EQ(Shortest(123456), "123456");
  EXPECT_EQ(Shortest(0.001), "0.001");  // a tie: fixed
  EXPECT_EQ(Shortest(0.0001), "1e-04");
  EXPECT_EQ(Shortest(0.00012), "0.00012");
  EXPECT_EQ(Shortest(-1.5e-7), "-1.5e-07");
  EXPECT_EQ(Shortest(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(Shortest(-std::numeric_limits<double>::infinity()), "-inf");
  for (const double v : {0.0,
                         -0.0,
                         kMinSubnormal,
                         -kMinSubnormal,
                         kMinNormal,
                         kMinNormal / 3,
                         std::nextafter(kMinNormal, 0.0),
                         kMax,
                         -kMax,
                         0x1p53,
                         0x1p53 + 2,
                         0x1p53 - 1,
                         -0x1p53,
                         0x1p60,
                         1e21,
                         1e22,
                         1e23,
                         123456789012345680000.0,
                         std::numeric_limits<double>::epsilon(),
                         std::numeric_limits<double>::quiet_NaN(),
                         -std::numeric_limits<double>::quiet_NaN()}) {
    ExpectRoundTrip(v);
  }
}

// Every power of ten and its neighbours, and numbers of every digit count around the places
// where std::to_chars switches between fixed and scientific notation.
TEST(FormatShortest, NotationSwitchesAndDigitCounts) {
  for (int k = -325; k <= 308; ++k) {
    const double p = std::pow(10.0, k);
    for (const double v :
         {p, std::nextafter(p, 0.0), std::nextafter(p, std::numeric_limits<double>::infinity()), -p,
          1.5 * p, 1.2345678901234567 * p, 9.999999999999998 * p}) {
      if (std::isfinite(v)) ExpectRoundTrip(v);
    }
  }
  for (int digits = 1; digits <= 17; ++digits) {
    const double significand = std::pow(10.0, digits - 1) + 7;
    for (int k = -30; k <= 30; ++k) ExpectRoundTrip(significand * std::pow(10.0, k));
  }
}

TEST(FormatShortest, RandomBitPatterns) {
  std::mt19937_64 rng(20261221);
  for (int i = 0; i < 400000; ++i) ExpectRoundTrip(FromBits(rng()));
  // Subnormals (exponent field 0), which random patterns hit once in 2048.
  for (int i = 0; i < 50000; ++i) {
    ExpectRoundTrip(FromBits(rng() & 0x800fffffffffffffULL));
  }
}

// What a time history holds: magnitudes a simulation produces, full precision or rounded, and
// the sample times of a 100 Hz run.
TEST(FormatShortest, RandomMagnitudesAndSampleTimes) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::uniform_int_distribution<int> exponent(-30, 30);
  for (int i = 0; i < 400000; ++i) {
    const double v = unit(rng) * std::pow(10.0, exponent(rng));
    ExpectRoundTrip(v);
    ExpectRoundTrip(std::round(v));
    ExpectRoundTrip(std::round(v * 1e3) / 1e3);
  }
  for (int k = 0; k < 100000; ++k) ExpectRoundTrip(k * 0.01);
}

TEST(FormatShortest, WritesNothingPastItsRoom) {
  std::mt19937_64 rng(3);
  std::vector<double> values = {-2.2250738585072014e-308, -1.2345678901234567e-5,
                                -1234567.8901234567, -0.0012345678901234567, -12345678901234567.0};
  for (int i = 0; i < 10000; ++i) values.push_back(FromBits(rng()));
  for (const double v : values) {
    char buffer[kShortestDoubleRoom + 16];
    std::memset(buffer, 'x', sizeof buffer);
    FormatShortest(buffer, v);
    for (std::size_t i = kShortestDoubleRoom; i < sizeof buffer; ++i) {
      ASSERT_EQ(buffer[i], 'x') << "byte " << i << " written for " << std::hexfloat << v;
    }
  }
}

}  // namespace
}  // namespace parasim
