// The campaign's random numbers: one stream per run, derived from the master seed and the run's
// index alone, so that any run can be re-run by itself and a campaign's result does not depend
// on how many runs go at once or in which order they finish.
//
// The generator is xoshiro256** (Blackman and Vigna, "Scrambled linear pseudorandom number
// generators", ACM TOMS 2021, physics/dryden.h's, the turbulence's), seeded through SplitMix64 as
// its authors advise; normal deviates by the Box-Muller transform. None is taken from <random>,
// whose distributions differ between standard libraries: the same campaign file gives the same runs
// with any compiler (to the last bit where the C library's log, sqrt and cos agree).
#pragma once

#include <cstdint>

#include "physics/dryden.h"

namespace parasim::campaign {

/// SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators", 2014):
/// one step from state x, returning the output and advancing x.
inline std::uint64_t SplitMix64(std::uint64_t* x) {
  std::uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// The seed of run `index` of a campaign with `master_seed`: distinct runs get unrelated seeds.
inline std::uint64_t RunSeed(std::uint64_t master_seed, std::uint64_t index) {
  std::uint64_t x = master_seed ^ (0x5851f42d4c957f2dULL * (index + 1));
  SplitMix64(&x);
  return SplitMix64(&x);
}

class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed) : generator_(seed) {}

  std::uint64_t Next() { return generator_.NextU64(); }
  /// Uniform in [0, 1), 53 random bits.
  double Uniform() { return generator_.NextUniform(); }
  /// Standard normal (Box-Muller; the second deviate of each pair is kept for the next call).
  double Normal();

 private:
  physics::Xoshiro256StarStar generator_;  // the turbulence's generator, seeded by SplitMix64
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace parasim::campaign
