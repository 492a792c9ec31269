#include "physics/riser.h"

#include <algorithm>
#include <cmath>

namespace parasim::physics {

double SeriesStiffnessN_m(double riser_stiffness_N_m, double bridle_stiffness_N_m,
                          int bridle_count) {
  if (bridle_count <= 0) return 0;
  const double kb_total = bridle_count * bridle_stiffness_N_m;
  return riser_stiffness_N_m * kb_total / (riser_stiffness_N_m + kb_total);
}

double DampingFromRatioN_s_m(double damping_ratio, double stiffness_N_m, double parachute_mass_kg) {
  return 2.0 * damping_ratio * std::sqrt(stiffness_N_m * parachute_mass_kg);
}

double RiserSwitchFunction(double stiffness_N_m, double damping_N_s_m, double elongation_m,
                           double elongation_rate_m_s) {
  return std::min(elongation_m, LinearRiserForceN(stiffness_N_m, damping_N_s_m, elongation_m,
                                                  elongation_rate_m_s) /
                                    std::max(stiffness_N_m, 1e-300));
}

double RiserForceN(bool taut, double stiffness_N_m, double damping_N_s_m, double elongation_m,
                   double elongation_rate_m_s) {
  if (!taut) return 0;
  return std::max(
      0.0, LinearRiserForceN(stiffness_N_m, damping_N_s_m, elongation_m, elongation_rate_m_s));
}

}  // namespace parasim::physics
