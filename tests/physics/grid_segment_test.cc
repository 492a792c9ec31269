#include "physics/grid_segment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace parasim::physics {
namespace {

// What the tables searched before: the first knot at or above x after the first knot.
std::size_t LowerBoundIndex(const std::vector<double>& knots, double x) {
  return static_cast<std::size_t>(std::lower_bound(knots.begin() + 1, knots.end(), x) -
                                  knots.begin());
}

// Every knot, its neighbouring doubles, the middle of every segment and random points inside
// the grid: the same segment as std::lower_bound.
void ExpectSameSegments(const std::vector<double>& knots, bool evenly_spaced) {
  const GridSegment segment(knots);
  EXPECT_EQ(segment.evenly_spaced(), evenly_spaced);
  std::vector<double> xs;
  for (std::size_t i = 0; i < knots.size(); ++i) {
    xs.push_back(knots[i]);
    xs.push_back(std::nextafter(knots[i], -1e300));
    xs.push_back(std::nextafter(knots[i], 1e300));
    if (i > 0) xs.push_back(0.5 * (knots[i - 1] + knots[i]));
  }
  std::mt19937_64 random(42);
  std::uniform_real_distribution<double> inside(knots.front(), knots.back());
  for (int k = 0; k < 20000; ++k) xs.push_back(inside(random));
  int checked = 0;
  for (double x : xs) {
    if (!(x > knots.front() && x < knots.back())) continue;
    ASSERT_EQ(segment.UpperIndex(x), LowerBoundIndex(knots, x)) << "x = " << x;
    ++checked;
  }
  EXPECT_GT(checked, 20000);
  EXPECT_EQ(segment.UpperIndex(std::numeric_limits<double>::quiet_NaN()), 1u);
}

std::vector<double> Even(double first, double step, int count) {
  std::vector<double> knots;
  for (int i = 0; i < count; ++i) knots.push_back(first + step * i);
  return knots;
}

TEST(GridSegment, EvenGridsOfTheMissionTablesGiveTheLowerBoundSegment) {
  ExpectSameSegments(Even(90.0, 2.5, 73), true);  // the capsule's table
  ExpectSameSegments(Even(0.0, 5.0, 37), true);   // the canopies' tables
  ExpectSameSegments(Even(-1.0, 0.1, 25), true);  // a step that is not a binary fraction
}

TEST(GridSegment, UnevenAndShortGridsGiveTheLowerBoundSegment) {
  ExpectSameSegments({0.0, 1.0, 1.5, 4.0, 9.0, 9.1, 30.0}, false);
  ExpectSameSegments({2.0, 7.0}, false);
  ExpectSameSegments({-3.0, 0.0, 3.0 + 1e-3}, false);
}

}  // namespace
}  // namespace parasim::physics
