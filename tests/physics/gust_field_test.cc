// Tests of server/physics/gust_field.cc: the grid is DrydenTurbulence's sequence in path length,
// the interpolation is C1, the field does not depend on the order of the queries, its statistics
// are Dryden's in space, and absurd inputs give zero or held values without crashing. Every field
// has a fixed seed, so the statistical checks are deterministic; their tolerances are several
// standard errors of the estimates (stated).
#include "physics/gust_field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "physics/dryden.h"

namespace parasim::physics {
namespace {

GustFieldParameters Moderate(std::uint64_t seed, double spacing_m) {
  GustFieldParameters p;
  p.dryden.wind_at_20ft_m_s = kModerateWindAt20Ft_m_s;
  p.dryden.exceedance = kModerateTurbulence;
  p.dryden.seed = seed;
  p.spacing_m = spacing_m;
  return p;
}

// gust_NED = (w, v, u) of the Dryden sample (header: u down, v east, w north).
Eigen::Vector3d ToNed(const Eigen::Vector3d& g_W) { return {g_W.z(), g_W.y(), g_W.x()}; }

// --- the grid ----------------------------------------------------------------------------------

TEST(GustField, GridPointsAreTheDrydenSequenceInPathLength) {
  // Low altitude (500 m above a 1000 m ground): the three components have different sigma and L,
  // so a wrong component mapping or pole would show. ds = 0.5 m is exact in binary, so s = k ds
  // falls on t = 0 and the field must equal the sample bit for bit.
  GustFieldParameters p = Moderate(17, 0.5);
  p.ground_altitude_m = 1000;
  GustField field(p);
  DrydenTurbulence reference(p.dryden, p.spacing_m);
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Vector3d g = field.GustNed(k * p.spacing_m, 1500);
    const Eigen::Vector3d expected = ToNed(reference.Next(500, 1.0));
    ASSERT_EQ(g, expected) << k;
  }
  EXPECT_EQ(field.samples_generated(), 5002u);  // the last interval needs two samples ahead
}

TEST(GustField, EachSampleTakesTheScalesOfTheQueryThatGeneratedIt) {
  // A descent through the blend band and the low-altitude model, queried at grid points while
  // marching: the query at s_j generates sample j + 2 (samples 0..2 on the first), so sample k is
  // made with the altitude of the query at s_{k-2}.
  GustFieldParameters p = Moderate(23, 1.0);
  GustField field(p);
  auto altitude = [](int j) { return 800.0 - 0.25 * j; };  // 800 m .. 50 m
  DrydenTurbulence reference(p.dryden, p.spacing_m);
  std::vector<Eigen::Vector3d> expected;
  for (int k = 0; k < 3002; ++k) {
    expected.push_back(ToNed(reference.Next(altitude(std::max(0, k - 2)), 1.0)));
  }
  for (int j = 0; j < 3000; ++j) ASSERT_EQ(field.GustNed(j, altitude(j)), expected[j]) << j;
}

TEST(GustField, UnitAirspeedGivesTheSpatialPole) {
  // The step factor of u over one sample is exp(-ds / L): with the same seed and dt = ds, a time
  // series at airspeed V and sample interval ds / V is the same sequence (the filters see V dt).
  GustFieldParameters p = Moderate(5, 2.0);
  GustField field(p);
  const double speed = 37.5;  // V * (ds / V) is ds to rounding
  DrydenTurbulence in_time(p.dryden, p.spacing_m / speed);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d g = field.GustNed(k * p.spacing_m, 3000);
    const Eigen::Vector3d expected = ToNed(in_time.Next(3000, speed));
    ASSERT_NEAR((g - expected).cwiseAbs().maxCoeff(), 0.0, 1e-12) << k;
  }
}

// --- smoothness --------------------------------------------------------------------------------

