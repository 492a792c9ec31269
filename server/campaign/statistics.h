// Summary statistics of a campaign's outcomes (pure functions, no I/O).
#pragma once

#include <vector>

namespace parasim::campaign {

struct ColumnSummary {
  int count = 0;  ///< finite values summarised
  double mean = 0;
  double sigma = 0;  ///< sample standard deviation (n - 1); 0 for fewer than two values
  double min = 0, max = 0;
  double p01 = 0, p50 = 0, p99 = 0;  ///< percentiles
};

/// Of the finite values (NaN marks a run that did not give the outcome, e.g. a failed run).
ColumnSummary Summarise(const std::vector<double>& values);

/// The p-th percentile (0..100) of sorted values, linear between order statistics (Hyndman and
/// Fan's definition 7, the default of R and NumPy).
double Percentile(const std::vector<double>& sorted, double p);

/// The k-sigma dispersion ellipse of points (north, east): centred on their mean, semi-axes k
/// times the square roots of the eigenvalues of their sample covariance, the major axis at
/// `orientation_deg` from north towards east, in [0, 180). For a bivariate normal the 3-sigma
/// ellipse holds 1 - exp(-9/2) = 98.9 % of the points.
struct Ellipse {
  double centre_north_m = 0, centre_east_m = 0;
  double semi_major_m = 0, semi_minor_m = 0;
  double orientation_deg = 0;
  int count = 0;
};
Ellipse DispersionEllipse(const std::vector<double>& north_m, const std::vector<double>& east_m,
                          double k_sigma);

/// Spearman's rank correlation of two columns (average ranks for ties), over the pairs where
/// both are finite; NaN for fewer than three pairs or a constant column.
double RankCorrelation(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace parasim::campaign
