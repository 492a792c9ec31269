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

LateralDerivatives Lerp(const LateralDerivatives& a, const LateralDerivatives& b, double t) {
  LateralDerivatives d;
  d.cnr = a.cnr + t * (b.cnr - a.cnr);
  d.cy_beta = a.cy_beta + t * (b.cy_beta - a.cy_beta);
  d.cl_beta = a.cl_beta + t * (b.cl_beta - a.cl_beta);
  d.cn_beta = a.cn_beta + t * (b.cn_beta - a.cn_beta);
  d.cd = a.cd + t * (b.cd - a.cd);
  return d;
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

AeroTable AeroTable::Scaled(const LongitudinalCoefficients& f) const {
  AeroTable table = *this;
  for (AeroTableRow& row : table.rows_) {
    LongitudinalCoefficients& c = row.c;
    c.cx *= f.cx;
    c.cz *= f.cz;
    c.cm *= f.cm;
    c.cxq *= f.cxq;
    c.czq *= f.czq;
    c.cmq *= f.cmq;
    c.clp *= f.clp;
  }
  return table;
}

AeroTable AeroTable::WithLateral(std::vector<AeroTableRow> rows,
                                 std::vector<LateralDerivatives> lateral, LateralColumns held) {
  AeroTable table(std::move(rows));
  Demand(lateral.size() == table.rows_.size(), "one set of lateral derivatives per row");
  // Columns not held read as 0 (EvaluateLateral's contract), whatever was given.
  for (LateralDerivatives& d : lateral) {
    if (!held.cnr) d.cnr = 0;
    if (!held.cy_beta) d.cy_beta = 0;
    if (!held.cl_beta) d.cl_beta = 0;
    if (!held.cn_beta) d.cn_beta = 0;
    if (!held.cd) d.cd = 0;
  }
  table.lateral_rows_ = std::move(lateral);
  table.lateral_ = held;
  return table;
}

bool AeroTable::Covers(double alpha_rad) const {
  if (rows_.size() == 1) return true;
  const double alpha_deg = TableAlphaDeg(alpha_rad);
  return alpha_deg >= rows_.front().alpha_deg && alpha_deg <= rows_.back().alpha_deg;
}

void AeroTable::Bracket(double alpha_rad, std::size_t* lo, std::size_t* hi, double* t) const {
  const double alpha_deg = TableAlphaDeg(alpha_rad);
  *t = 0.0;
  // Hold the end rows outside the table's range (a one-row table is a constant).
  if (rows_.size() == 1 || alpha_deg <= rows_.front().alpha_deg) {
    *lo = *hi = 0;
    return;
  }
  if (alpha_deg >= rows_.back().alpha_deg) {
    *lo = *hi = rows_.size() - 1;
    return;
  }
  // Segment [lo, hi] with lo.alpha < alpha <= hi.alpha (grid_segment.h, no allocation).
  *hi = segment_.UpperIndex(alpha_deg);
  *lo = *hi - 1;
  *t = (alpha_deg - rows_[*lo].alpha_deg) / (rows_[*hi].alpha_deg - rows_[*lo].alpha_deg);
}

LongitudinalCoefficients AeroTable::Evaluate(double alpha_rad) const {
  std::size_t lo = 0, hi = 0;
  double t = 0;
  Bracket(alpha_rad, &lo, &hi, &t);
  if (lo == hi) return rows_[lo].c;
  return Lerp(rows_[lo].c, rows_[hi].c, t);
}

LateralDerivatives AeroTable::EvaluateLateral(double alpha_rad) const {
  if (lateral_rows_.empty()) return {};
  std::size_t lo = 0, hi = 0;
  double t = 0;
  Bracket(alpha_rad, &lo, &hi, &t);
  if (lo == hi) return lateral_rows_[lo];
  return Lerp(lateral_rows_[lo], lateral_rows_[hi], t);
}

}  // namespace parasim::physics
