/// @file
/// @brief Indoor phone walks (the Indoor Location Competition 2.0 trace format) and their floors.
///
/// A trace is a tab-separated text file: `#` header lines (start time, site and floor ids, the
/// phone's sensors, the last one `#\tendTime:<ms>`) and data lines `<unix ms>\t<TYPE>\t<values>`
/// (docs/indoor.md lists the types). Accelerometer, gyroscope and calibrated magnetometer become
/// an `imu::Recording` in the phone's axes (Android: x right, y up the screen, z out of it);
/// waypoints are the surveyor's positions in floor metres (x right, y up from the bottom-left
/// corner of the floor image). Types the reader does not use are skipped and counted.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "nav4d/imu/imu_types.hpp"

namespace nav4d::io {

/// A surveyor's ground-truth position on the floor, metres.
struct Waypoint {
  std::int64_t t_ns = 0;
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
};

/// Android's fused orientation (TYPE_ROTATION_VECTOR): world (east, north, up) <- phone.
struct RotationVectorSample {
  std::int64_t t_ns = 0;
  Eigen::Quaterniond q_world_phone = Eigen::Quaterniond::Identity();
};

struct IndoorTrace {
  /// IMU (accelerometer and gyroscope at the accelerometer's stamps) and calibrated magnetometer;
  /// stamps are unix time in ns. format kIndoor, no truth (the waypoints are the truth).
  imu::Recording rec;
  std::vector<Waypoint> waypoints;  ///< sorted by time
  std::vector<RotationVectorSample> rotation_vector;
  std::string site_id, floor_id, floor_name;  ///< from the header, empty where absent
  /// Record types read but not used (Wi-Fi, beacons, uncalibrated streams, ...), with their count.
  std::map<std::string, std::size_t> skipped;
  std::size_t gyro_interpolated = 0;  ///< accelerometer stamps without a gyroscope record at the same stamp
};

/// Reads a trace. Throws IoError if the file cannot be opened, ParseError (file:line:field) for a
/// malformed record of a type it reads, and InvalidArgument for a trace without accelerometer,
/// gyroscope or magnetometer records.
[[nodiscard]] IndoorTrace read_indoor_trace(const std::filesystem::path& file);

/// Whether `file` looks like a trace: its first line is a `#\tstartTime:` header.
[[nodiscard]] bool is_indoor_trace(const std::filesystem::path& file);

/// A floor: floor_info.json's size and the floor image that spans it.
struct FloorInfo {
  std::filesystem::path dir;
  double width_m = 0, height_m = 0;
  std::filesystem::path image;  ///< floor_image.png (empty if absent)
};

/// Reads a floor folder holding floor_info.json (and floor_image.png). Throws IoError or
/// ParseError naming the file and field (e.g. a floor_info.json without map_info.width).
[[nodiscard]] FloorInfo read_floor_info(const std::filesystem::path& dir);

}  // namespace nav4d::io
