/// @file
/// @brief A rectified stereo sequence from any source (an ASL folder, the simulator's renderer),
/// read frame by frame.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "nav4d/stereo/rectification.hpp"
#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::stereo {

struct StereoSequence {
  StereoCalib calib;                                             ///< of the rectified pair
  Eigen::Isometry3d t_body_cam = Eigen::Isometry3d::Identity();  ///< rectified left camera in the body
  std::vector<std::int64_t> stamps_ns;                           ///< camera clock, increasing
  std::size_t unmatched = 0;                                     ///< left images without a right one (not in stamps_ns)
  std::size_t missing = 0;  ///< rows of either camera's data.csv whose image file is absent (not in stamps_ns)
  /// Reads frame i; meant to be called with i increasing (a jump back restarts the source).
  /// Empty images mean unreadable.
  std::function<StereoPair(std::size_t i)> read;
  std::string name;  ///< for messages
};

/// The stereo pairs of an ASL/EuRoC folder holding cam0/ and cam1/: matched by stamp, rectified
/// (Rectifier), decoded one pair ahead on a background thread from the first frame asked for.
/// Throws IoError / ParseError for a missing or malformed calibration, InvalidArgument for a
/// rig that cannot be rectified.
/// With `shared`, pairs are handed to (and taken from) another reader of the same folder, the
/// sequence being `side` (0 or 1) of it.
[[nodiscard]] StereoSequence asl_sequence(const std::filesystem::path& stereo_root,
                                          std::shared_ptr<SharedPairs> shared = nullptr, int side = 0);

/// Writes a sequence as ASL camera folders root/cam0 and root/cam1 (sensor.yaml: pinhole, no
/// distortion, T_BS of the left camera and of the right one `baseline_m` along its x axis;
/// data.csv; data/<t_ns>.png), the layout asl_sequence reads back. Every file atomically.
/// Throws InvalidArgument if a frame cannot be read.
void write_asl_cameras(const StereoSequence& sequence, const std::filesystem::path& root);

}  // namespace nav4d::stereo
