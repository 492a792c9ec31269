#include "physics/parachute.h"

#include <cmath>

namespace parasim::physics {

double AddedMassCoefficient(double porosity) {
  const double p = porosity;
  return 1.068 * (1.0 - 1.465 * p - 0.25975 * p * p + 1.2626 * p * p * p);
}

double AddedMassKg(int canopy_count, double porosity, double density_kg_m3,
                   double inflated_radius_m, double inflated_height_m) {
  return canopy_count * AddedMassCoefficient(porosity) * density_kg_m3 * (4.0 / 3.0) * M_PI *
         inflated_radius_m * inflated_radius_m * inflated_height_m;
}

double KnackeFillTimeS(double diameter_m, double speed_m_s) {
  return 8.0 * diameter_m / std::pow(speed_m_s, 0.9);
}

bool KnackeRuleInRange(double diameter_m, double speed_m_s) {
  return diameter_m >= 1.0 && diameter_m <= 35.0 && speed_m_s >= 10.0 && speed_m_s <= 250.0;
}

double DragAreaFraction(const StageFill& stage, double t_s) {
  const double tau = (t_s - stage.start_time_s) / stage.fill_time_s;
  if (tau <= 0) return stage.start_fraction;
  if (tau >= 1) return stage.target_fraction;
  return stage.start_fraction +
         (stage.target_fraction - stage.start_fraction) * std::pow(tau, stage.exponent);
}

double DragAreaFractionRate(const StageFill& stage, double t_s) {
  const double tau = (t_s - stage.start_time_s) / stage.fill_time_s;
  if (tau <= 0 || tau >= 1) return 0;
  return (stage.target_fraction - stage.start_fraction) * stage.exponent *
         std::pow(tau, stage.exponent - 1) / stage.fill_time_s;
}

}  // namespace parasim::physics
