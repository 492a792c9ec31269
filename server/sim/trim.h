// Trim of the quasi-steady stabilised fall (MODEL.md, "Integration and trim"), solved with
// KINSOL: in the longitudinal plane find (V, alpha, theta) so that the body-axis force balance
// along x and z and the pitching moment about the CG vanish (weight, payload aerodynamics and the
// riser forces of parachutes open in `mode`), sideslip and rates zero. The flight-path angle
// gamma = theta - alpha follows; with `fix_flight_path` it is held at the given value and the
// unknowns are (V, alpha), balancing the moment and the force along the flight path (the normal
// force balance is then reported, not enforced). Roll is left untrimmed (zero).
#pragma once

#include <vector>

#include "common/status.h"
#include "physics/sm1.h"

namespace parasim::sim {

struct TrimRequest {
  double altitude_m = 0;
  double heading_deg = 0;
  double north_m = 0, east_m = 0;
  double airspeed_guess_m_s = 0;  ///< 0: the ballistic terminal speed at the axial drag
  bool fix_flight_path = false;
  double flight_path_angle_deg = -90;
};

struct TrimResult {
  double airspeed_m_s = 0;
  double alpha_deg = 0;
  double pitch_deg = 0;
  double flight_path_angle_deg = 0;
  /// Residuals at the solution: force along body x and z (N), pitching moment (N m).
  double force_x_N = 0, force_z_N = 0, moment_N_m = 0;
  /// dC_M/dalpha at trim (per rad) from the moment: negative means statically stable.
  double pitch_stiffness_N_m_rad = 0;
  long iterations = 0;
  std::vector<double> state;  ///< the full SM1 state at trim
};

StatusOr<TrimResult> TrimStabilisedFall(const physics::Sm1Model& model,
                                        const physics::Sm1Mode& mode, const TrimRequest& request);

}  // namespace parasim::sim