TEST(GustField, ValueAndDerivativeAreContinuousAcrossGridPoints) {
  // At each grid point the left and right limits of the value and of the derivative agree. For
  // comparison, linear interpolation would jump in slope by (g_{k+1} - 2 g_k + g_{k-1}) / ds,
  // typically sigma sqrt(2 ds / L) / ds ~ 0.1 1/s here and up to 0.7 1/s over these 400 points.
  // With e = 1e-9 m either side, the true differences are 2 e |g'| and 2 e |g''|, below 1e-8 for
  // |g'| and |g''| up to 5 (per m); tolerance 1e-6.
  const GustFieldParameters p = Moderate(31, 1.0);
  GustField field(p);
  const double altitude = 300;  // low altitude: L_w = 300 m, L_u about 460 m
  const double e = 1e-9;
  double largest_linear_kink = 0;
  for (int k = 1; k < 400; ++k) {
    const double s = k;
    const Eigen::Vector3d left = field.GustNed(s - e, altitude);
    const Eigen::Vector3d right = field.GustNed(s + e, altitude);
    EXPECT_LT((left - right).cwiseAbs().maxCoeff(), 1e-6) << k;
    const Eigen::Vector3d d_left = field.GustNedDerivative(s - e, altitude);
    const Eigen::Vector3d d_right = field.GustNedDerivative(s + e, altitude);
    EXPECT_LT((d_left - d_right).cwiseAbs().maxCoeff(), 1e-6) << k;
    // One-sided finite differences over h = 1e-5 m agree to h |g''| (< 5e-5) plus rounding
    // (1e-16 |g| / h ~ 1e-10); tolerance 1e-3, still far below a linear kink.
    const double h = 1e-5;
    const Eigen::Vector3d g = field.GustNed(s, altitude);
    const Eigen::Vector3d fd_left = (g - field.GustNed(s - h, altitude)) / h;
    const Eigen::Vector3d fd_right = (field.GustNed(s + h, altitude) - g) / h;
    EXPECT_LT((fd_left - fd_right).cwiseAbs().maxCoeff(), 1e-3) << k;
    const Eigen::Vector3d linear_kink =
        field.GustNed(s + 1, altitude) - 2 * g + field.GustNed(s - 1, altitude);
    largest_linear_kink = std::max(largest_linear_kink, linear_kink.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(largest_linear_kink, 0.1);  // the checks above would catch a kink of this size
}

TEST(GustField, DerivativeMatchesFiniteDifferencesInsideIntervals) {
  // Central differences over h = 1e-4 m: truncation h^2 / 6 |g'''| (constant on each cubic, of
  // order 10 per m^3 at most here) ~ 2e-8; rounding ~ 1e-16 |g| / h ~ 1e-12. Tolerance 1e-6.
  const GustFieldParameters p = Moderate(37, 1.0);
  GustField field(p);
  const double altitude = 2500;
  const double h = 1e-4;
  double largest = 0;
  for (int i = 0; i < 2000; ++i) {
    const double s = 0.01 + 0.2373 * i;  // all positions within the intervals, interval 0 included
    const Eigen::Vector3d fd =
        (field.GustNed(s + h, altitude) - field.GustNed(s - h, altitude)) / (2 * h);
    const Eigen::Vector3d d = field.GustNedDerivative(s, altitude);
    EXPECT_LT((fd - d).cwiseAbs().maxCoeff(), 1e-6) << s;
    largest = std::max(largest, d.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(largest, 1e-3);  // not trivially zero
}

// --- reproducibility ---------------------------------------------------------------------------

TEST(GustField, AtAFixedAltitudeTheFieldDoesNotDependOnTheQueryOrder) {
  const GustFieldParameters p = Moderate(41, 1.0);
  const double altitude = 4000;
  std::vector<double> points;
  for (int i = 0; i < 3000; ++i) points.push_back(0.37 * i);

  GustField marching(p);
  std::vector<Eigen::Vector3d> values, rates;
  for (double s : points) {
    values.push_back(marching.GustNed(s, altitude));
    rates.push_back(marching.GustNedDerivative(s, altitude));
  }

  GustField far_first(p);
  far_first.GustNed(points.back() + 50, altitude);  // generates the whole grid at once
  for (std::size_t i = points.size(); i-- > 0;) {   // then backwards
    ASSERT_EQ(far_first.GustNed(points[i], altitude), values[i]) << i;
    ASSERT_EQ(far_first.GustNedDerivative(points[i], altitude), rates[i]) << i;
  }

  GustField scattered(p);
  for (std::size_t j = 0; j < points.size(); ++j) {
    const std::size_t i = (j * 1237) % points.size();  // 1237 is prime to 3000: a permutation
    ASSERT_EQ(scattered.GustNed(points[i], altitude), values[i]) << i;
  }
}

TEST(GustField, RevisitingAPathLengthGivesTheSameGustWhateverTheAltitude) {
  // A retried step: the integrator comes back to s with a different trial state. The altitude is
  // used only for samples not yet generated, so the gust there is unchanged.
  GustField field(Moderate(43, 1.0));
  const Eigen::Vector3d first = field.GustNed(120.3, 900);
  const Eigen::Vector3d first_rate = field.GustNedDerivative(120.3, 900);
  const std::size_t generated = field.samples_generated();
  EXPECT_EQ(field.GustNed(120.3, 20), first);
  EXPECT_EQ(field.GustNedDerivative(120.3, 5000), first_rate);
  EXPECT_EQ(field.samples_generated(), generated);
}

TEST(GustField, CopiesContinueTheSameRealisation) {
  GustField a(Moderate(47, 1.0));
  a.GustNed(10, 3000);
  GustField b = a;
  EXPECT_EQ(a.GustNed(500.5, 3000), b.GustNed(500.5, 3000));
}

// A checkpoint carries a field over as its state: a field of the same parameters given that
// state continues it bit for bit, wherever the queries go and whatever altitudes they pass
// (the samples it had were made at other altitudes than the new ones would be).
TEST(GustField, AFieldGivenAnothersStateContinuesItExactly) {
  GustField a(Moderate(53, 1.0));
  for (int k = 0; k < 700; ++k) a.GustNed(k * 1.37, 3000 - 4.0 * k);
  const GustField::State state = a.state();
  EXPECT_EQ(state.samples.size(), a.samples_generated());
  GustField b(Moderate(53, 1.0));
  b.GustNed(5000, 100);  // whatever b did before is replaced
  b.set_state(state);
  EXPECT_EQ(b.samples_generated(), a.samples_generated());
  for (int k = 0; k < 2000; ++k) {
    const double s = 900 + k * 2.71, h = 200 + 0.5 * k;
    ASSERT_EQ(a.GustNed(s, h), b.GustNed(s, h)) << k;
    ASSERT_EQ(a.GustNedDerivative(s, h), b.GustNedDerivative(s, h)) << k;
  }
  // ... and a field made afresh does not: the state is what carries the realisation over.
  GustField fresh(Moderate(53, 1.0));
  EXPECT_NE(fresh.GustNed(2000, 300), b.GustNed(2000, 300));
}

TEST(GustField, DifferentSeedsGiveDifferentFields) {
  GustField a(Moderate(1, 1.0)), b(Moderate(2, 1.0));
  int equal = 0;
  for (int k = 0; k < 10000; ++k) {
    const Eigen::Vector3d ga = a.GustNed(k, 3000), gb = b.GustNed(k, 3000);
    for (int i = 0; i < 3; ++i) equal += ga(i) == gb(i);
  }
  EXPECT_EQ(equal, 0);
}

// --- statistics --------------------------------------------------------------------------------

// Sample standard deviation (about the known zero mean) and autocorrelation at `lag` samples.
double Rms(const std::vector<double>& x) {
  double sum = 0;
  for (double value : x) sum += value * value;
  return std::sqrt(sum / static_cast<double>(x.size()));
}

double Autocorrelation(const std::vector<double>& x, std::size_t lag) {
  double sum = 0;
  for (std::size_t i = 0; i + lag < x.size(); ++i) sum += x[i] * x[i + lag];
  const double rms = Rms(x);
  return sum / static_cast<double>(x.size() - lag) / (rms * rms);
}

TEST(GustField, SpatialStatisticsAreDrydens) {
  // 3000 m above ground (above 2000 ft): L = 1750 ft = 533.4 m for all three components, sigma
  // given. The field is read between the grid points (s = (i + 0.37) ds), as the integrator sees
  // it; the spline changes the variance by O(ds / L) = 0.2 %.
  // Path S = 2000 L (1.07e6 samples at ds = 1 m). Standard errors of the estimates over S:
  //   sample variance, relative: sqrt((2 / S) integral rho^2 dxi): sqrt(2 L / S) = 3.2 % for u
  //     (integral = L) and sqrt(1.25 L / S) = 2.5 % for v, w (integral = 0.625 L); half that for
  //     the standard deviation: 1.6 % and 1.25 %. Tolerance 6 % (about four of them).
  //   correlation at lag L (Bartlett's formula): sqrt(0.59 L / S) = 0.017 for u,
  //     sqrt(0.48 L / S) = 0.016 for v, w. Tolerance 0.07 (about four of them).
  // (Over 200 L the correlation's standard error would be 0.055: too coarse to test the form.)
  GustFieldParameters p = Moderate(53, 1.0);
  p.dryden.high_altitude_sigma_m_s = 2.0;
  GustField field(p);
  const double altitude = 3000;
  const DrydenScales scales = DrydenScalesAt(altitude, p.dryden);
  ASSERT_NEAR(scales.length_m(0), 533.4, 1e-9);
  const double length = scales.length_m(0);
  const auto n = static_cast<std::size_t>(2000 * length / p.spacing_m);
  std::vector<double> north(n), east(n), down(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d g =
        field.GustNed((static_cast<double>(i) + 0.37) * p.spacing_m, altitude);
    north[i] = g.x();
    east[i] = g.y();
    down[i] = g.z();
  }
  EXPECT_NEAR(Rms(down) / 2.0, 1.0, 0.06);
  EXPECT_NEAR(Rms(east) / 2.0, 1.0, 0.06);
  EXPECT_NEAR(Rms(north) / 2.0, 1.0, 0.06);

  const auto lag = static_cast<std::size_t>(std::lround(length / p.spacing_m));  // 533 m
  const double xi = static_cast<double>(lag) * p.spacing_m;
  // Spatial forms: dryden.h's temporal ones at V = 1 m/s with tau read as metres.
  const double longitudinal = DrydenCorrelationLongitudinal(xi, length, 1.0);  // ~ exp(-1)
  const double transverse = DrydenCorrelationTransverse(xi, length, 1.0);      // ~ exp(-1) / 2
  EXPECT_NEAR(longitudinal, std::exp(-1.0), 1e-3);
  EXPECT_NEAR(transverse, 0.5 * std::exp(-1.0), 1e-3);
  EXPECT_NEAR(Autocorrelation(down, lag), longitudinal, 0.07);  // u is along the (vertical) path
  EXPECT_NEAR(Autocorrelation(east, lag), transverse, 0.07);
  EXPECT_NEAR(Autocorrelation(north, lag), transverse, 0.07);
}

// --- degenerate and absurd inputs --------------------------------------------------------------

TEST(GustField, ZeroIntensityScaleIsCalm) {
  GustFieldParameters p = Moderate(59, 1.0);
  p.dryden.intensity_scale = 0;
  GustField field(p);
  for (int i = 0; i < 1000; ++i) {
    const double s = 0.731 * i;
    const double altitude = 3000 - 2.9 * i;  // both models and the blend band
    EXPECT_EQ(field.GustNed(s, altitude), Eigen::Vector3d::Zero()) << i;
    EXPECT_EQ(field.GustNedDerivative(s, altitude), Eigen::Vector3d::Zero()) << i;
  }
}

TEST(GustField, NonFinitePathGivesZeroAndGeneratesNothing) {
  GustField field(Moderate(61, 1.0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double s : {nan, inf, -inf}) {
    EXPECT_EQ(field.GustNed(s, 1000), Eigen::Vector3d::Zero()) << s;
    EXPECT_EQ(field.GustNedDerivative(s, 1000), Eigen::Vector3d::Zero()) << s;
  }
  EXPECT_EQ(field.samples_generated(), 0u);
  EXPECT_EQ(field.invalid_queries(), 6u);
  // A non-finite altitude is harmless where no sample is due, and answered with zero where one is.
  const Eigen::Vector3d g = field.GustNed(10.5, 1000);
  EXPECT_EQ(field.GustNed(10.5, nan), g);
  EXPECT_EQ(field.GustNed(500, nan), Eigen::Vector3d::Zero());
  EXPECT_EQ(field.samples_generated(), 13u);
  EXPECT_EQ(field.invalid_queries(), 7u);
}

TEST(GustField, NegativePathIsHeldAtTheStart) {
  GustField field(Moderate(67, 1.0));
  const Eigen::Vector3d start = field.GustNed(0, 2000);
  EXPECT_EQ(field.GustNed(-3.5, 2000), start);
  EXPECT_EQ(field.GustNedDerivative(-3.5, 2000), Eigen::Vector3d::Zero());
  EXPECT_EQ(field.invalid_queries(), 0u);
}

TEST(GustField, PathBeyondTheCapacityIsClampedNotAllocated) {
  // A wild trial state (1e12 m of path) fills the grid to its capacity, no further, and is held at
  // the grid's last usable point.
  const GustFieldParameters p = Moderate(71, 1.0);
  GustField field(p);
  const Eigen::Vector3d far = field.GustNed(1e12, 3000);
  EXPECT_TRUE(far.allFinite());
  EXPECT_EQ(field.samples_generated(), GustField::kMaxSamples);
  EXPECT_EQ(field.clamped_queries(), 1u);
  const double last = static_cast<double>(GustField::kMaxSamples - 3) * p.spacing_m;
  EXPECT_EQ(field.GustNed(last, 3000), far);
  EXPECT_EQ(field.GustNed(1e300, 3000), far);
  EXPECT_EQ(field.GustNedDerivative(1e12, 3000), Eigen::Vector3d::Zero());
  EXPECT_EQ(field.samples_generated(), GustField::kMaxSamples);
  EXPECT_EQ(field.clamped_queries(), 3u);
}

}  // namespace
}  // namespace parasim::physics
