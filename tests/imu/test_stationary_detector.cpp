/// @file
/// @brief Windowed stationary detector.
#include "nav4d/imu/stationary_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nav4d/core/error.hpp"

namespace nav4d::imu {
namespace {

TEST(StationaryDetector, RestIsDetectedAfterWindowAndHoldIn) {
  StationarySettings s;
  StationaryDetector d(s, 200.0, 0.03, 0.003, 9.81);
  std::mt19937 rng{1234};
  std::normal_distribution<double> n(0.0, 1.0);
  int first_rest = -1;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d a(0.03 * n(rng), 0.03 * n(rng), 9.81 + 0.03 * n(rng));
    const Eigen::Vector3d w(0.003 * n(rng), 0.003 * n(rng), 0.003 * n(rng));
    if (d.push(a, w) && first_rest < 0) first_rest = i;
  }
  // 0.2 s window (40 samples) then 10 samples hold-in.
  EXPECT_GE(first_rest, 40 + 10 - 2);
  EXPECT_LE(first_rest, 70);
  EXPECT_TRUE(d.at_rest());
  EXPECT_LT(d.statistic(), 15.0);
}

TEST(StationaryDetector, MotionIsNotRest) {
  StationaryDetector d(StationarySettings{}, 200.0, 0.03, 0.003, 9.81);
  bool any = false;
  for (int i = 0; i < 400; ++i) {
    const double t = i / 200.0;
    const Eigen::Vector3d a(0.5 * std::sin(2 * M_PI * 1.8 * t), 0, 9.81 + 0.8 * std::sin(2 * M_PI * 1.8 * t));
    const Eigen::Vector3d w(0.1 * std::cos(2 * M_PI * 0.9 * t), 0, 0.02);
    any = any || d.push(a, w);
  }
  EXPECT_FALSE(any);
}

TEST(StationaryDetector, ValidatesSettings) {
  StationarySettings s;
  s.window_s = 0;
  EXPECT_THROW(StationaryDetector(s, 200, 0.03, 0.003, 9.81), InvalidArgument);
  EXPECT_THROW(StationaryDetector(StationarySettings{}, 0.0, 0.03, 0.003, 9.81), InvalidArgument);
}

}  // namespace
}  // namespace nav4d::imu
