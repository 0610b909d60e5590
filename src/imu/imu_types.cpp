/// @file
/// @brief IMU data model helpers.
#include "nav4d/imu/imu_types.hpp"

#include <algorithm>

#include "nav4d/core/check.hpp"

namespace nav4d::imu {

void ImuNoise::validate() const {
  require_positive("gyro_noise_density", gyro_noise_density);
  require_positive("gyro_random_walk", gyro_random_walk);
  require_positive("accel_noise_density", accel_noise_density);
  require_positive("accel_random_walk", accel_random_walk);
  require_positive("mag_noise_ut", mag_noise_ut);
}

std::string_view to_string(RecordingFormat format) { return name_of(kRecordingFormatNames, format); }

double Recording::imu_rate_hz() const {
  if (imu.size() < 2) return 0.0;
  std::vector<std::int64_t> steps;
  steps.reserve(imu.size() - 1);
  for (std::size_t i = 1; i < imu.size(); ++i) steps.push_back(imu[i].t_ns - imu[i - 1].t_ns);
  auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return *mid > 0 ? 1e9 / static_cast<double>(*mid) : 0.0;
}

}  // namespace nav4d::imu
