/// @file
/// @brief The per-pixel kernels of perception over time (private to the perception module): the
/// depth limit, the depth gradient, the dynamic depth map's prediction, the rotation's image
/// motion (the optical flow's prior), the motion maps of a frame pair (dynamic depth residual,
/// sensor map, unexplained scene flow, its significance and the moving mask) and the points of a
/// frame for the 4D cloud.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "nav4d/perception/cloud4d.hpp"
#include "nav4d/perception/perception_settings.hpp"
#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::perception::detail {

inline constexpr float kInf = std::numeric_limits<float>::infinity();

/// The rectified left camera's back-projection: the 3-D point of pixel (u, v) at depth z (the
/// focal length's reciprocal kept: the per-pixel loops make two per pixel).
struct BackProjector {
  explicit BackProjector(const stereo::StereoCalib& c) : inv_f(1.0 / c.f), cx(c.cx0), cy(c.cy) {}
  [[nodiscard]] Eigen::Vector3d operator()(double u, double v, double z) const {
    const double s = z * inv_f;
    return {(u - cx) * s, (v - cy) * s, z};
  }
  double inv_f, cx, cy;
};

/// std::lround for pixel coordinates, inlined (lround is a library call, and the per-pixel loops
/// make two per pixel): the same integer for x > -0.5; -1 (off the image, as any negative) at or
/// below it and for NaN.
inline int pixel_round(double x) {
  if (!(x > -0.5)) return -1;
  if (x >= 2e9) return std::numeric_limits<int>::max();
  return static_cast<int>(x + 0.5);
}

/// The image in gray (itself when it has one channel).
[[nodiscard]] cv::Mat gray_of(const cv::Mat& img);

/// Depths beyond `max_depth_m` made invalid (inf) in place; returns the share of valid pixels.
double limit_depth(cv::Mat& depth, double max_depth_m);

/// Per pixel, the larger of the depth map's central differences along x and y (m per pixel);
/// one-sided next to an invalid neighbour, 0 where both neighbours along an axis are invalid.
[[nodiscard]] cv::Mat depth_gradient(const cv::Mat& depth);

/// The dynamic depth map's prediction: the previous depth moved by the ego-motion t_cur_prev
/// (previous camera in the current one), z-buffer splat to the nearest pixel (CV_32F, inf none).
[[nodiscard]] cv::Mat predict_depth(const cv::Mat& prev_depth, const Eigen::Isometry3d& t_cur_prev,
                                    const stereo::StereoCalib& c);

/// The image motion (current -> previous pixel, CV_32FC2) of the rotation alone between the two
/// camera frames: pixel x of the current view sees the ray K^-1 x, which the previous camera
/// sees as R_prev_cur K^-1 x. Translation would need the depth; at camera rates it is small.
[[nodiscard]] cv::Mat rotation_flow(const Eigen::Matrix3d& r_prev_cur, const stereo::StereoCalib& c, int w, int h);

/// The largest image motion of the rotation alone over the image's corners and centre, px
/// (infinite when the camera turned by 90 degrees or more).
[[nodiscard]] double rotation_shift_px(const Eigen::Matrix3d& r_prev_cur, const stereo::StereoCalib& c, int w, int h);

/// What the motion maps of a frame pair read: the two depths, the prediction of the current one
/// from the previous, the optical flow (current -> previous), the flow's rotation prior (empty:
/// none), the previous depth's gradient and the two camera poses.
struct FramePair {
  const cv::Mat& depth;
  const cv::Mat& prev_depth;
  const cv::Mat& predicted_depth;
  const cv::Mat& flow;
  const cv::Mat& prior;
  const cv::Mat& prev_gradient;
  const Eigen::Isometry3d& t_world_cam;
  const Eigen::Isometry3d& prev_t_world_cam;
  double dt_s;
};

/// The motion maps of a frame pair (the fields of FrameResult of the same names).
struct MotionMaps {
  cv::Mat residual;          ///< depth - predicted (CV_32F, NaN where either is missing)
  cv::Mat sensor_flow;       ///< CV_32FC3 m/s relative to the sensor
  cv::Mat unexplained_flow;  ///< CV_32FC3 m/s, ego-motion removed
  cv::Mat significance;      ///< CV_32F Mahalanobis distance of that change
  cv::Mat moving;            ///< CV_8U 255 where the change is significant and large enough
  double median_abs_residual_m = 0;
  std::size_t with_change = 0;  ///< pixels with a positional change
};

/// The dynamic depth residual and the per-pixel positional change of every pixel's scene point
/// (correspondence from the optical flow, uncertainty from the stereo and flow noise, moving
/// where significant), rows in parallel.
[[nodiscard]] MotionMaps motion_maps(const FramePair& in, const stereo::StereoCalib& calib,
                                     const PerceptionSettings& s);

/// A frame's points for the 4D cloud: every `stride`-th pixel with a depth, in the world, coloured
/// from `color` (BGR; empty: from `gray`), moving where `moving` is set.
[[nodiscard]] std::vector<Cloud4D::Point> cloud_points(const cv::Mat& depth, const cv::Mat& gray, const cv::Mat& color,
                                                       const cv::Mat& moving, const Eigen::Isometry3d& t_wc,
                                                       const stereo::StereoCalib& calib, int stride);

}  // namespace nav4d::perception::detail
