// Tests of server/physics/dryden.cc: the random streams, the handbook's scales in SI, and the
// statistics of long realisations against the Dryden forms (variance, power spectral density by
// Welch's method, autocorrelation). Every realisation has a fixed seed, so the statistical checks
// are deterministic; their tolerances are several standard errors of the estimates (stated).
#include "physics/dryden.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <vector>

namespace parasim::physics {
namespace {

constexpr double kPi = 3.14159265358979323846;

// --- helpers -----------------------------------------------------------------------------------

struct Realisation {
  std::vector<double> u, v, w;
};

Realisation Generate(const DrydenParameters& params, double dt_s, std::size_t n, double height_m,
                     double airspeed_m_s) {
  DrydenTurbulence turbulence(params, dt_s);
  Realisation r;
  r.u.reserve(n);
  r.v.reserve(n);
  r.w.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d g = turbulence.Next(height_m, airspeed_m_s);
    r.u.push_back(g.x());
    r.v.push_back(g.y());
    r.w.push_back(g.z());
  }
  return r;
}

double Variance(const std::vector<double>& x) {  // about the known zero mean
  double sum = 0;
  for (double value : x) sum += value * value;
  return sum / static_cast<double>(x.size());
}

// In-place iterative radix-2 FFT, X_k = sum_n x_n exp(-2 pi i k n / N); N a power of two.
void Fft(std::vector<std::complex<double>>* data) {
  std::vector<std::complex<double>>& a = *data;
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    for (std::size_t k = 0; k < len / 2; ++k) {
      const std::complex<double> w =
          std::polar(1.0, -2.0 * kPi * static_cast<double>(k) / static_cast<double>(len));
      for (std::size_t i = k; i < n; i += len) {
        const std::complex<double> t = w * a[i + len / 2];
        a[i + len / 2] = a[i] - t;
        a[i] += t;
      }
    }
  }
}

// Welch's estimate of the one-sided PSD in (unit)^2 per rad/s at omega_k = 2 pi k / (m dt),
// k = 0..m/2: periodic Hann segments of m samples overlapping by half, averaged;
// Phi_k = dt |X_k|^2 / (pi sum w^2) (so that sum_k Phi_k d_omega = the variance).
std::vector<double> WelchPsd(const std::vector<double>& x, double dt_s, std::size_t m) {
  std::vector<double> window(m);
  double window_power = 0;
  for (std::size_t i = 0; i < m; ++i) {
    window[i] = 0.5 * (1.0 - std::cos(2.0 * kPi * static_cast<double>(i) / static_cast<double>(m)));
    window_power += window[i] * window[i];
  }
  std::vector<double> psd(m / 2 + 1, 0.0);
  std::vector<std::complex<double>> buffer(m);
  int segments = 0;
  for (std::size_t start = 0; start + m <= x.size(); start += m / 2, ++segments) {
    for (std::size_t i = 0; i < m; ++i) buffer[i] = window[i] * x[start + i];
    Fft(&buffer);
    for (std::size_t k = 0; k <= m / 2; ++k) psd[k] += std::norm(buffer[k]);
  }
  for (double& p : psd) p *= dt_s / (kPi * window_power * segments);
  return psd;
}

double Autocorrelation(const std::vector<double>& x, std::size_t lag) {
  double sum = 0;
  for (std::size_t i = 0; i + lag < x.size(); ++i) sum += x[i] * x[i + lag];
  return sum / static_cast<double>(x.size() - lag) / Variance(x);
}

DrydenParameters Moderate(std::uint64_t seed) {
  DrydenParameters p;
  p.wind_at_20ft_m_s = kModerateWindAt20Ft_m_s;
  p.exceedance = kModerateTurbulence;
  p.seed = seed;
  return p;
}

// --- random streams ----------------------------------------------------------------------------

