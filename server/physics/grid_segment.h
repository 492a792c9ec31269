// The segment of a tabulated function's grid that holds an argument, found in constant time on
// an evenly spaced grid (every table of the reference mission is one) and by bisection on any
// other. Both give the segment std::lower_bound gives, so the interpolated values are the same
// bits either way.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace parasim::physics {

class GridSegment {
 public:
  GridSegment() = default;
  /// knots: strictly increasing, at least one.
  explicit GridSegment(std::vector<double> knots) : knots_(std::move(knots)) {
    const std::size_t n = knots_.size();
    if (n < 3) return;  // one segment at most: nothing to search
    const double step = (knots_.back() - knots_.front()) / static_cast<double>(n - 1);
    for (std::size_t i = 1; i < n; ++i) {
      // Evenly spaced to well within a step: the guess below is then off by one at most.
      if (std::abs((knots_[i] - knots_[i - 1]) - step) > 1e-6 * step) return;
    }
    inverse_step_ = 1.0 / step;
  }

  /// The index i of the segment [knots[i-1], knots[i]] with knots[i-1] < x <= knots[i], for
  /// knots.front() < x < knots.back() (the first knot at or above x after the first knot, as
  /// std::lower_bound finds it); for a NaN, 1, as std::lower_bound. At least two knots; the
  /// caller handles x outside that range.
  std::size_t UpperIndex(double x) const {
    const std::size_t last = knots_.size() - 1;
    if (inverse_step_ > 0) {
      // The guess is exact or one off; the two loops settle it on the condition itself.
      // Clamped before the conversion; a NaN takes segment 1, as std::lower_bound gives it.
      const double steps = (x - knots_.front()) * inverse_step_;
      std::size_t i = 1;
      if (steps >= static_cast<double>(last)) {
        i = last;
      } else if (steps > 0) {
        i = 1 + static_cast<std::size_t>(steps);
      }
      while (i > 1 && !(knots_[i - 1] < x)) --i;
      while (i < last && knots_[i] < x) ++i;
      return i;
    }
    return static_cast<std::size_t>(std::lower_bound(knots_.begin() + 1, knots_.end(), x) -
                                    knots_.begin());
  }

  bool evenly_spaced() const { return inverse_step_ > 0; }

 private:
  std::vector<double> knots_;
  double inverse_step_ = 0;  ///< 1 / spacing of an evenly spaced grid; 0 for any other
};

}  // namespace parasim::physics
