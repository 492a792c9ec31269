// Test fakes: atmospheres with properties known in closed form.
#pragma once

#include <vector>

#include "physics/atmosphere.h"

namespace parasim::testing {

/// The same air at every altitude (closed-form drag solutions need constant density).
class ConstantAtmosphere : public physics::Atmosphere {
 public:
  explicit ConstantAtmosphere(double density_kg_m3) : density_kg_m3_(density_kg_m3) {}
  physics::AirProperties At(double /*altitude_m*/) const override {
    physics::AirProperties air;
    air.density_kg_m3 = density_kg_m3_;
    air.pressure_Pa = 101325;
    air.temperature_K = 288.15;
    air.speed_of_sound_m_s = 340.29;
    return air;
  }
  std::vector<double> KinkAltitudes() const override { return {}; }

 private:
  double density_kg_m3_;
};

}  // namespace parasim::testing
