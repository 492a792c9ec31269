// Summary statistics against closed forms and published definitions.
#include "campaign/statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace parasim::campaign {
namespace {

TEST(Percentile, IsHyndmanAndFanDefinitionSeven) {
  // R: quantile(c(1, 2, 3, 4, 10), c(0.01, 0.5, 0.99, 0.25)) = 1.04, 3, 9.76, 2.
  const std::vector<double> v = {1, 2, 3, 4, 10};
  EXPECT_NEAR(Percentile(v, 1), 1.04, 1e-12);
  EXPECT_NEAR(Percentile(v, 50), 3.0, 1e-12);
  EXPECT_NEAR(Percentile(v, 99), 9.76, 1e-12);
  EXPECT_NEAR(Percentile(v, 25), 2.0, 1e-12);
  EXPECT_EQ(Percentile({7.0}, 99), 7.0);
}

TEST(Summarise, MeanSampleSigmaAndIgnoresNan) {
  const ColumnSummary s = Summarise({2, 4, 4, 4, 5, 5, 7, 9, std::nan("")});
  EXPECT_EQ(s.count, 8);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sigma, std::sqrt(32.0 / 7.0), 1e-12);  // sum of squares 32, n - 1 = 7
  EXPECT_EQ(s.min, 2);
  EXPECT_EQ(s.max, 9);
  EXPECT_TRUE(std::isnan(Summarise({}).mean));
}

TEST(DispersionEllipse, AxesAndOrientationOfAKnownCovariance) {
  // Four points on the axes of an ellipse turned 30 deg from north towards east, semi-axes a and
  // b: their sample covariance (n - 1 = 3) has eigenvalues 2 a^2 / 3 and 2 b^2 / 3 along those
  // axes, so the k-sigma ellipse has semi-axes k a sqrt(2/3), k b sqrt(2/3) at 30 deg.
  const double a = 300, b = 100, angle = 30 * M_PI / 180;
  const double cn = 1000, ce = -50;  // centre
  std::vector<double> north, east;
  for (const auto& [u, v] :
       std::vector<std::pair<double, double>>{{a, 0}, {-a, 0}, {0, b}, {0, -b}}) {
    north.push_back(cn + u * std::cos(angle) - v * std::sin(angle));
    east.push_back(ce + u * std::sin(angle) + v * std::cos(angle));
  }
  const Ellipse e = DispersionEllipse(north, east, 3.0);
  EXPECT_EQ(e.count, 4);
  EXPECT_NEAR(e.centre_north_m, cn, 1e-9);
  EXPECT_NEAR(e.centre_east_m, ce, 1e-9);
  EXPECT_NEAR(e.semi_major_m, 3 * a * std::sqrt(2.0 / 3.0), 1e-9);
  EXPECT_NEAR(e.semi_minor_m, 3 * b * std::sqrt(2.0 / 3.0), 1e-9);
  EXPECT_NEAR(e.orientation_deg, 30.0, 1e-9);
}

TEST(RankCorrelation, MonotoneAndReversedAndTies) {
  EXPECT_NEAR(RankCorrelation({1, 2, 3, 4, 5}, {1, 8, 27, 64, 125}), 1.0, 1e-12);
  EXPECT_NEAR(RankCorrelation({1, 2, 3, 4, 5}, {5, 4, 3, 2, 1}), -1.0, 1e-12);
  // By hand: ranks x 1 2 3 4 5, y 2 1 4 3 5: 1 - 6 sum(d^2) / (n (n^2 - 1)) = 1 - 6 * 4 / 120.
  EXPECT_NEAR(RankCorrelation({1, 2, 3, 4, 5}, {20, 10, 40, 30, 50}), 0.8, 1e-12);
  EXPECT_TRUE(std::isnan(RankCorrelation({1, 2, 3}, {4, 4, 4})));
}

}  // namespace
}  // namespace parasim::campaign
