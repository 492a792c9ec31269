// Small missions built in code for tests of the engine (no files involved).
#pragma once

#include <memory>

#include "mission/mission.h"
#include "test_utilities/fake_atmosphere.h"

namespace parasim::testing {

/// A body with constant aerodynamic coefficients, no parachutes, no events, in constant air.
inline mission::Mission BallisticMission(double density_kg_m3,
                                         const physics::LongitudinalCoefficients& c) {
  mission::Mission m;
  m.name = "test";
  m.environment.atmosphere = std::make_shared<ConstantAtmosphere>(density_kg_m3);
  m.vehicle.mass.mass_kg = 100;
  m.vehicle.mass.inertia_kg_m2 = Eigen::Vector3d(20, 30, 40).asDiagonal();
  m.vehicle.aero.reference_diameter_m = 1.0;
  m.vehicle.aero.table = physics::AeroTable::Constant(c);
  m.initial.altitude_m = 10000;
  m.initial.airspeed_m_s = 0;
  m.initial.euler_deg = Eigen::Vector3d(0, 90, 0);  // axis up: heat shield first
  m.integrator.relative_tolerance = 1e-10;
  m.integrator.absolute_tolerance = 1e-10;
  m.integrator.output_interval_s = 0.1;
  m.integrator.max_time_s = 30;
  m.integrator.ground_altitude_m = -1e6;
  return m;
}

}  // namespace parasim::testing
