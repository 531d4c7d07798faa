// Wind profile and 1-cosine gust: shape, frame and direction convention
// (meteorological: direction the wind blows FROM; frame I x up, y east, z north).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "lib/errors.h"
#include "models/wind.h"

namespace lvlin {
namespace {

TEST(Wind, OneCosineGustShape) {
  const GustParams g{9.0, 3500.0, 400.0, 0.0};
  EXPECT_DOUBLE_EQ(OneCosineGustSpeed(g, 3500.0), 9.0);        // peak at the centre
  EXPECT_NEAR(OneCosineGustSpeed(g, 3300.0), 0.0, 1e-12);      // edges
  EXPECT_NEAR(OneCosineGustSpeed(g, 3700.0), 0.0, 1e-12);
  EXPECT_EQ(OneCosineGustSpeed(g, 3299.0), 0.0);               // outside
  EXPECT_EQ(OneCosineGustSpeed(g, 3701.0), 0.0);
  EXPECT_NEAR(OneCosineGustSpeed(g, 3400.0), 4.5, 1e-12);      // half-way up: A/2
  // At h - h0 + d/2 = d/8: A/2 (1 - cos(pi/4)).
  EXPECT_NEAR(OneCosineGustSpeed(g, 3350.0), 4.5 * (1 - std::cos(std::numbers::pi / 4)), 1e-12);
  // Symmetric about the centre.
  EXPECT_NEAR(OneCosineGustSpeed(g, 3560.0), OneCosineGustSpeed(g, 3440.0), 1e-12);
}

TEST(Wind, MeteorologicalDirectionInFrameI) {
  // A north wind (from 0 deg) blows towards the south: -z.
  EXPECT_TRUE(WindVelocityFromDirection(10.0, 0.0).isApprox(Eigen::Vector3d(0, 0, -10), 1e-15));
  // An east wind (from 90 deg) blows towards the west: -y.
  EXPECT_NEAR((WindVelocityFromDirection(10.0, 90.0) - Eigen::Vector3d(0, -10, 0)).norm(), 0.0,
              1e-12);
  // From the west (270 deg): towards +y (east).
  EXPECT_NEAR((WindVelocityFromDirection(10.0, 270.0) - Eigen::Vector3d(0, 10, 0)).norm(), 0.0,
              1e-12);
}

TEST(Wind, ProfileInterpolatesComponentsAndAddsGust) {
  // 10 m/s from the west at 0 m to 20 m/s from the west at 1000 m.
  WindField w({0.0, 1000.0}, {10.0, 20.0}, {270.0, 270.0});
  EXPECT_NEAR((w.VelocityInertial(500.0) - Eigen::Vector3d(0, 15, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((w.VelocityInertial(5000.0) - Eigen::Vector3d(0, 20, 0)).norm(), 0.0, 1e-12);
  w.SetGust({9.0, 500.0, 200.0, 270.0});
  EXPECT_NEAR(w.VelocityInertial(500.0).y(), 24.0, 1e-12);
  EXPECT_NEAR(w.Speed(500.0), 24.0, 1e-12);
  EXPECT_NEAR(w.VelocityInertial(700.0).y(), 17.0, 1e-12);
  // Direction change through north interpolates components, not the angle:
  // from 350 to 10 deg passes north (air moving -z), not south.
  const WindField turn({0.0, 100.0}, {10.0, 10.0}, {350.0, 10.0});
  const Eigen::Vector3d mid = turn.VelocityInertial(50.0);
  EXPECT_NEAR(mid.y(), 0.0, 1e-12);
  EXPECT_NEAR(mid.z(), -10.0 * std::cos(10.0 * std::numbers::pi / 180), 1e-12);
  EXPECT_TRUE(WindField().calm());
  EXPECT_EQ(WindField().VelocityInertial(100.0).norm(), 0.0);
}

TEST(Wind, BadInputNamesLocation) {
  try {
    WindField({0.0, 1000.0}, {5.0, -1.0}, {0.0, 0.0}, {"c.toml", 4, "environment.wind.speed_m_s"},
              {4, 5});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "c.toml:5: environment.wind.speed_m_s: wind speed must be finite and >= 0, got -1");
  }
  WindField w;
  try {
    w.SetGust({9.0, 3500.0, 0.0, 0.0}, {"c.toml", 9, "environment.gust.thickness_m"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "c.toml:9: environment.gust.thickness_m: gust thickness must be positive, got 0");
  }
}

}  // namespace
}  // namespace lvlin