TEST(Xoshiro256StarStar, MatchesTheReferenceAlgorithm) {
  // Golden values from an independent transcription of the authors' reference C code
  // (splitmix64 seeding, then xoshiro256** 1.0): the integer stream is the same everywhere.
  Xoshiro256StarStar a(42);
  EXPECT_EQ(a.NextU64(), 0x15780b2e0c2ec716ULL);
  EXPECT_EQ(a.NextU64(), 0x6104d9866d113a7eULL);
  EXPECT_EQ(a.NextU64(), 0xae17533239e499a1ULL);
  EXPECT_EQ(a.NextU64(), 0xecb8ad4703b360a1ULL);
  Xoshiro256StarStar b(0);
  EXPECT_EQ(b.NextU64(), 0x99ec5f36cb75f2b4ULL);
  EXPECT_EQ(b.NextU64(), 0xbf6e1f784956452aULL);
}

TEST(Xoshiro256StarStar, UniformIsInTheUnitInterval) {
  Xoshiro256StarStar g(7);
  double sum = 0;
  constexpr int kN = 1 << 20;
  for (int i = 0; i < kN; ++i) {
    const double u = g.NextUniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / kN, 0.5, 0.002);  // standard error 1/sqrt(12 N) = 2.8e-4
}

TEST(NormalGenerator, HasTheMomentsOfAStandardNormal) {
  NormalGenerator g(2024);
  constexpr int kN = 1 << 21;
  double m1 = 0, m2 = 0, m4 = 0;
  for (int i = 0; i < kN; ++i) {
    const double x = g.Next();
    m1 += x;
    m2 += x * x;
    m4 += x * x * x * x;
  }
  m1 /= kN;
  m2 /= kN;
  m4 /= kN;
  // Standard errors: mean 1/sqrt(N) = 7e-4, variance sqrt(2/N) = 1e-3, fourth moment
  // sqrt(96/N) = 7e-3; tolerances about five of them.
  EXPECT_NEAR(m1, 0.0, 0.004);
  EXPECT_NEAR(m2, 1.0, 0.005);
  EXPECT_NEAR(m4, 3.0, 0.035);
}

// --- scales ------------------------------------------------------------------------------------

TEST(DrydenScales, LowAltitudeFormulasInSi) {
  DrydenParameters p;
  p.wind_at_20ft_m_s = 10.0;
  const double h_ft = 500;
  const DrydenScales s = DrydenScalesAt(h_ft * kFoot_m, p);
  const double c = 0.177 + 0.000823 * h_ft;  // [8785C] figs. 10, 11, in feet
  EXPECT_NEAR(s.length_m(0), h_ft / std::pow(c, 1.2) * 0.3048, 1e-9);
  EXPECT_NEAR(s.length_m(1), s.length_m(0), 1e-12);
  EXPECT_NEAR(s.length_m(2), 152.4, 1e-9);  // L_w = h
  EXPECT_NEAR(s.sigma_m_s(2), 1.0, 1e-12);  // sigma_w = 0.1 W_20
  EXPECT_NEAR(s.sigma_m_s(0), 1.0 / std::pow(c, 0.4), 1e-12);
  EXPECT_NEAR(s.sigma_m_s(1), s.sigma_m_s(0), 1e-12);
  // At 1000 ft, 0.177 + 0.823 = 1: every L is 1000 ft and every sigma 0.1 W_20.
  const DrydenScales top = DrydenScalesAt(304.8, p);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(top.length_m(i), 304.8, 1e-9) << i;
    EXPECT_NEAR(top.sigma_m_s(i), 1.0, 1e-12) << i;
  }
}

