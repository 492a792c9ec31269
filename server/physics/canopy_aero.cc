// Canopy aerodynamics for SM2 (equations in canopy_aero.h).
#include "physics/canopy_aero.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <utility>

#include "physics/inverse_trig.h"

namespace parasim::physics {
namespace {

// Broken invariants abort (STYLE.md, error tier 1): the loader validates user input first.
void Demand(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "parasim: canopy aero table: invariant violated: %s\n", what);
    std::abort();
  }
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;

CanopyCoefficients Lerp(const CanopyCoefficients& a, const CanopyCoefficients& b, double t) {
  CanopyCoefficients c;
  c.ct = a.ct + t * (b.ct - a.ct);
  c.cn = a.cn + t * (b.cn - a.cn);
  c.cm = a.cm + t * (b.cm - a.cm);
  c.cmq = a.cmq + t * (b.cmq - a.cmq);
  return c;
}

}  // namespace

CanopyAeroTable CanopyAeroTable::Constant(const CanopyCoefficients& c) {
  return CanopyAeroTable({CanopyAeroRow{0.0, c}});
}

CanopyAeroTable::CanopyAeroTable(std::vector<CanopyAeroRow> rows) : rows_(std::move(rows)) {
  Demand(!rows_.empty(), "needs at least one row");
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    Demand(rows_[i].alpha_deg >= 0.0 && rows_[i].alpha_deg <= 180.0,
           "alpha_deg must be in [0, 180]");
    Demand(i == 0 || rows_[i].alpha_deg > rows_[i - 1].alpha_deg,
           "alpha_deg must increase strictly");
  }
  std::vector<double> knots_deg;
  for (const CanopyAeroRow& row : rows_) knots_deg.push_back(row.alpha_deg);
  segment_ = GridSegment(std::move(knots_deg));
}

CanopyCoefficients CanopyAeroTable::Evaluate(double total_alpha_rad) const {
  const double alpha_deg = total_alpha_rad * kDegPerRad;
  // Ends held; written so that a NaN angle takes the first row rather than reaching the search.
  if (!(alpha_deg > rows_.front().alpha_deg)) return rows_.front().c;
  if (alpha_deg >= rows_.back().alpha_deg) return rows_.back().c;
  // Segment [lo, hi] with lo.alpha < alpha <= hi.alpha (grid_segment.h, no allocation).
  const std::size_t upper = segment_.UpperIndex(alpha_deg);
  const CanopyAeroRow& hi = rows_[upper];
  const CanopyAeroRow& lo = rows_[upper - 1];
  return Lerp(lo.c, hi.c, (alpha_deg - lo.alpha_deg) / (hi.alpha_deg - lo.alpha_deg));
}

CanopyAeroLoads CanopyAeroLoadsAt(const CanopyAeroTable& table, const Eigen::Vector3d& v_air_C_m_s,
                                  const Eigen::Vector3d& w_C_rad_s, double density_kg_m3,
                                  double reference_area_m2, double reference_length_m) {
  CanopyAeroLoads loads;
  const double u = v_air_C_m_s.x();
  const double v = v_air_C_m_s.y();
  const double w = v_air_C_m_s.z();
  const double cross_m_s = std::sqrt(v * v + w * w);
  const double airspeed_m_s = std::sqrt(u * u + cross_m_s * cross_m_s);
  if (!(airspeed_m_s > 0.0)) return loads;  // no air speed, no load (and no 0/0 below)

  // atan2 rather than acos(u / V): accurate near 0 and pi, and no argument outside [-1, 1].
  loads.alpha_t_rad = FastAtan2(cross_m_s, u);
  // sin and cos of the aerodynamic roll phi = atan2(v, w) without evaluating the angle:
  // (v, w) / |(v, w)|, and (0, 1) without cross-flow (any roll plane will do there).
  const double sin_phi = cross_m_s > 0.0 ? v / cross_m_s : 0.0;
  const double cos_phi = cross_m_s > 0.0 ? w / cross_m_s : 1.0;

  const CanopyCoefficients c = table.Evaluate(loads.alpha_t_rad);
  const double q_s_N = 0.5 * density_kg_m3 * airspeed_m_s * airspeed_m_s * reference_area_m2;
  loads.force_C_N = q_s_N * Eigen::Vector3d(-c.ct, -c.cn * sin_phi, -c.cn * cos_phi);

  const double static_Nm = q_s_N * reference_length_m * c.cm;
  // q_dyn S0 D0 C_mq (D0 / V) = rho V S0 D0^2 C_mq / 2: finite as V -> 0.
  const double damping_Nm_s = 0.5 * density_kg_m3 * airspeed_m_s * reference_area_m2 *
                              reference_length_m * reference_length_m * c.cmq;
  loads.moment_C_Nm = Eigen::Vector3d(0.0, static_Nm * cos_phi + damping_Nm_s * w_C_rad_s.y(),
                                      -static_Nm * sin_phi + damping_Nm_s * w_C_rad_s.z());
  return loads;
}

}  // namespace parasim::physics
