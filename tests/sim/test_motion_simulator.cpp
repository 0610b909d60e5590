/// @file
/// @brief The never-stopping motions: the IMU readings integrate back to the ground truth, the
/// motion keeps its bounds (speed, yaw rate, the room's free space, never at rest), and a seed
/// gives the same recording.
#include <gtest/gtest.h>

#include <cmath>

#include "nav4d/core/error.hpp"
#include "nav4d/imu/ins_filter.hpp"
#include "nav4d/sim/motion_simulator.hpp"
#include "nav4d/spacetime/so3.hpp"

namespace nav4d::test {
namespace {

sim::MotionSettings noiseless(sim::MotionKind kind, std::uint64_t seed, double duration) {
  sim::MotionSettings m;
  m.kind = kind;
  m.seed = seed;
  m.duration_s = duration;
  m.noise.gyro_noise_density = m.noise.accel_noise_density = 1e-12;
  m.noise.gyro_random_walk = m.noise.accel_random_walk = 1e-12;
  m.gyro_bias_sigma = m.accel_bias_sigma = 0.0;
  return m;
}

TEST(MotionSimulator, ImuIntegratesBackToTheTruth) {
  for (auto kind : {sim::MotionKind::kHandheld, sim::MotionKind::kDrone}) {
    const auto rec = sim::simulate_motion(noiseless(kind, 3, 10.0));
    ASSERT_EQ(rec.imu.size(), rec.truth.size());
    // Midpoint strapdown from the true initial state.
    Eigen::Quaterniond q = rec.truth.front().q_world_body;
    Eigen::Vector3d v = *rec.truth.front().v_world, p = rec.truth.front().p_world;
    const Eigen::Vector3d g(0, 0, -9.80665);
    for (std::size_t i = 1; i < rec.imu.size(); ++i) {
      const double dt = static_cast<double>(rec.imu[i].t_ns - rec.imu[i - 1].t_ns) * 1e-9;
      const Eigen::Vector3d w = 0.5 * (rec.imu[i].gyro_radps + rec.imu[i - 1].gyro_radps);
      const Eigen::Quaterniond q1 = (q * spacetime::exp_so3(w * dt)).normalized();
      const Eigen::Vector3d a = 0.5 * (q * rec.imu[i - 1].accel_mps2 + q1 * rec.imu[i].accel_mps2) + g;
      p += v * dt + 0.5 * a * dt * dt;
      v += a * dt;
      q = q1;
    }
    const auto& end = rec.truth.back();
    EXPECT_LT((p - end.p_world).norm(), 0.02) << sim::to_string(kind);
    EXPECT_LT((v - *end.v_world).norm(), 0.005) << sim::to_string(kind);
    EXPECT_LT(spacetime::log_so3(q * end.q_world_body.conjugate()).norm(), 1e-4) << sim::to_string(kind);
  }
}

TEST(MotionSimulator, NeverStopsAndKeepsItsBoundsOnEverySeed) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    for (auto kind : {sim::MotionKind::kHandheld, sim::MotionKind::kDrone}) {
      sim::MotionSettings m;
      m.kind = kind;
      m.seed = seed;
      m.duration_s = 120.0;
      const auto rec = sim::simulate_motion(m);
      double vmin = 1e9, vmax = 0, wmax = 0;
      for (std::size_t i = 0; i < rec.truth.size(); ++i) {
        const auto& t = rec.truth[i];
        vmin = std::min(vmin, t.v_world->norm());
        vmax = std::max(vmax, t.v_world->norm());
        wmax = std::max(wmax, (t.q_world_body * (rec.imu[i].gyro_radps - *t.gyro_bias)).z());
        // Inside the room, 1.5 m clear of the objects along the walls (all beyond |x| or |y| of 4.6).
        EXPECT_LT(std::max(std::abs(t.p_world.x()), std::abs(t.p_world.y())), 3.1) << seed;
        EXPECT_GT(t.p_world.z(), 0.5);
        EXPECT_LT(t.p_world.z(), 2.5);
      }
      EXPECT_LE(vmax, m.max_speed_mps + 1e-9) << seed;
      EXPECT_GT(vmin, 0.2) << seed << " " << sim::to_string(kind);
      EXPECT_LE(wmax, 1.25) << seed;  // yaw rate (world z) within 60 deg/s plus roll/pitch coupling
    }
  }
  const auto a = sim::simulate_motion({});
  const auto b = sim::simulate_motion({});
  ASSERT_EQ(a.imu.size(), b.imu.size());
  EXPECT_EQ(a.imu[777].accel_mps2, b.imu[777].accel_mps2);
  EXPECT_THROW((void)sim::parse_motion_kind("bicycle"), InvalidArgument);
  sim::MotionSettings bad;
  bad.duration_s = -1;
  EXPECT_THROW((void)sim::simulate_motion(bad), InvalidArgument);
}

}  // namespace
}  // namespace nav4d::test
