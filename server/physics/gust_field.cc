// Frozen Dryden gust field along the air-relative path: lazy grid, cubic Hermite interpolation.
#include "physics/gust_field.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace parasim::physics {
namespace {

// Broken invariants abort (STYLE.md, error tier 1): the loaders validate user input first.
void Demand(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "parasim: gust field: invariant violated: %s\n", what);
    std::abort();
  }
}

// Through the air at 1 m/s, "time" is path length in metres: the filter pole is 1 / L per metre.
constexpr double kUnitAirspeed_m_s = 1.0;
// Enough for a 32 km descent at 1 m spacing (768 kB); the vector grows beyond it if needed.
constexpr std::size_t kReservedSamples = std::size_t{1} << 15;
// Interval k uses samples k - 1 .. k + 2, so the last usable interval is kMaxSamples - 3.
constexpr std::size_t kLastInterval = GustField::kMaxSamples - 3;

// Checked before DrydenTurbulence sees it as its sample interval.
double CheckedSpacing(const GustFieldParameters& p) {
  Demand(std::isfinite(p.spacing_m) && p.spacing_m > 0, "spacing_m must be finite and > 0");
  Demand(std::isfinite(p.ground_altitude_m), "ground_altitude_m must be finite");
  return p.spacing_m;
}

}  // namespace

GustField::GustField(const GustFieldParameters& p)
    : params_(p), turbulence_(p.dryden, CheckedSpacing(p)) {
  samples_.reserve(kReservedSamples);
}

void GustField::set_state(const State& state) {
  Demand(state.samples.size() <= kMaxSamples, "more gust samples than the grid holds");
  turbulence_.set_state(state.turbulence);
  samples_ = state.samples;
  if (samples_.capacity() < kReservedSamples) samples_.reserve(kReservedSamples);
  invalid_queries_ = state.invalid_queries;
  clamped_queries_ = state.clamped_queries;
}

GustField::Location GustField::Locate(double path_m, double altitude_m) {
  Location where;
  if (!std::isfinite(path_m)) {
    ++invalid_queries_;
    return where;  // kInvalid
  }
  const double u = path_m / params_.spacing_m;
  if (u < 0) {
    where.kind = Location::Kind::kHeld;  // at s = 0
  } else if (u > static_cast<double>(kLastInterval)) {
    ++clamped_queries_;
    where.kind = Location::Kind::kHeld;
    where.k = kLastInterval;
  } else {
    where.kind = Location::Kind::kInterval;
    where.k = static_cast<std::size_t>(u);  // floor, u >= 0
    where.t = u - static_cast<double>(where.k);
  }
  const std::size_t needed = where.k + 3;
  if (samples_.size() < needed) {
    if (!std::isfinite(altitude_m)) {
      ++invalid_queries_;
      return Location{};
    }
    Extend(needed, altitude_m - params_.ground_altitude_m);
  }
  return where;
}

void GustField::Extend(std::size_t count, double height_agl_m) {
  while (samples_.size() < count) {
    const Eigen::Vector3d g_W = turbulence_.Next(height_agl_m, kUnitAirspeed_m_s);
    samples_.emplace_back(g_W.z(), g_W.y(), g_W.x());  // (north, east, down) = (w, v, u)
  }
}

Eigen::Vector3d GustField::ScaledTangent(std::size_t k) const {
  if (k == 0) return samples_[1] - samples_[0];
  return 0.5 * (samples_[k + 1] - samples_[k - 1]);
}

Eigen::Vector3d GustField::GustNed(double path_m, double altitude_m) {
  const Location where = Locate(path_m, altitude_m);
  switch (where.kind) {
    case Location::Kind::kInvalid:
      return Eigen::Vector3d::Zero();
    case Location::Kind::kHeld:
      return samples_[where.k];
    case Location::Kind::kInterval:
      break;
  }
  const std::size_t k = where.k;
  const double t = where.t, t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t;
  const double h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  return h00 * samples_[k] + h10 * ScaledTangent(k) + h01 * samples_[k + 1] +
         h11 * ScaledTangent(k + 1);
}

Eigen::Vector3d GustField::GustNedDerivative(double path_m, double altitude_m) {
  const Location where = Locate(path_m, altitude_m);
  if (where.kind != Location::Kind::kInterval) return Eigen::Vector3d::Zero();
  const std::size_t k = where.k;
  const double t = where.t, t2 = t * t;
  const double d00 = 6 * t2 - 6 * t, d10 = 3 * t2 - 4 * t + 1;
  const double d01 = -6 * t2 + 6 * t, d11 = 3 * t2 - 2 * t;
  return (d00 * samples_[k] + d10 * ScaledTangent(k) + d01 * samples_[k + 1] +
          d11 * ScaledTangent(k + 1)) /
         params_.spacing_m;
}

}  // namespace parasim::physics
