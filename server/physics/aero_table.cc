// Payload aerodynamic coefficients versus angle of attack (MODEL.md, "SM1: Payload").
#include "physics/aero_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <utility>

#include "physics/angles.h"

namespace parasim::physics {
namespace {

// Broken invariants abort (STYLE.md, error tier 1): the loader validates user input first.
void Demand(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "parasim: aero table: invariant violated: %s\n", what);
    std::abort();
  }
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kDegPerRad = 180.0 / kPi;

LongitudinalCoefficients Lerp(const LongitudinalCoefficients& a, const LongitudinalCoefficients& b,
                              double t) {
  LongitudinalCoefficients c;
  c.cx = a.cx + t * (b.cx - a.cx);
  c.cz = a.cz + t * (b.cz - a.cz);
  c.cm = a.cm + t * (b.cm - a.cm);
  c.cxq = a.cxq + t * (b.cxq - a.cxq);
  c.czq = a.czq + t * (b.czq - a.czq);
  c.cmq = a.cmq + t * (b.cmq - a.cmq);
  c.clp = a.clp + t * (b.clp - a.clp);
  return c;
}

}  // namespace

AeroTable AeroTable::Constant(const LongitudinalCoefficients& c) {
  // One row: Evaluate holds it at every angle.
  return AeroTable({AeroTableRow{0.0, c}});
}

AeroTable::AeroTable(std::vector<AeroTableRow> rows) : rows_(std::move(rows)) {
  Demand(!rows_.empty(), "needs at least one row");
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    Demand(std::isfinite(rows_[i].alpha_deg), "alpha_deg not finite");
    Demand(i == 0 || rows_[i].alpha_deg > rows_[i - 1].alpha_deg,
           "alpha_deg must increase strictly");
  }
  std::vector<double> knots_deg;
  for (const AeroTableRow& row : rows_) knots_deg.push_back(row.alpha_deg);
  segment_ = GridSegment(std::move(knots_deg));
}

bool AeroTable::Covers(double alpha_rad) const {
  if (rows_.size() == 1) return true;
  double wrapped_rad = WrapTwoPi(alpha_rad);
  if (wrapped_rad >= kTwoPi) wrapped_rad = 0.0;
  const double alpha_deg = wrapped_rad * kDegPerRad;
  return alpha_deg >= rows_.front().alpha_deg && alpha_deg <= rows_.back().alpha_deg;
}

LongitudinalCoefficients AeroTable::Evaluate(double alpha_rad) const {
  // Wrap into [0, 2 pi): WrapTwoPi, and 2 pi itself (a tiny negative angle's wrap) taken as 0.
  double wrapped_rad = WrapTwoPi(alpha_rad);
  if (wrapped_rad >= kTwoPi) wrapped_rad = 0.0;
  const double alpha_deg = wrapped_rad * kDegPerRad;

  // Hold the end rows outside the table's range (a one-row table is a constant).
  if (rows_.size() == 1 || alpha_deg <= rows_.front().alpha_deg) return rows_.front().c;
  if (alpha_deg >= rows_.back().alpha_deg) return rows_.back().c;
  // Segment [lo, hi] with lo.alpha < alpha <= hi.alpha (grid_segment.h, no allocation).
  const std::size_t upper = segment_.UpperIndex(alpha_deg);
  const AeroTableRow& hi = rows_[upper];
  const AeroTableRow& lo = rows_[upper - 1];
  return Lerp(lo.c, hi.c, (alpha_deg - lo.alpha_deg) / (hi.alpha_deg - lo.alpha_deg));
}

}  // namespace parasim::physics
