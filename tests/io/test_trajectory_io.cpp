/// @file
/// @brief TUM and trajectory4d.csv round trips and errors.
#include "nav4d/io/trajectory_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "nav4d/core/error.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::io {
namespace {

TEST(Tum, RoundTrip) {
  const auto d = test::fresh_dir();
  StampedTrajectory t;
  for (int i = 0; i < 5; ++i) {
    t.push_back({1'403'715'523'912'140'000LL + i * 5'000'000LL, Eigen::Vector3d(i, -i, 0.5 * i),
                 Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()))});
  }
  write_tum(d / "t.tum", t);
  const auto back = read_trajectory(d / "t.tum");
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back[i].t_ns, t[i].t_ns);  // 9 decimals of seconds keep nanoseconds
    EXPECT_LT((back[i].p - t[i].p).norm(), 1e-6);
    EXPECT_LT(back[i].q.angularDistance(t[i].q), 1e-5);
  }
}

TEST(Tum, BadRowsNameFileAndLine) {
  const auto d = test::fresh_dir();
  test::write_text(d / "a.tum", "# c\n1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n");
  EXPECT_THAT([&] { (void)read_trajectory(d / "a.tum"); },
              ::testing::ThrowsMessage<ParseError>(::testing::AllOf(::testing::HasSubstr("a.tum:3"),
                                                                    ::testing::HasSubstr("expected 8"))));
  test::write_text(d / "b.tum", "1.0 0 0 0 0 0 0 2\n");
  EXPECT_THAT([&] { (void)read_trajectory(d / "b.tum"); },
              ::testing::ThrowsMessage<ParseError>(::testing::HasSubstr("quaternion norm")));
  test::write_text(d / "c.tum", "2.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n");
  EXPECT_THROW((void)read_trajectory(d / "c.tum"), ParseError);
}

TEST(Trajectory4d, RoundTrip) {
  const auto d = test::fresh_dir();
  std::vector<imu::Pose4D> poses(3);
  for (int i = 0; i < 3; ++i) {
    auto& p = poses[static_cast<std::size_t>(i)];
    p.t_ns = 1'000'000'000LL * (i + 1);
    p.p = {0.1 * i, 0.2, 0.3};
    p.v = {0.5, 0, 0};
    p.speed = 0.5;
    p.gamma = 1.1547;
    p.tau = p.gamma;
    p.t_zeta = 0.1;
    p.zeta = i;
    p.angles = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
    p.flags = imu::kFlagAtRest | imu::kFlagMagUsed;
  }
  write_trajectory4d(d / "t.csv", poses);
  const auto back = read_trajectory4d(d / "t.csv");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[2].t_ns, poses[2].t_ns);
  EXPECT_NEAR(back[2].angles.phi_p, 0.6, 1e-9);
  EXPECT_EQ(back[1].flags, poses[1].flags);
}

}  // namespace
}  // namespace nav4d::io
