/// @file
/// @brief Internal to io: Kalibr/EuRoC sensor.yaml loading shared by the IMU and camera readers.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <filesystem>

namespace nav4d::io::detail {

/// Loads a sensor.yaml (its OpenCV-style "%YAML:1.0" line is not YAML 1.2 and is skipped).
YAML::Node load_sensor_yaml(const std::filesystem::path& file);
/// n[key] as a finite number > 0; ParseError naming file, line and key otherwise.
double yaml_positive(const YAML::Node& n, const char* key, const std::filesystem::path& file);
/// T_BS.data as a 4x4 row-major transform; ParseError if it is not 16 numbers.
Eigen::Isometry3d yaml_transform(const YAML::Node& n, const std::filesystem::path& file);

}  // namespace nav4d::io::detail