TEST(DrydenScales, HighAltitudeFromTheExceedanceTable) {
  DrydenParameters p;
  p.exceedance = kLightTurbulence;
  const DrydenScales s = DrydenScalesAt(7500 * kFoot_m, p);  // a row of [8785C] fig. 7
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.sigma_m_s(i), 6.7 * 0.3048, 1e-12) << i;
    EXPECT_NEAR(s.length_m(i), 1750 * 0.3048, 1e-9) << i;  // 533.4 m
  }
  // Between rows 15000 ft (4.6 ft/s) and 25000 ft (2.7 ft/s), linear in height.
  EXPECT_NEAR(HighAltitudeSigma(20000 * kFoot_m, kLightTurbulence), 3.65 * 0.3048, 1e-12);
  EXPECT_NEAR(HighAltitudeSigma(20000 * kFoot_m, kSevereTurbulence), 21.05 * 0.3048, 1e-12);
  // Held beyond 80000 ft.
  EXPECT_NEAR(HighAltitudeSigma(30000, kSevereTurbulence), 5.1 * 0.3048, 1e-12);
  EXPECT_EQ(HighAltitudeSigma(30000, kLightTurbulence), 0.0);
  // A given intensity replaces the table.
  p.high_altitude_sigma_m_s = 2.5;
  EXPECT_EQ(DrydenScalesAt(5000, p).sigma_m_s, Eigen::Vector3d::Constant(2.5));
}

TEST(DrydenScales, LinearBetween1000And2000Feet) {
  DrydenParameters p;
  p.wind_at_20ft_m_s = 10.0;
  p.exceedance = kModerateTurbulence;
  const DrydenScales low = DrydenScalesAt(1000 * kFoot_m, p);
  const DrydenScales high = DrydenScalesAt(2000 * kFoot_m, p);
  const DrydenScales mid = DrydenScalesAt(1250 * kFoot_m, p);
  // At 2000 ft the table is between 1750 ft (9.6 ft/s) and 3750 ft (10.6 ft/s).
  EXPECT_NEAR(high.sigma_m_s(0), (9.6 + 0.125 * 1.0) * 0.3048, 1e-12);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mid.sigma_m_s(i), 0.75 * low.sigma_m_s(i) + 0.25 * high.sigma_m_s(i), 1e-12);
    EXPECT_NEAR(mid.length_m(i), 0.75 * low.length_m(i) + 0.25 * high.length_m(i), 1e-9);
  }
}

TEST(DrydenScales, HeldAtTheTenFootValuesBelowTenFeet) {
  const DrydenParameters p;
  const DrydenScales ten = DrydenScalesAt(10 * kFoot_m, p);
  for (double h : {0.0, 1.0, -3.0}) {
    const DrydenScales s = DrydenScalesAt(h, p);
    EXPECT_EQ(s.sigma_m_s, ten.sigma_m_s) << h;
    EXPECT_EQ(s.length_m, ten.length_m) << h;
  }
  EXPECT_NEAR(ten.length_m(2), 3.048, 1e-12);
}

TEST(DrydenScales, IntensityScaleMultipliesTheIntensitiesOnly) {
  DrydenParameters p;
  const DrydenScales one = DrydenScalesAt(100, p);
  p.intensity_scale = 2.0;
  const DrydenScales two = DrydenScalesAt(100, p);
  EXPECT_EQ(two.sigma_m_s, 2.0 * one.sigma_m_s);
  EXPECT_EQ(two.length_m, one.length_m);
}

TEST(DrydenPsd, IntegratesToTheVariance) {
  // integral_0^inf Phi d omega = sigma^2, with omega = (V/L) tan(theta) and the midpoint rule.
  const double sigma = 1.7, length = 300, speed = 40;
  double long_sum = 0, trans_sum = 0;
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) {
    const double theta = (i + 0.5) * (kPi / 2) / kN;
    const double omega = speed / length * std::tan(theta);
    const double jacobian = speed / length / std::pow(std::cos(theta), 2) * (kPi / 2) / kN;
    long_sum += DrydenPsdLongitudinal(omega, sigma, length, speed) * jacobian;
    trans_sum += DrydenPsdTransverse(omega, sigma, length, speed) * jacobian;
  }
  EXPECT_NEAR(long_sum, sigma * sigma, 1e-6);
  EXPECT_NEAR(trans_sum, sigma * sigma, 1e-6);
}

