// Steady wind versus altitude (MODEL.md, "Atmosphere"): linear between rows, held beyond the ends.
#include "physics/wind.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <utility>

namespace parasim::physics {
namespace {

// Broken invariants abort (STYLE.md, error tier 1): the loaders validate user input first.
void Demand(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "parasim: wind: invariant violated: %s\n", what);
    std::abort();
  }
}

Eigen::Vector3d Horizontal(double north_m_s, double east_m_s) { return {north_m_s, east_m_s, 0.0}; }

}  // namespace

WindProfile::WindProfile(std::vector<WindSample> samples) : samples_(std::move(samples)) {
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    Demand(std::isfinite(samples_[i].altitude_m) && std::isfinite(samples_[i].north_m_s) &&
               std::isfinite(samples_[i].east_m_s),
           "wind sample not finite");
    Demand(i == 0 || samples_[i].altitude_m > samples_[i - 1].altitude_m,
           "wind altitudes must increase strictly");
  }
}

Eigen::Vector3d WindProfile::VelocityE(double altitude_m) const {
  if (samples_.empty()) return Eigen::Vector3d::Zero();
  const WindSample& first = samples_.front();
  const WindSample& last = samples_.back();
  if (altitude_m <= first.altitude_m) return Horizontal(first.north_m_s, first.east_m_s);
  if (altitude_m >= last.altitude_m) return Horizontal(last.north_m_s, last.east_m_s);
  // Segment [lo, hi] with lo.altitude < altitude <= hi.altitude.
  const auto hi_it =
      std::lower_bound(samples_.begin() + 1, samples_.end(), altitude_m,
                       [](const WindSample& s, double z_m) { return s.altitude_m < z_m; });
  const WindSample& hi = *hi_it;
  const WindSample& lo = *std::prev(hi_it);
  const double t = (altitude_m - lo.altitude_m) / (hi.altitude_m - lo.altitude_m);
  return Horizontal(lo.north_m_s + t * (hi.north_m_s - lo.north_m_s),
                    lo.east_m_s + t * (hi.east_m_s - lo.east_m_s));
}

}  // namespace parasim::physics
