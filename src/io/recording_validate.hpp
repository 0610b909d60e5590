/// @file
/// @brief Private helpers shared by the recording readers.
#pragma once

#include <string>

#include "nav4d/imu/imu_types.hpp"

namespace nav4d::io::detail {

/// Appends an IMU sample read at file:line, enforcing strictly increasing stamps. An exact repeat
/// of the previous sample is dropped and counted when allowed; any other repeated or decreasing
/// stamp throws ParseError.
void append_imu(imu::Recording& rec, const imu::ImuSample& s, const std::string& file, std::size_t line,
                bool drop_exact_duplicates);
/// Appends a magnetometer sample with the same rules (duplicates are dropped silently-counted).
void append_mag(imu::Recording& rec, const imu::MagSample& m, const std::string& file, std::size_t line);
/// Counts gaps (> 5x the median step) and checks the recording is usable (>= 2 IMU samples).
void finish_recording(imu::Recording& rec, const std::string& file);

}  // namespace nav4d::io::detail