// --- realisations ------------------------------------------------------------------------------

// The generators' state, read and set: a stream continues exactly, the normal deviate kept for
// the next call included.
TEST(DrydenTurbulence, ARealisationGivenAnothersStateContinuesIt) {
  DrydenParameters p;
  p.seed = 99;
  DrydenTurbulence a(p, 0.02);
  for (int i = 0; i < 333; ++i) a.Next(400 + i, 60);  // some way into the stream
  DrydenTurbulence b(p, 0.02);
  b.set_state(a.state());
  EXPECT_EQ(b.samples(), a.samples());
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.Next(900 - 0.5 * i, 55), b.Next(900 - 0.5 * i, 55));
  NormalGenerator n(5), m(6);
  n.Next();  // its spare is now set
  m.set_state(n.state());
  for (int i = 0; i < 101; ++i) ASSERT_EQ(n.Next(), m.Next());
}

TEST(DrydenTurbulence, SameSeedGivesABitIdenticalSequence) {
  DrydenTurbulence a(Moderate(99), 0.01), b(Moderate(99), 0.01);
  for (int i = 0; i < 20000; ++i) {
    const double h = 3000.0 - 0.1 * i;  // through the blend band and into the low model
    const double speed = 30.0 + 1e-3 * i;
    const Eigen::Vector3d ga = a.Next(h, speed), gb = b.Next(h, speed);
    ASSERT_EQ(ga.x(), gb.x()) << i;
    ASSERT_EQ(ga.y(), gb.y()) << i;
    ASSERT_EQ(ga.z(), gb.z()) << i;
  }
  EXPECT_EQ(a.samples(), 20000);
  // A copy continues the same realisation.
  DrydenTurbulence c = a;
  EXPECT_EQ(a.Next(100, 20), c.Next(100, 20));
}

TEST(DrydenTurbulence, DifferentSeedsGiveDifferentSequences) {
  DrydenTurbulence a(Moderate(1), 0.01), b(Moderate(2), 0.01);
  int equal = 0;
  double correlation = 0;
  constexpr int kN = 100000;
  for (int i = 0; i < kN; ++i) {
    const Eigen::Vector3d ga = a.Next(500, 20), gb = b.Next(500, 20);
    equal += ga.x() == gb.x();
    correlation += ga.x() * gb.x();
  }
  EXPECT_EQ(equal, 0);
  EXPECT_GT(std::abs(correlation), 0.0);
}

TEST(DrydenTurbulence, SampleVarianceIsSigmaSquared) {
  // Relative standard error of a sample variance: sqrt(2 sum_k rho_k^2 / N), about
  // sqrt(2 L / (V dt N)) for u: 0.9 % (high, L/(V dt) = 80) and 1.0 % (low, 105) here;
  // the 5 % tolerance is five of them.
  struct Case {
    double height_m, speed_m_s, dt_s;
  };
  for (const Case c : {Case{5000, 53.34, 0.125}, Case{100, 50, 0.05}}) {
    const DrydenParameters p = Moderate(11);
    const DrydenScales s = DrydenScalesAt(c.height_m, p);
    const Realisation r = Generate(p, c.dt_s, std::size_t{1} << 21, c.height_m, c.speed_m_s);
    EXPECT_NEAR(Variance(r.u) / (s.sigma_m_s(0) * s.sigma_m_s(0)), 1.0, 0.05) << c.height_m;
    EXPECT_NEAR(Variance(r.v) / (s.sigma_m_s(1) * s.sigma_m_s(1)), 1.0, 0.05) << c.height_m;
    EXPECT_NEAR(Variance(r.w) / (s.sigma_m_s(2) * s.sigma_m_s(2)), 1.0, 0.05) << c.height_m;
  }
}

