// Steady wind versus altitude (MODEL.md, "Atmosphere"): a table of horizontal wind, linear between
// rows, held constant beyond the ends. Wind is the air's velocity over the ground (the direction it
// blows towards), NED.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace parasim::physics {

struct WindSample {
  double altitude_m = 0;
  double north_m_s = 0;  ///< air velocity towards north
  double east_m_s = 0;   ///< air velocity towards east
};

class WindProfile {
 public:
  WindProfile() = default;  ///< calm
  /// samples: strictly increasing altitude (validated by the loader).
  explicit WindProfile(std::vector<WindSample> samples);

  /// Wind velocity in the Earth frame (NED, m/s) at altitude_m; the down component is zero.
  Eigen::Vector3d VelocityE(double altitude_m) const;
  bool calm() const { return samples_.empty(); }
  const std::vector<WindSample>& samples() const { return samples_; }

 private:
  std::vector<WindSample> samples_;
};

}  // namespace parasim::physics
