/// @file
/// @brief Rectification of a calibrated stereo rig (ASL/EuRoC cam0 + cam1) with OpenCV's
/// stereoRectify and initUndistortRectifyMap; the rectified focal length and baseline carry the
/// disparity to metric depth.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "nav4d/io/camera_io.hpp"
#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::stereo {

/// Precomputed rectification of one rig; built once, applied to every frame pair.
class Rectifier {
 public:
  /// Throws InvalidArgument if the cameras' resolutions differ or the baseline is ~0.
  Rectifier(const io::CameraSensor& left, const io::CameraSensor& right);
  /// Undistorts and rectifies a raw pair (8-bit, the calibrated size).
  [[nodiscard]] StereoPair rectify(const cv::Mat& left_raw, const cv::Mat& right_raw) const;
  /// The rectified pair's calibration (doffs = 0, baseline in metres).
  [[nodiscard]] const StereoCalib& calib() const { return calib_; }
  /// Pose of the rectified left camera in the body (IMU) frame: T_BS of cam0 times the
  /// rectifying rotation.
  [[nodiscard]] const Eigen::Isometry3d& t_body_rectified() const { return t_body_rect_; }
  [[nodiscard]] cv::Size size() const { return size_; }

 private:
  cv::Size size_;
  cv::Mat map0x_, map0y_, map1x_, map1y_;
  StereoCalib calib_;
  Eigen::Isometry3d t_body_rect_ = Eigen::Isometry3d::Identity();
};

}  // namespace nav4d::stereo
