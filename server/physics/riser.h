// The SM1 riser: a tension-only linear spring-damper along the flight path (MODEL.md, "Riser";
// Guglieri 2012, eqs. 1-4).
#pragma once

namespace parasim::physics {

/// Equivalent stiffness of a riser (k_r) in series with n_b parallel bridles (k_b each),
/// k = n_b k_r k_b / (k_r + n_b k_b) (eq. 2). With no bridle left the path carries nothing: 0.
double SeriesStiffnessN_m(double riser_stiffness_N_m, double bridle_stiffness_N_m,
                          int bridle_count);

/// Damping coefficient from the nominal damping ratio, c = 2 zeta sqrt(k m_P) (eq. 3).
double DampingFromRatioN_s_m(double damping_ratio, double stiffness_N_m, double parachute_mass_kg);

/// The linear force k delta + c delta' the riser would carry if taut (may be negative).
inline double LinearRiserForceN(double stiffness_N_m, double damping_N_s_m, double elongation_m,
                                double elongation_rate_m_s) {
  return stiffness_N_m * elongation_m + damping_N_s_m * elongation_rate_m_s;
}

/// The switching function of the tension-only riser: the riser is taut while
/// min(delta, k delta + c delta') > 0, so the slack/taut transitions are its zero crossings
/// (found by the integrator's root finding, MODEL.md "Riser").
double RiserSwitchFunction(double stiffness_N_m, double damping_N_s_m, double elongation_m,
                           double elongation_rate_m_s);

/// The force the riser carries: the linear force while taut, clamped at zero (never negative).
double RiserForceN(bool taut, double stiffness_N_m, double damping_N_s_m, double elongation_m,
                   double elongation_rate_m_s);

}  // namespace parasim::physics
