/// @file
/// @brief Middlebury stereo metrics: bad-0.5/1/2/4 (%), invalid pixels count as bad; density,
/// average and RMS error over the evaluated pixels.
#pragma once

#include <opencv2/core.hpp>

#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::stereo {

struct StereoMetrics {
  double bad05 = 0, bad1 = 0, bad2 = 0, bad4 = 0;  ///< % of evaluated pixels
  double invalid = 0;                              ///< % of evaluated pixels left invalid
  double density = 0;                              ///< % of evaluated pixels with an estimate
  double avg_err = 0;                              ///< px, over valid estimates
  double rms_err = 0;
  std::size_t evaluated = 0;
};

/// Compares `est` with `gt` (both CV_32F, inf = unknown) on pixels where gt is finite and
/// `mask` (CV_8U, optional) is 255. Throws InvalidArgument on size mismatch.
[[nodiscard]] StereoMetrics evaluate_disparity(const cv::Mat& est, const cv::Mat& gt, const cv::Mat& mask = cv::Mat());

/// Depth errors of a disparity map against exact truth (simulated pairs).
struct DepthErrors {
  double median_abs_m = 0.0;      ///< median |z - z_true| over pixels valid in both (NaN if none)
  double median_rel = 0.0;        ///< median |z - z_true| / z_true (NaN if none)
  double share_within_5pc = 0.0;  ///< share of valid pixels within 5 % of the true depth
  double valid_share = 0.0;       ///< share of pixels with an estimate
  double bad2_percent = 0.0;      ///< Middlebury bad-2.0 on the disparity (invalid = bad)
};
/// The medians are upper medians (core/statistics.hpp). Throws InvalidArgument on size mismatch.
[[nodiscard]] DepthErrors depth_errors(const cv::Mat& disparity, const cv::Mat& true_depth, const StereoCalib& calib);

}  // namespace nav4d::stereo
