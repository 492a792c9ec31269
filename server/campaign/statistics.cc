#include "campaign/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace parasim::campaign {
namespace {

std::vector<double> Finite(const std::vector<double>& v) {
  std::vector<double> out;
  out.reserve(v.size());
  for (double x : v) {
    if (std::isfinite(x)) out.push_back(x);
  }
  return out;
}

// Average ranks (1-based), ties sharing the mean of their ranks.
std::vector<double> Ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> ranks(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + j) + 1;
    for (std::size_t k = i; k <= j; ++k) ranks[order[k]] = rank;
    i = j + 1;
  }
  return ranks;
}

}  // namespace

double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = (static_cast<double>(sorted.size()) - 1) * p / 100.0;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

ColumnSummary Summarise(const std::vector<double>& values) {
  std::vector<double> v = Finite(values);
  ColumnSummary s;
  s.count = static_cast<int>(v.size());
  if (v.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.mean = s.sigma = s.min = s.max = s.p01 = s.p50 = s.p99 = nan;
    return s;
  }
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  double squares = 0;
  for (double x : v) squares += (x - s.mean) * (x - s.mean);
  s.sigma = v.size() > 1 ? std::sqrt(squares / static_cast<double>(v.size() - 1)) : 0.0;
  s.min = v.front();
  s.max = v.back();
  s.p01 = Percentile(v, 1);
  s.p50 = Percentile(v, 50);
  s.p99 = Percentile(v, 99);
  return s;
}

Ellipse DispersionEllipse(const std::vector<double>& north_m, const std::vector<double>& east_m,
                          double k_sigma) {
  Ellipse e;
  std::vector<std::pair<double, double>> points;
  for (std::size_t i = 0; i < std::min(north_m.size(), east_m.size()); ++i) {
    if (std::isfinite(north_m[i]) && std::isfinite(east_m[i]))
      points.emplace_back(north_m[i], east_m[i]);
  }
  e.count = static_cast<int>(points.size());
  if (points.size() < 2) return e;
  double n_mean = 0, e_mean = 0;
  for (const auto& [n, ea] : points) {
    n_mean += n;
    e_mean += ea;
  }
  n_mean /= static_cast<double>(points.size());
  e_mean /= static_cast<double>(points.size());
  double snn = 0, see = 0, sne = 0;
  for (const auto& [n, ea] : points) {
    snn += (n - n_mean) * (n - n_mean);
    see += (ea - e_mean) * (ea - e_mean);
    sne += (n - n_mean) * (ea - e_mean);
  }
  const double d = static_cast<double>(points.size() - 1);
  snn /= d;
  see /= d;
  sne /= d;
  // Eigenvalues of [[snn, sne], [sne, see]] in closed form; the major axis's angle from north.
  const double mean = 0.5 * (snn + see);
  const double radius = std::sqrt(0.25 * (snn - see) * (snn - see) + sne * sne);
  const double major = mean + radius, minor = std::max(0.0, mean - radius);
  double angle = 0.5 * std::atan2(2 * sne, snn - see) * 180 / M_PI;
  if (angle < 0) angle += 180;
  e.centre_north_m = n_mean;
  e.centre_east_m = e_mean;
  e.semi_major_m = k_sigma * std::sqrt(major);
  e.semi_minor_m = k_sigma * std::sqrt(minor);
  e.orientation_deg = angle;
  return e;
}

double RankCorrelation(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> a, b;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      a.push_back(x[i]);
      b.push_back(y[i]);
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (a.size() < 3) return nan;
  const std::vector<double> ra = Ranks(a), rb = Ranks(b);
  const double n = static_cast<double>(a.size());
  const double mean = (n + 1) / 2;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean);
    saa += (ra[i] - mean) * (ra[i] - mean);
    sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  if (saa == 0 || sbb == 0) return nan;
  return sab / std::sqrt(saa * sbb);
}

}  // namespace parasim::campaign
