// Dryden turbulence ([8785C] 3.7, [1797] 4.9): scales versus height, exact discrete filters.
#include "physics/dryden.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace parasim::physics {
namespace {

// Broken invariants abort (STYLE.md, error tier 1): the loaders validate user input first.
void Demand(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "parasim: dryden: invariant violated: %s\n", what);
    std::abort();
  }
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kSqrt3 = 1.7320508075688772935;
constexpr double kSqrtHalf = 0.70710678118654752440;

// [8785C] figure 7 (p. 49): sigma in ft/s versus altitude in ft, one row per probability of
// exceedance, in the order of ExceedanceProbability.
constexpr int kTableColumns = 12;
constexpr std::array<double, kTableColumns> kTableAltitude_ft = {
    500, 1750, 3750, 7500, 15000, 25000, 35000, 45000, 55000, 65000, 75000, 80000};
constexpr std::array<std::array<double, kTableColumns>, 7> kTableSigma_ft_s = {{
    {3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0},
    {8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0},
    {11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1},
    {15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1},
    {18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2},
}};

constexpr double kLowLimit_ft = 1000;   // top of the low-altitude model
constexpr double kHighLimit_ft = 2000;  // bottom of the medium/high-altitude model
constexpr double kGroundLimit_ft = 10;  // the low-altitude model's lower limit
constexpr double kHighScale_ft = 1750;  // [8785C] 3.7.2.1

// Low-altitude model at h_ft (10..1000 ft): scale lengths in ft, intensities in sigma_w's unit.
void LowAltitude(double h_ft, double sigma_w, Eigen::Vector3d* sigma, Eigen::Vector3d* length_ft) {
  const double c = 0.177 + 0.000823 * h_ft;  // [8785C] figs. 10, 11
  const double l_uv = h_ft / std::pow(c, 1.2);
  const double s_uv = sigma_w / std::pow(c, 0.4);
  *sigma = {s_uv, s_uv, sigma_w};
  *length_ft = {l_uv, l_uv, h_ft};
}

double HighSigma(double height_m, const DrydenParameters& p) {
  return p.high_altitude_sigma_m_s ? *p.high_altitude_sigma_m_s
                                   : HighAltitudeSigma(height_m, p.exceedance);
}

// gamma(m, x) = integral_0^x t^(m-1) e^-t dt for m = 1, 2, 3, accurate to rounding for all x >= 0:
// the series (m-1)! e^-x sum_{k>=m} x^k / k! has positive terms (no cancellation) where the
// closed form 1 - e^-x sum_{k<m} x^k/k! would lose digits (x -> 0, where gamma ~ x^m / m).
double LowerGamma(int m, double x) {
  if (m == 1) return -std::expm1(-x);
  const double factorial = m == 2 ? 1.0 : 2.0;  // (m-1)!
  if (x > 1.0) {
    double partial = 1.0, term = 1.0;
    for (int k = 1; k < m; ++k) {
      term *= x / k;
      partial += term;
    }
    return factorial * (1.0 - std::exp(-x) * partial);
  }
  double term = 1.0;
  for (int k = 1; k <= m; ++k) term *= x / k;  // x^m / m!
  double sum = 0.0;
  for (int k = m + 1; term > 1e-18 * sum || sum == 0.0; ++k) {
    sum += term;
    term *= x / k;
    if (term == 0.0) break;
  }
  return factorial * std::exp(-x) * sum;
}

// One exact step of the unit-variance second-order filter (header: Phi, Q) with b = a dt.
void StepTransverse(double b, NormalGenerator* noise, Eigen::Vector2d* xi) {
  const double r = std::exp(-b);
  const double x = 2.0 * b;
  const double q11 = LowerGamma(3, x) / 4.0;
  const double q12 = LowerGamma(2, x) / 2.0;
  const double q22 = LowerGamma(1, x);
  // Cholesky of Q; q11 > 0 for b > 0 (det Q ~ b^4 / 3 as b -> 0).
  const double l11 = std::sqrt(q11);
  const double l21 = l11 > 0 ? q12 / l11 : 0.0;
  const double l22 = std::sqrt(std::max(0.0, q22 - l21 * l21));
  const double n1 = noise->Next();
  const double n2 = noise->Next();
  const double xi1 = r * ((*xi)(0) + b * (*xi)(1)) + l11 * n1;
  const double xi2 = r * (*xi)(1) + l21 * n1 + l22 * n2;
  *xi = {xi1, xi2};
}