TEST(DrydenTurbulence, PowerSpectralDensityIsDrydens) {
  // High altitude (L = 533.4 m for all three) at V = 53.34 m/s: V/L = 0.1 rad/s. The band
  // 0.1 V/L .. 10 V/L = 0.01 .. 1 rad/s in octaves. Sampling at 8 Hz puts the Nyquist frequency
  // at 25 rad/s, so aliasing adds < 0.2 % at 1 rad/s. Welch: 16384-sample (2048 s) Hann segments,
  // bins 0.0031 rad/s apart, 255 half-overlapping segments of 2^21 samples: the lowest octave
  // holds 3 bins, relative standard error about 5 %; higher octaves 2 % and below.
  // Tolerance: each octave's mean estimate within 20 % of the mean Dryden PSD over its bins.
  const DrydenParameters p = Moderate(5);
  const double height = 5000, speed = 53.34, dt = 0.125;
  const std::size_t m = 16384;
  const DrydenScales s = DrydenScalesAt(height, p);
  const double length = s.length_m(0);
  const Realisation r = Generate(p, dt, std::size_t{1} << 21, height, speed);
  const std::vector<double> psd[3] = {WelchPsd(r.u, dt, m), WelchPsd(r.v, dt, m),
                                      WelchPsd(r.w, dt, m)};
  const double d_omega = 2 * kPi / (static_cast<double>(m) * dt);
  const double lo = 0.1 * speed / length, hi = 10 * speed / length;
  for (int component = 0; component < 3; ++component) {
    for (double band_lo = lo; band_lo < hi; band_lo *= 2) {
      const double band_hi = std::min(2 * band_lo, hi);
      double estimate = 0, expected = 0;
      int bins = 0;
      for (std::size_t k = 1; k < psd[component].size(); ++k) {
        const double omega = static_cast<double>(k) * d_omega;
        if (omega < band_lo || omega >= band_hi) continue;
        estimate += psd[component][k];
        expected += component == 0
                        ? DrydenPsdLongitudinal(omega, s.sigma_m_s(0), length, speed)
                        : DrydenPsdTransverse(omega, s.sigma_m_s(component), length, speed);
        ++bins;
      }
      ASSERT_GT(bins, 0);
      EXPECT_NEAR(estimate / expected, 1.0, 0.20) << "component " << component << ", octave from "
                                                  << band_lo << " rad/s, " << bins << " bins";
    }
  }
}

TEST(DrydenTurbulence, AutocorrelationIsDrydens) {
  // rho_u(tau) = exp(-V tau / L_u); rho_v = rho_w = exp(-xi) (1 - xi/2). Standard error of an
  // estimated correlation over T = 2.6e5 s = 26000 L/V: about sqrt(L / (V T)) = 0.006;
  // tolerance 0.03.
  const DrydenParameters p = Moderate(8);
  const double height = 5000, speed = 53.34, dt = 0.125;
  const DrydenScales s = DrydenScalesAt(height, p);
  const Realisation r = Generate(p, dt, std::size_t{1} << 21, height, speed);
  const double t_scale = s.length_m(0) / speed;  // 10 s
  for (double tau_over_t : {0.25, 0.5, 1.0, 2.0, 3.0}) {
    const double tau = tau_over_t * t_scale;
    const auto lag = static_cast<std::size_t>(std::lround(tau / dt));
    EXPECT_NEAR(Autocorrelation(r.u, lag), DrydenCorrelationLongitudinal(tau, s.length_m(0), speed),
                0.03)
        << tau;
    EXPECT_NEAR(Autocorrelation(r.v, lag), DrydenCorrelationTransverse(tau, s.length_m(1), speed),
                0.03)
        << tau;
    EXPECT_NEAR(Autocorrelation(r.w, lag), DrydenCorrelationTransverse(tau, s.length_m(2), speed),
                0.03)
        << tau;
  }
}

