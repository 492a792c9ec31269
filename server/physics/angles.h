// Angle helpers shared by the aerodynamic tables and the models.
#pragma once

#include <cmath>

namespace parasim::physics {

/// Wraps an angle into [0, 2 pi]: fmod keeps the sign of the angle, and 2 pi is added to a
/// negative remainder (so a tiny negative angle rounds to 2 pi itself, the same angle as 0).
/// fmod returns an angle of magnitude below 2 pi as it is, so it is skipped for those (every
/// atan2); the result is the same bits either way.
inline double WrapTwoPi(double angle_rad) {
  double a = std::abs(angle_rad) < 2 * M_PI ? angle_rad : std::fmod(angle_rad, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  return a;
}

/// An angle of attack as the aerodynamic tables index it: in degrees in [0, 360), WrapTwoPi's
/// 2 pi itself (a tiny negative angle's wrap) taken as 0.
inline double TableAlphaDeg(double alpha_rad) {
  double wrapped_rad = WrapTwoPi(alpha_rad);
  if (wrapped_rad >= 2 * M_PI) wrapped_rad = 0.0;
  return wrapped_rad * (180.0 / M_PI);
}

}  // namespace parasim::physics
