/// @file
/// @brief The visual front end: corners on a grid tracked over time and across a rectified stereo
/// pair with pyramidal Lucas-Kanade (OpenCV), each track checked forward-backward, the stereo
/// match checked against the rectified epipolar line, and temporal outliers rejected by RANSAC on
/// the fundamental matrix, with the gyro's rotation as the tracks' first guess.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::vio {

struct TrackerSettings {
  int max_features = 200;  ///< tracks kept per frame
  int grid_cols = 8;       ///< detection grid: corners are sought per cell
  int grid_rows = 5;
  double min_distance_px = 18.0;  ///< between corners (new ones avoid existing tracks)
  double quality = 0.01;          ///< goodFeaturesToTrack quality level
  int klt_window = 15;            ///< LK window, px
  int klt_levels = 3;             ///< LK pyramid levels above the image
  double fb_max_px = 1.0;         ///< forward-backward distance above which a track is dropped
  double epipolar_max_px = 1.5;   ///< |v_left - v_right| of a stereo match on the rectified pair
  double min_disparity_px = 1.0;  ///< farther points carry no depth
  double ransac_px = 1.5;         ///< fundamental-matrix RANSAC threshold
  int border_px = 8;              ///< corners this close to the image edge are not used
  void validate() const;
};

/// One tracked corner in a rectified frame.
struct Feature {
  std::uint64_t id = 0;
  Eigen::Vector2d left;           ///< rectified left pixel
  std::optional<double> right_u;  ///< rectified right column (same row), if stereo-matched
  int age = 0;                    ///< frames this track has been seen before this one
};

struct FrameStats {
  std::size_t tracks = 0;    ///< features in the frame
  std::size_t tracked = 0;   ///< carried over from the previous frame
  std::size_t added = 0;     ///< new corners
  std::size_t lost = 0;      ///< previous tracks not found (LK failure, forward-backward, border)
  std::size_t rejected = 0;  ///< dropped by RANSAC
  std::size_t stereo = 0;    ///< features with a stereo match
  double ms_pyramid = 0, ms_temporal = 0, ms_detect = 0, ms_stereo = 0;  ///< wall time of the stages
};

struct TrackedFrame {
  std::int64_t t_ns = 0;
  std::vector<Feature> features;
  FrameStats stats;
};

/// Tracks corners through a sequence of rectified stereo pairs (the pair's calibration gives the
/// focal length and principal point used for the gyro prediction).
class StereoTracker {
 public:
  StereoTracker(const stereo::StereoCalib& calib, const TrackerSettings& settings = {});
  /// Next frame. `r_cur_prev` (optional): rotation from the previous rectified camera frame to
  /// this one (from the gyro), used to predict where each track lands. Images: 8-bit, one channel.
  TrackedFrame track(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right,
                     const std::optional<Eigen::Matrix3d>& r_cur_prev = std::nullopt);
  /// Forgets all tracks (after a gap): the next frame starts fresh.
  void reset();

 private:
  void match_stereo(const std::vector<cv::Mat>& left_pyr, const cv::Mat& right, std::vector<Feature>& feats) const;
  void detect(const cv::Mat& left, std::vector<Feature>& feats, std::size_t& added);
  stereo::StereoCalib calib_;
  TrackerSettings s_;
  std::vector<cv::Mat> prev_pyr_;
  std::vector<Feature> prev_;
  std::uint64_t next_id_ = 1;
};

}  // namespace nav4d::vio
