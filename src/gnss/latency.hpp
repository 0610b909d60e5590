/// @file
/// @brief The GNSS fixes' latency, measured from the data (private to gnss): against the vehicle
/// speed, or against the IMU's acceleration along a first pass; and the scale of a CAN speed.
#pragma once
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "nav4d/core/frames.hpp"
#include "nav4d/imu/imu_types.hpp"
#include "nav4d/imu/positioner4d.hpp"

namespace nav4d::gnss::detail {

/// Nanoseconds (stamps, their differences) in seconds.
inline double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

/// CAN speed * scale = GNSS ground speed: the median ratio where both exceed 3 m/s, each fix
/// against the speed `lag_s` before its arrival.
double speed_scale(const imu::Recording& rec, double lag_s);

/// The fix latency from the vehicle speed (not delayed): the d in [0, max_s] for which the
/// fixes' ground speeds best match the speed d earlier (a scale fitted per d). nullopt with fewer
/// than 20 fixes above min_speed inside the speed log. Returns the delay and the rms residual.
std::optional<std::pair<double, double>> latency_from_speed(const std::vector<imu::SpeedSample>& speed,
                                                            const std::vector<imu::GnssFix>& fixes, double min_speed,
                                                            double max_s, double* scale_out = nullptr);

/// The fix latency from the acceleration: each fix's velocity difference to its neighbours (the
/// mean acceleration over their span, at arrival times) against the IMU's world-frame
/// acceleration (attitude of a first pass) averaged over the same span moved `d` earlier; the d
/// in [0, max_s] with the least squared difference (a constant offset removed). nullopt with
/// fewer than 20 usable fixes. Returns the delay and the rms residual.
std::optional<std::pair<double, double>> latency_from_acceleration(const imu::Recording& run_rec,
                                                                   const imu::Trajectory4D& pass, WorldFrame frame,
                                                                   const std::vector<imu::GnssFix>& fixes,
                                                                   double gravity, double min_speed, double max_s);

}  // namespace nav4d::gnss::detail
