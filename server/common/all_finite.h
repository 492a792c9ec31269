// Whether every value of an array is finite, as one branch-free loop the compiler vectorises:
// x * 0 is +-0 for a finite x and NaN otherwise, so or-ing the bits of x_i * 0 sets every
// exponent bit exactly when some x_i is not finite (the zeros contribute the sign bit at most).
// A floating-point probe (the sum of x_i * 0) would be a chain of dependent additions, one per
// value, and a per-value test a branch each. The residual of every integrator call is checked so.
#pragma once

#include <cstdint>
#include <cstring>

namespace parasim {

inline bool AllFinite(const double* values, int count) {
  constexpr std::uint64_t kExponentBits = 0x7ff0000000000000ULL;
  std::uint64_t bits_or = 0;
  for (int i = 0; i < count; ++i) {
    const double zero_or_nan = values[i] * 0.0;
    std::uint64_t bits;
    std::memcpy(&bits, &zero_or_nan, sizeof bits);
    bits_or |= bits;
  }
  return (bits_or & kExponentBits) != kExponentBits;
}

}  // namespace parasim
