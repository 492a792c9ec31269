// Payload aerodynamic coefficients versus angle of attack and sideslip.
#include "physics/aero_table_2d.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "physics/angles.h"

namespace parasim::physics {
namespace {

// Broken invariants abort (STYLE.md, error tier 1): the loader validates user input first.
void Demand(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "parasim: 2-D aero table: invariant violated: %s\n", what);
    std::abort();
  }
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;

void RequireAxis(const std::vector<double>& axis, const char* what) {
  Demand(axis.size() >= 2, what);
  for (std::size_t i = 0; i < axis.size(); ++i) {
    Demand(std::isfinite(axis[i]), what);
    Demand(i == 0 || axis[i] > axis[i - 1], what);
  }
}

/// The cell [lo, lo + 1] holding x (clamped to the axis) and the weight of its upper node.
void Locate(const std::vector<double>& axis, const GridSegment& segment, double x, std::size_t* lo,
            double* t) {
  if (x <= axis.front()) {
    *lo = 0;
    *t = 0.0;
    return;
  }
  if (x >= axis.back()) {
    *lo = axis.size() - 2;
    *t = 1.0;
    return;
  }
  const std::size_t upper = segment.UpperIndex(x);  // axis[upper - 1] < x <= axis[upper]
  *lo = upper - 1;
  *t = (x - axis[*lo]) / (axis[upper] - axis[*lo]);
}

/// Bilinear blend of the four corners of a cell (weights sum to one).
CoupledCoefficients Blend(const CoupledCoefficients& c00, const CoupledCoefficients& c01,
                          const CoupledCoefficients& c10, const CoupledCoefficients& c11, double ta,
                          double tb) {
  const double w00 = (1 - ta) * (1 - tb), w01 = (1 - ta) * tb, w10 = ta * (1 - tb), w11 = ta * tb;
  const auto mix = [&](double CoupledCoefficients::*f) {
    return w00 * (c00.*f) + w01 * (c01.*f) + w10 * (c10.*f) + w11 * (c11.*f);
  };
  CoupledCoefficients c;
  for (double CoupledCoefficients::*f :
       {&CoupledCoefficients::cx, &CoupledCoefficients::cy, &CoupledCoefficients::cz,
        &CoupledCoefficients::cl, &CoupledCoefficients::cm, &CoupledCoefficients::cn,
        &CoupledCoefficients::cxq, &CoupledCoefficients::czq, &CoupledCoefficients::cmq,
        &CoupledCoefficients::cyr, &CoupledCoefficients::cnr, &CoupledCoefficients::clp}) {
    c.*f = mix(f);
  }
  return c;
}

}  // namespace

AeroTable2D::AeroTable2D(std::vector<double> alpha_deg, std::vector<double> beta_deg,
                         std::vector<CoupledCoefficients> nodes)
    : alpha_deg_(std::move(alpha_deg)), beta_deg_(std::move(beta_deg)), nodes_(std::move(nodes)) {
  RequireAxis(alpha_deg_, "alpha_deg: two values or more, finite, strictly increasing");
  RequireAxis(beta_deg_, "beta_deg: two values or more, finite, strictly increasing");
  Demand(nodes_.size() == alpha_deg_.size() * beta_deg_.size(), "one node per (alpha, beta) pair");
  alpha_segment_ = GridSegment(alpha_deg_);
  beta_segment_ = GridSegment(beta_deg_);
}

bool AeroTable2D::Covers(double alpha_rad, double beta_rad) const {
  const double a = TableAlphaDeg(alpha_rad), b = beta_rad * kDegPerRad;
  return a >= alpha_deg_.front() && a <= alpha_deg_.back() && b >= beta_deg_.front() &&
         b <= beta_deg_.back();
}

CoupledCoefficients AeroTable2D::Evaluate(double alpha_rad, double beta_rad) const {
  std::size_t i = 0, j = 0;
  double ta = 0, tb = 0;
  Locate(alpha_deg_, alpha_segment_, TableAlphaDeg(alpha_rad), &i, &ta);
  Locate(beta_deg_, beta_segment_, beta_rad * kDegPerRad, &j, &tb);
  return Blend(Node(i, j), Node(i, j + 1), Node(i + 1, j), Node(i + 1, j + 1), ta, tb);
}

}  // namespace parasim::physics
