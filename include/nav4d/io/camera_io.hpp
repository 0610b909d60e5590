/// @file
/// @brief ASL/EuRoC camera folders (cam0/, cam1/): Kalibr-style sensor.yaml (pinhole intrinsics,
/// radial-tangential distortion, T_BS) and the frame list of data.csv, with rows whose image is
/// absent skipped and counted. Pure parsing: rectification lives in the stereo module.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace nav4d::io {

struct CameraSensor {
  int width = 0;
  int height = 0;
  std::array<double, 4> intrinsics{};                               ///< fu, fv, cu, cv (px)
  std::vector<double> distortion;                                   ///< radtan: k1, k2, p1, p2 (empty: none)
  Eigen::Isometry3d t_body_sensor = Eigen::Isometry3d::Identity();  ///< T_BS
};

struct CameraFrame {
  std::int64_t t_ns = 0;
  std::filesystem::path image;  ///< absolute or relative to the working folder
};

struct CameraFolder {
  CameraSensor sensor;
  std::vector<CameraFrame> frames;  ///< in time order, only those whose image exists
  std::size_t missing_images = 0;   ///< data.csv rows skipped because the PNG is absent
};

/// Reads cam/sensor.yaml; throws ParseError naming file, line and field for a missing or
/// malformed entry, or a camera model other than pinhole / distortion other than radtan.
[[nodiscard]] CameraSensor read_camera_yaml(const std::filesystem::path& file);

/// Reads a camera folder (sensor.yaml, data.csv, data/).
[[nodiscard]] CameraFolder read_camera_folder(const std::filesystem::path& dir);

/// Finds the folder holding cam0/ and cam1/ under an ASL recording (sequence folder, mav0 or the
/// folder itself); throws IoError if there is none.
[[nodiscard]] std::filesystem::path find_stereo_root(const std::filesystem::path& path);
/// The same for a recording that may have no cameras: nullopt where find_stereo_root throws.
[[nodiscard]] std::optional<std::filesystem::path> stereo_root_of(const std::filesystem::path& path);

}  // namespace nav4d::io
