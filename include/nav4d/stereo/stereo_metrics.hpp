/// @file
/// @brief Middlebury stereo metrics: bad-0.5/1/2/4 (%), invalid pixels count as bad; density,
/// average and RMS error over the evaluated pixels.
#pragma once

#include <opencv2/core.hpp>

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

}  // namespace nav4d::stereo