TEST(DrydenTurbulence, UnitVarianceWhileHeightAndAirspeedChange) {
  // The filters' state covariance does not depend on V / L, so gust / sigma(h) keeps unit
  // variance through a descent across both models and the blend band, with changing airspeed.
  // Time 2e5 s, correlation times of 1 to 25 s: standard error below 1.5 %; tolerance 6 %.
  const DrydenParameters p = Moderate(21);
  DrydenTurbulence turbulence(p, 0.05);
  constexpr int kN = 4000000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < kN; ++i) {
    const double phase = static_cast<double>(i) / kN;
    const double h = 50 + 1200 * (1 + std::cos(2 * kPi * 8 * phase));  // 50 .. 2450 m
    const double speed = 25 + 15 * std::sin(2 * kPi * 13 * phase);
    const Eigen::Vector3d g = turbulence.Next(h, speed);
    const Eigen::Vector3d sigma = DrydenScalesAt(h, p).sigma_m_s;
    sum += g.cwiseQuotient(sigma).cwiseAbs2();
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sum(i) / kN, 1.0, 0.06) << i;
}

TEST(DrydenTurbulence, VeryShortStepsStayStationary) {
  // dt = 1e-4 s, V / L = 0.01 /s: a dt = 1e-6, where the step noise covariance (~ b^3) would be
  // lost to cancellation without the series form; the gusts move by O(sqrt(b)) per step.
  const DrydenParameters p = Moderate(3);
  DrydenTurbulence turbulence(p, 1e-4);
  Eigen::Vector3d previous = turbulence.Next(5000, 5.334);
  const double sigma = DrydenScalesAt(5000, p).sigma_m_s(0);
  double max_step = 0;
  for (int i = 0; i < 100000; ++i) {
    const Eigen::Vector3d g = turbulence.Next(5000, 5.334);
    ASSERT_TRUE(g.allFinite()) << i;
    max_step = std::max(max_step, (g - previous).cwiseAbs().maxCoeff());
    previous = g;
  }
  EXPECT_LT(max_step, 10 * sigma * std::sqrt(2e-6));
  EXPECT_GT(max_step, 0.0);
}

TEST(DrydenTurbulence, ZeroIntensityIsCalmAndZeroAirspeedFreezesTheField) {
  DrydenParameters p = Moderate(4);
  p.intensity_scale = 0;
  DrydenTurbulence calm(p, 0.01);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(calm.Next(800, 30), Eigen::Vector3d::Zero());
  DrydenTurbulence frozen(Moderate(4), 0.01);
  const Eigen::Vector3d first = frozen.Next(5000, 30);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(frozen.Next(5000, 0.0), first);
}

TEST(MeanWindToEarth, RotatesByTheWindHeading) {
  const Eigen::Vector3d gust(1, 2, 3);
  EXPECT_EQ(MeanWindToEarth(gust, Eigen::Vector3d::Zero()), gust);  // calm: x_W north
  const Eigen::Vector3d east = MeanWindToEarth(gust, Eigen::Vector3d(0, 7, 0));
  EXPECT_NEAR(east.x(), -2, 1e-15);  // y_W (right of an eastward wind) is south
  EXPECT_NEAR(east.y(), 1, 1e-15);
  EXPECT_EQ(east.z(), 3);
  const Eigen::Vector3d ne = MeanWindToEarth(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(5, 5, 1));
  EXPECT_NEAR(ne.x(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(ne.y(), std::sqrt(0.5), 1e-15);
}

TEST(DrydenTurbulenceDeathTest, AbortsOnBadParameters) {
  EXPECT_DEATH(DrydenTurbulence(DrydenParameters{}, 0.0), "dt_s");
  DrydenParameters p;
  p.intensity_scale = -1;
  EXPECT_DEATH(DrydenTurbulence(p, 0.01), "intensity_scale");
  DrydenTurbulence t(DrydenParameters{}, 0.01);
  EXPECT_DEATH(t.Next(100, -1), "airspeed");
}

}  // namespace
}  // namespace parasim::physics
