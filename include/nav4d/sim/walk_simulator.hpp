/// @file
/// @brief A physically consistent IMU + magnetometer recording of a walk with ground truth:
/// stationary start, stops, turns, stairs, gait bob and sway; EuRoC noise model by default;
/// deterministic per seed. nav4d's built-in default input and the source of its test fixtures.
#pragma once

#include <cstdint>
#include <memory>

#include "nav4d/imu/imu_types.hpp"
#include "nav4d/imu/recording_source.hpp"

namespace nav4d::sim {

struct WalkSettings {
  std::uint64_t seed = 1;
  double duration_s = 120.0;
  double imu_rate_hz = 200.0;
  double mag_rate_hz = 50.0;
  double initial_rest_s = 3.0;
  double cruise_min_mps = 0.35;  ///< horizontal walking speed range
  double cruise_max_mps = 0.55;
  double move_min_s = 8.0;  ///< time between stops
  double move_max_s = 15.0;
  double stop_min_s = 1.0;  ///< stop length
  double stop_max_s = 2.0;
  double ramp_s = 1.0;                                 ///< speed-up / slow-down time
  double stairs_probability = 0.3;                     ///< share of walking segments on stairs
  double stairs_slope = 0.35;                          ///< rise over run on stairs
  double bob_amplitude_m = 0.006;                      ///< vertical gait bob at walking speed
  double step_hz = 1.8;                                ///< step frequency
  double sway_amplitude_rad = 0.035;                   ///< roll and pitch sway at walking speed
  double max_turn_rad = 1.6;                           ///< largest single turn
  imu::ImuNoise noise;                                 ///< EuRoC ADIS16448 by default
  double gyro_bias_sigma = 0.002;                      ///< initial gyro bias spread, rad/s (turn-on, after calibration)
  double accel_bias_sigma = 0.01;                      ///< initial accel bias spread, m/s^2 (about 1 mg)
  Eigen::Vector3d mag_field_enu_ut{0.0, 20.0, -43.0};  ///< Earth field, ENU, uT
  bool with_mag = true;
  void validate() const;
};

/// The walk generated chunk by chunk (chunk_s of IMU samples each, with their magnetometer
/// samples and truth): the same samples as simulate_walk, in bounded memory however long the walk.
class WalkSource final : public imu::RecordingSource {
 public:
  explicit WalkSource(const WalkSettings& settings, double chunk_s = 60.0);
  ~WalkSource() override;
  WalkSource(const WalkSource&) = delete;
  WalkSource& operator=(const WalkSource&) = delete;
  bool next(imu::Recording& chunk) override;
  [[nodiscard]] const imu::Recording& info() const override;
  [[nodiscard]] double progress() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Simulates the walk. The recording's truth has position, orientation, velocity and biases at
/// every IMU sample; its noise model is the settings' noise.
[[nodiscard]] imu::Recording simulate_walk(const WalkSettings& settings);

}  // namespace nav4d::sim
