/// @file
/// @brief The simulator is deterministic and physically consistent.
#include "nav4d/sim/walk_simulator.hpp"

#include <gtest/gtest.h>

#include "nav4d/core/error.hpp"
#include "nav4d/imu/ins_filter.hpp"

namespace nav4d::sim {
namespace {

TEST(WalkSimulator, DeterministicPerSeed) {
  WalkSettings w;
  w.duration_s = 20;
  const auto a = simulate_walk(w);
  const auto b = simulate_walk(w);
  ASSERT_EQ(a.imu.size(), b.imu.size());
  EXPECT_EQ(a.imu[1234].accel_mps2, b.imu[1234].accel_mps2);
  w.seed = 2;
  const auto c = simulate_walk(w);
  EXPECT_NE(a.imu[1234].accel_mps2, c.imu[1234].accel_mps2);
  EXPECT_EQ(a.imu.size(), 20u * 200u + 1u);
  EXPECT_EQ(a.truth.size(), a.imu.size());
  EXPECT_NEAR(static_cast<double>(a.mag.size()), 20.0 * 50.0, 2.0);
}

TEST(WalkSimulator, NoiseFreeImuIntegratesToTheTruth) {
  WalkSettings w;
  w.duration_s = 30;
  w.noise.gyro_noise_density = 1e-12;
  w.noise.gyro_random_walk = 1e-12;
  w.noise.accel_noise_density = 1e-12;
  w.noise.accel_random_walk = 1e-12;
  w.gyro_bias_sigma = 0;
  w.accel_bias_sigma = 0;
  const auto rec = simulate_walk(w);
  imu::InsFilter f(imu::InsSettings{});
  imu::NavState x0;
  x0.q = rec.truth[0].q_world_body;
  f.initialize(x0);
  for (std::size_t i = 0; i < rec.imu.size(); ++i) {
    f.integrate(rec.imu[i], i == 0 ? 0.0 : 1.0 / w.imu_rate_hz);
  }
  const auto& gt = rec.truth.back();
  // Midpoint strapdown on 200 Hz data of a smooth walk: millimetres over 30 s.
  EXPECT_LT((f.state().p - gt.p_world).norm(), 0.02);
  EXPECT_LT((f.state().v - *gt.v_world).norm(), 2e-3);
  EXPECT_LT(Eigen::AngleAxisd(f.state().q * gt.q_world_body.conjugate()).angle(), 1e-4);
}

TEST(WalkSimulator, StartsStationaryAndStops) {
  WalkSettings w;
  const auto rec = simulate_walk(w);
  for (int i = 0; i < 500; ++i) EXPECT_EQ(rec.truth[static_cast<std::size_t>(i)].v_world->norm(), 0.0);
  std::size_t still = 0;
  double vmax = 0;
  for (const auto& g : rec.truth) {
    still += g.v_world->norm() == 0.0;
    vmax = std::max(vmax, g.v_world->norm());
  }
  EXPECT_GT(still, 1000u);
  EXPECT_LT(vmax, 1.0);  // the built-in walk stays below the paper's c = 1 m/s
}

TEST(WalkSimulator, ValidatesSettings) {
  WalkSettings w;
  w.duration_s = -1;
  EXPECT_THROW((void)simulate_walk(w), InvalidArgument);
  w = WalkSettings{};
  w.cruise_max_mps = 0.1;
  EXPECT_THROW((void)simulate_walk(w), InvalidArgument);
}

}  // namespace
}  // namespace nav4d::sim
