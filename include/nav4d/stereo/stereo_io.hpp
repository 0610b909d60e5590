/// @file
/// @brief Stereo file formats: Middlebury scenes (MiddEval3 calib.txt, 2001-2006 pairs), PFM
/// disparity maps, 16-bit depth PNG, binary PLY point clouds with colour, colour previews.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>

namespace nav4d::stereo {

/// Pinhole stereo calibration of a rectified pair (Middlebury convention).
struct StereoCalib {
  double f = 0.0;      ///< focal length, px
  double cx0 = 0.0;    ///< principal point x of the left camera, px
  double cy = 0.0;     ///< principal point y, px
  double doffs = 0.0;  ///< cx1 - cx0, px
  double baseline_m = 0.0;
  int ndisp = 0;  ///< search range suggested by the dataset (0: unknown)
  /// Depth in metres of a disparity d (px): baseline f / (d + doffs).
  [[nodiscard]] double depth_of(double d) const { return baseline_m * f / (d + doffs); }
};

/// Parses a MiddEval3 calib.txt (cam0, cam1, doffs, baseline in mm, ndisp; irregular whitespace
/// tolerated). Throws ParseError naming file:line and the key.
[[nodiscard]] StereoCalib read_middlebury_calib(const std::filesystem::path& file);

/// A stereo pair on disk.
struct StereoPair {
  cv::Mat left;
  cv::Mat right;
  std::optional<StereoCalib> calib;
};

/// Reads a left/right pair of PNGs (as BGR: grey replicated, palettes expanded, 16 bits cut to 8). Throws IoError
/// if a file is unreadable, InvalidArgument if sizes or channels differ.
[[nodiscard]] StereoPair read_pair(const std::filesystem::path& left, const std::filesystem::path& right,
                                   const std::optional<std::filesystem::path>& calib = std::nullopt);

/// PFM (Middlebury): single channel float, rows bottom to top, little-endian when scale < 0,
/// inf = unknown. Written atomically.
void write_pfm(const std::filesystem::path& file, const cv::Mat& disparity);
[[nodiscard]] cv::Mat read_pfm(const std::filesystem::path& file);

/// Reads a ground-truth disparity: PFM, or an 8/16-bit PNG (colour as grey) divided by `scale`
/// (0 = unknown).
[[nodiscard]] cv::Mat read_disparity(const std::filesystem::path& file, double scale = 1.0);

/// Depth in metres (CV_32F, +inf where the disparity is invalid or d + doffs <= 0).
[[nodiscard]] cv::Mat depth_from_disparity(const cv::Mat& disparity, const StereoCalib& calib);

/// 16-bit PNG depth in millimetres, 0 = invalid (or beyond 65.535 m).
void write_depth_png(const std::filesystem::path& file, const cv::Mat& depth_m);
/// The scale of a map's preview: [min, 99th percentile] of its finite values ([0, 1] if none;
/// the upper end above the lower).
[[nodiscard]] std::pair<double, double> preview_range(const cv::Mat& values);
/// Colour preview of a float map with a colour bar and labels in `unit`; invalid pixels black.
void write_preview(const std::filesystem::path& file, const cv::Mat& values, double vmin, double vmax,
                   const std::string& unit);
/// Binary little-endian PLY (x y z float, red green blue uchar) of the valid pixels, camera frame
/// (x right, y down, z forward), metres. Returns the number of points.
std::size_t write_ply(const std::filesystem::path& file, const cv::Mat& depth_m, const cv::Mat& color,
                      const StereoCalib& calib);

}  // namespace nav4d::stereo
