// Tests of server/physics/wind.cc: linear between rows, held beyond the ends, calm by default.
#include "physics/wind.h"

#include <gtest/gtest.h>

#include <vector>

namespace parasim::physics {
namespace {

WindProfile ThreeRows() { return WindProfile({{0, 2, -1}, {1000, 6, 3}, {5000, 10, -5}}); }

TEST(WindProfile, DefaultIsCalm) {
  const WindProfile wind;
  EXPECT_TRUE(wind.calm());
  EXPECT_EQ(wind.VelocityE(3000), Eigen::Vector3d::Zero());
}

TEST(WindProfile, ReproducesItsRows) {
  const WindProfile wind = ThreeRows();
  EXPECT_FALSE(wind.calm());
  ASSERT_EQ(wind.samples().size(), 3u);
  for (const WindSample& s : wind.samples()) {
    EXPECT_EQ(wind.VelocityE(s.altitude_m), Eigen::Vector3d(s.north_m_s, s.east_m_s, 0));
  }
}

TEST(WindProfile, InterpolatesLinearly) {
  const WindProfile wind = ThreeRows();
  const Eigen::Vector3d v = wind.VelocityE(250);  // a quarter of the way from 0 to 1000 m
  EXPECT_NEAR(v.x(), 3.0, 1e-12);
  EXPECT_NEAR(v.y(), 0.0, 1e-12);
  EXPECT_EQ(v.z(), 0.0);
  const Eigen::Vector3d w = wind.VelocityE(4000);  // three quarters from 1000 to 5000 m
  EXPECT_NEAR(w.x(), 9.0, 1e-12);
  EXPECT_NEAR(w.y(), -3.0, 1e-12);
}

TEST(WindProfile, HoldsTheEndRowsBeyondTheEnds) {
  const WindProfile wind = ThreeRows();
  EXPECT_EQ(wind.VelocityE(-50), Eigen::Vector3d(2, -1, 0));
  EXPECT_EQ(wind.VelocityE(12000), Eigen::Vector3d(10, -5, 0));
}

TEST(WindProfile, OneRowIsUniform) {
  const WindProfile wind({{800, 4, 7}});
  EXPECT_EQ(wind.VelocityE(0), Eigen::Vector3d(4, 7, 0));
  EXPECT_EQ(wind.VelocityE(9000), Eigen::Vector3d(4, 7, 0));
}

TEST(WindProfileDeathTest, AbortsOnNonIncreasingAltitude) {
  EXPECT_DEATH(WindProfile({{100, 0, 0}, {100, 1, 1}}), "increase strictly");
}

}  // namespace
}  // namespace parasim::physics
