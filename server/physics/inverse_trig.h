// atan2 for the models' hot paths: the aerodynamic angles of every model evaluation and the
// output angles of every sample (asin and acos are written as atan2 of two legs where used).
//
// glibc's atan2 is correctly rounded in nearly all cases and pays for it with slow paths; this
// one is within two units in the last place of it (tests/physics/inverse_trig_test.cc measures
// it) in fewer instructions, when the branches below predict well, as they do where an angle
// changes little from one call to the next.
//
// atan on [0, 0.66] is the rational approximation x + x^3 P(x^2) / Q(x^2) of the Cephes
// library (S. L. Moshier, "Methods and Programs for Mathematical Functions", 1989: atan.c, peak
// relative error 1.8e-16 on [-10, 10]); (0.66, 1] is reduced to it by
// atan(t) = pi/4 + atan((t - 1) / (t + 1)), and atan2 folds every quadrant onto t in [0, 1].
#pragma once

#include <cmath>

namespace parasim::physics {
namespace inverse_trig_internal {

// atan(num / den) for 0 <= num <= den, den > 0. Above t = num / den = 0.66 the reduction is
// formed from num and den, (t - 1) / (t + 1) = (num - den) / (num + den): one division either way
// before the approximation's own.
inline double AtanOfRatio(double num, double den) {
  constexpr double kP0 = -8.750608600031904122785E-1, kP1 = -1.615753718733365076637E1,
                   kP2 = -7.500855792314704667340E1, kP3 = -1.228866684490136173410E2,
                   kP4 = -6.485021904942025371773E1;
  constexpr double kQ0 = 2.485846490142306297962E1, kQ1 = 1.650270098316988542046E2,
                   kQ2 = 4.328810604912902668951E2, kQ3 = 4.853903996359136964868E2,
                   kQ4 = 1.945506571482613964425E2;
  // pi/4 is 0.78539816339744830962; its double falls short by 3.06e-17 (Cephes' MOREBITS / 2).
  constexpr double kPiOver4 = 0.78539816339744830962, kPiOver4Tail = 3.061616997868382943065E-17;
  double base = 0, tail = 0, x;
  if (num > 0.66 * den) {
    base = kPiOver4;
    tail = kPiOver4Tail;
    x = (num - den) / (num + den);
  } else {
    x = num / den;
  }
  const double z = x * x;
  const double p = (((kP0 * z + kP1) * z + kP2) * z + kP3) * z + kP4;
  const double q = ((((z + kQ0) * z + kQ1) * z + kQ2) * z + kQ3) * z + kQ4;
  return base + ((x * (z * p / q) + tail) + x);
}

}  // namespace inverse_trig_internal

/// atan2(y, x) in [-pi, pi], within 2 ulp of std::atan2; the same signed zeros and pi for
/// x = -0. Non-finite arguments go to std::atan2.
inline double FastAtan2(double y, double x) {
  if (!std::isfinite(x) || !std::isfinite(y)) return std::atan2(y, x);
  const double ay = std::abs(y), ax = std::abs(x);
  // Folded onto the first octant: atan(min / max), then pi/2 minus it above the diagonal.
  const bool steep = ay > ax;
  double num = steep ? ax : ay, den = steep ? ay : ax;
  // Subnormal pairs scaled exactly by a power of two, so that 0.66 * den below is exact enough.
  if (den < 0x1p-900) num *= 0x1p900, den *= 0x1p900;
  double angle = den > 0 ? inverse_trig_internal::AtanOfRatio(num, den) : 0.0;
  // pi/2 and pi with their doubles' rounding errors put back.
  constexpr double kPiOver2 = 1.5707963267948966, kPiOver2Tail = 6.123233995736766e-17;
  constexpr double kPi = 3.141592653589793, kPiTail = 1.2246467991473532e-16;
  if (steep) angle = (kPiOver2 - angle) + kPiOver2Tail;
  if (std::signbit(x)) angle = (kPi - angle) + kPiTail;
  return std::copysign(angle, y);
}

}  // namespace parasim::physics