double TransverseOutput(const Eigen::Vector2d& xi) {
  return kSqrtHalf * ((1.0 - kSqrt3) * xi(0) + kSqrt3 * xi(1));
}

// A draw from the stationary covariance P = [1/2 1/2; 1/2 1], chol(P) = [1 0; 1 1] / sqrt(2).
Eigen::Vector2d StationaryTransverse(NormalGenerator* noise) {
  const double n1 = noise->Next();
  const double n2 = noise->Next();
  return {kSqrtHalf * n1, kSqrtHalf * (n1 + n2)};
}

}  // namespace

// --- random numbers ---------------------------------------------------------------------------

Xoshiro256StarStar::Xoshiro256StarStar(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (std::uint64_t& s : s_) {  // splitmix64 (Vigna), the recommended seeding
    x += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = x;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    s = z ^ (z >> 31);
  }
}

std::uint64_t Xoshiro256StarStar::NextU64() {
  auto rotl = [](std::uint64_t v, int k) { return (v << k) | (v >> (64 - k)); };
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Xoshiro256StarStar::NextUniform() {
  return static_cast<double>(NextU64() >> 11) * 0x1.0p-53;
}

double NormalGenerator::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u = 0, v = 0, s = 0;
  do {  // a point uniform in the unit disc, origin excluded (acceptance pi/4)
    u = 2.0 * uniform_.NextUniform() - 1.0;
    v = 2.0 * uniform_.NextUniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double factor = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * factor;
  has_spare_ = true;
  return u * factor;
}

// --- scales ------------------------------------------------------------------------------------

double HighAltitudeSigma(double height_m, ExceedanceProbability exceedance) {
  const auto& row = kTableSigma_ft_s[static_cast<std::size_t>(exceedance)];
  const double h_ft = height_m / kFoot_m;
  if (h_ft <= kTableAltitude_ft.front()) return row.front() * kFoot_m;
  if (h_ft >= kTableAltitude_ft.back()) return row.back() * kFoot_m;
  const auto hi = std::upper_bound(kTableAltitude_ft.begin(), kTableAltitude_ft.end(), h_ft);
  const std::size_t j = static_cast<std::size_t>(hi - kTableAltitude_ft.begin());
  const double t =
      (h_ft - kTableAltitude_ft[j - 1]) / (kTableAltitude_ft[j] - kTableAltitude_ft[j - 1]);
  return (row[j - 1] + t * (row[j] - row[j - 1])) * kFoot_m;
}

DrydenScales DrydenScalesAt(double height_agl_m, const DrydenParameters& p) {
  Demand(std::isfinite(height_agl_m), "height not finite");
  const double h_ft = std::max(height_agl_m / kFoot_m, kGroundLimit_ft);
  const double sigma_w_low = 0.1 * p.wind_at_20ft_m_s;  // [8785C] fig. 11
  Eigen::Vector3d sigma, length_ft;
  if (h_ft <= kLowLimit_ft) {
    LowAltitude(h_ft, sigma_w_low, &sigma, &length_ft);
  } else if (h_ft >= kHighLimit_ft) {
    sigma = Eigen::Vector3d::Constant(HighSigma(height_agl_m, p));
    length_ft = Eigen::Vector3d::Constant(kHighScale_ft);
  } else {  // linear between the two models' values at 1000 ft and 2000 ft
    Eigen::Vector3d sigma_low, length_low_ft;
    LowAltitude(kLowLimit_ft, sigma_w_low, &sigma_low, &length_low_ft);
    const Eigen::Vector3d sigma_high =
        Eigen::Vector3d::Constant(HighSigma(kHighLimit_ft * kFoot_m, p));
    const Eigen::Vector3d length_high_ft = Eigen::Vector3d::Constant(kHighScale_ft);
    const double t = (h_ft - kLowLimit_ft) / (kHighLimit_ft - kLowLimit_ft);
    sigma = sigma_low + t * (sigma_high - sigma_low);
    length_ft = length_low_ft + t * (length_high_ft - length_low_ft);
  }
  DrydenScales scales;
  scales.sigma_m_s = p.intensity_scale * sigma;
  scales.length_m = kFoot_m * length_ft;
  return scales;
}

// --- spectra -----------------------------------------------------------------------------------

double DrydenPsdLongitudinal(double omega, double sigma, double length, double airspeed) {
  const double x = length * omega / airspeed;
  return sigma * sigma * 2.0 * length / (kPi * airspeed) / (1.0 + x * x);
}

double DrydenPsdTransverse(double omega, double sigma, double length, double airspeed) {
  const double x2 = std::pow(length * omega / airspeed, 2);
  return sigma * sigma * length / (kPi * airspeed) * (1.0 + 3.0 * x2) / ((1.0 + x2) * (1.0 + x2));
}

double DrydenCorrelationLongitudinal(double tau_s, double length_m, double airspeed_m_s) {
  return std::exp(-airspeed_m_s * std::abs(tau_s) / length_m);
}

double DrydenCorrelationTransverse(double tau_s, double length_m, double airspeed_m_s) {
  const double xi = airspeed_m_s * std::abs(tau_s) / length_m;
  return std::exp(-xi) * (1.0 - 0.5 * xi);
}

// --- the generator -----------------------------------------------------------------------------

DrydenTurbulence::DrydenTurbulence(const DrydenParameters& params, double dt_s)
    : params_(params), dt_s_(dt_s), noise_(params.seed) {
  Demand(std::isfinite(dt_s) && dt_s > 0, "dt_s must be finite and > 0");
  Demand(std::isfinite(params.wind_at_20ft_m_s) && params.wind_at_20ft_m_s >= 0,
         "wind_at_20ft_m_s must be finite and >= 0");
  Demand(std::isfinite(params.intensity_scale) && params.intensity_scale >= 0,
         "intensity_scale must be finite and >= 0");
  Demand(!params.high_altitude_sigma_m_s || (std::isfinite(*params.high_altitude_sigma_m_s) &&
                                             *params.high_altitude_sigma_m_s >= 0),
         "high_altitude_sigma_m_s must be finite and >= 0");
  const int e = static_cast<int>(params.exceedance);
  Demand(e >= 0 && e < static_cast<int>(kTableSigma_ft_s.size()), "exceedance out of range");
  // Stationary start: sample 0 is a draw from the filters' stationary distribution.
  x_u_ = noise_.Next();
  x_v_ = StationaryTransverse(&noise_);
  x_w_ = StationaryTransverse(&noise_);
}

Eigen::Vector3d DrydenTurbulence::Next(double height_agl_m, double airspeed_m_s) {
  Demand(std::isfinite(airspeed_m_s) && airspeed_m_s >= 0, "airspeed must be finite and >= 0");
  const DrydenScales scales = DrydenScalesAt(height_agl_m, params_);
  if (samples_ > 0 && airspeed_m_s > 0) {
    const Eigen::Vector3d b = (airspeed_m_s * dt_s_) * scales.length_m.cwiseInverse();
    x_u_ = std::exp(-b(0)) * x_u_ + std::sqrt(-std::expm1(-2.0 * b(0))) * noise_.Next();
    StepTransverse(b(1), &noise_, &x_v_);
    StepTransverse(b(2), &noise_, &x_w_);
  }
  ++samples_;
  return {scales.sigma_m_s(0) * x_u_, scales.sigma_m_s(1) * TransverseOutput(x_v_),
          scales.sigma_m_s(2) * TransverseOutput(x_w_)};
}

Eigen::Vector3d MeanWindToEarth(const Eigen::Vector3d& gust_W, const Eigen::Vector3d& wind_E) {
  const double horizontal = std::hypot(wind_E.x(), wind_E.y());
  const double c = horizontal > 0 ? wind_E.x() / horizontal : 1.0;
  const double s = horizontal > 0 ? wind_E.y() / horizontal : 0.0;
  return {c * gust_W.x() - s * gust_W.y(), s * gust_W.x() + c * gust_W.y(), gust_W.z()};
}

}  // namespace parasim::physics
