// Parachute inflation, reefing and added mass for SM1 (MODEL.md, "Parachute (SM1)" and
// "Inflation and reefing"; Guglieri 2012, eqs. 9-11 and 14).
#pragma once

#include <vector>

namespace parasim::physics {

/// Added-mass coefficient of a porous canopy, k_a = 1.068 (1 - 1.465 p - 0.25975 p^2 + 1.2626 p^3)
/// (Guglieri 2012, eq. 11); p = 0.2 gives 0.7548.
double AddedMassCoefficient(double porosity);

/// Added mass of a cluster of n canopies, each an ellipsoid of inflated radius R and height h_c
/// (third semi-axis): m_a = n k_a rho (4/3) pi R^2 h_c (eq. 10), in kg.
double AddedMassKg(int canopy_count, double porosity, double density_kg_m3,
                   double inflated_radius_m, double inflated_height_m);

/// Knacke's empirical fill time t_f = 8 D / V^0.9 (SI units as the rule is used; it is not
/// dimensionally consistent). D: the diameter the stage opens to; V: speed at stage start.
double KnackeFillTimeS(double diameter_m, double speed_m_s);
/// Whether (D, V) lies in the range where Knacke's rule was fitted (roughly D 1-35 m,
/// V 10-250 m/s); outside it the caller warns.
bool KnackeRuleInRange(double diameter_m, double speed_m_s);

/// The reefing stage in progress: it started at start_time_s from drag-area fraction
/// start_fraction and grows to target_fraction over fill_time_s with exponent n.
struct StageFill {
  double start_time_s = 0;
  double fill_time_s = 1;
  double start_fraction = 0;   ///< fraction of (C_D S)_0 reached when the stage began
  double target_fraction = 0;  ///< sum of lambda_k for k <= i
  double exponent = 2;
};

/// Drag-area fraction (C_D S)(t) / (C_D S)_0 during and after the stage's fill (eq. 14):
///   f = f_start + (f_target - f_start) ((t - t_i) / t_f,i)^n_i     while filling,
///   f = f_target                                                   after the fill.
/// With f_start = sum_{k<i} lambda_k this is exactly eq. 14; a stage that starts before the
/// previous fill has ended starts from the fraction reached so far, so the area never jumps.
double DragAreaFraction(const StageFill& stage, double t_s);
/// d f / dt, for the added-mass rate when m_a follows inflation.
double DragAreaFractionRate(const StageFill& stage, double t_s);

}  // namespace parasim::physics
