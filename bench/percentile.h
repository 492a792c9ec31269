// The percentiles the benchmarks print: the value below which the fraction `p` of the samples
// lie, the sample at index floor(p * n) of the sorted ones (the largest for p near 1); 0 for no
// samples.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace parasim::bench {

inline double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

}  // namespace parasim::bench
