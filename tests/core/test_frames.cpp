/// @file
/// @brief World-frame conventions.
#include "nav4d/core/frames.hpp"

#include <Eigen/Dense>

#include <gtest/gtest.h>

#include "nav4d/core/error.hpp"

namespace nav4d {
namespace {

TEST(Frames, GravityPointsDown) {
  EXPECT_LT(gravity_world(WorldFrame::kEnu).z(), 0);
  EXPECT_LT(gravity_world(WorldFrame::kNwu).z(), 0);
  EXPECT_GT(gravity_world(WorldFrame::kNed).z(), 0);
  for (auto f : {WorldFrame::kEnu, WorldFrame::kNed, WorldFrame::kNwu}) {
    const Eigen::Matrix3d r = rotation_from_enu(f);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
    // Gravity converts consistently between conventions.
    EXPECT_TRUE((r * gravity_world(WorldFrame::kEnu)).isApprox(gravity_world(f)));
    EXPECT_EQ(parse_world_frame(to_string(f)), f);
  }
  EXPECT_THROW((void)parse_world_frame("xyz"), InvalidArgument);
}

}  // namespace
}  // namespace nav4d
