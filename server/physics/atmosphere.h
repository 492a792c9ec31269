// Atmosphere models: air properties as pure functions of geometric altitude.
//
// Models (MODEL.md, "Atmosphere"):
//  - U.S. Standard Atmosphere 1976 (NOAA/NASA/USAF, 1976), 0-86 km geometric, computed layer by
//    layer in geopotential altitude H = r0 z / (r0 + z), r0 = 6356766 m; below 0 m the first layer
//    is extended. The default.
//  - The cubic polynomial fits of density and speed of sound of Guglieri (2012) over the descent
//    range (0-20 km).
//  - A tabulated profile (a measured flight-day atmosphere), linear in altitude between rows,
//    density interpolated in log space.
#pragma once

#include <limits>
#include <memory>
#include <vector>

namespace parasim::physics {

struct AirProperties {
  double density_kg_m3 = 0;
  double density_gradient_kg_m4 = 0;  ///< d(rho)/d(altitude), for the added-mass rate (eq. 9-11)
  double pressure_Pa = 0;
  double temperature_K = 0;
  double speed_of_sound_m_s = 0;
};

/// One row of a tabulated atmosphere.
struct AtmosphereSample {
  double altitude_m = 0;
  double density_kg_m3 = 0;
  double pressure_Pa = 0;
  double temperature_K = 0;
  double speed_of_sound_m_s = 0;
};

class Atmosphere {
 public:
  virtual ~Atmosphere() = default;
  /// Air properties at geometric altitude altitude_m (m above sea level).
  virtual AirProperties At(double altitude_m) const = 0;
  /// Altitudes (m) where the density gradient has a kink (layer boundaries, table rows inside the
  /// descent range); the integrator stops there.
  virtual std::vector<double> KinkAltitudes() const = 0;
};

/// The air at the altitude asked last, kept with the quantities of a model evaluation: the
/// columns of a finite-difference Jacobian, one evaluation per state component, leave a body's
/// altitude alone in all but one column. At() returns atmosphere.At(altitude_m), the same bits,
/// and computes it only when the atmosphere or the altitude differs from the last call's.
class AirAtLastAltitude {
 public:
  const AirProperties& At(const Atmosphere& atmosphere, double altitude_m) {
    if (&atmosphere != source || !(altitude_m == last_altitude_m)) {
      air = atmosphere.At(altitude_m);
      source = &atmosphere;
      last_altitude_m = altitude_m;
    }
    return air;
  }

 private:
  const Atmosphere* source = nullptr;
  double last_altitude_m = std::numeric_limits<double>::quiet_NaN();  // equals no altitude
  AirProperties air;
};

std::unique_ptr<Atmosphere> MakeUsStandard1976();
std::unique_ptr<Atmosphere> MakeCubicFitAtmosphere();
/// samples: strictly increasing altitude, positive density (validated by the caller's loader; this
/// function aborts on violated invariants).
std::unique_ptr<Atmosphere> MakeTabulatedAtmosphere(std::vector<AtmosphereSample> samples);

}  // namespace parasim::physics
