/// @file
/// @brief Middlebury metrics.
#include "nav4d/stereo/stereo_metrics.hpp"

#include <cmath>

#include "nav4d/core/error.hpp"

namespace nav4d::stereo {

StereoMetrics evaluate_disparity(const cv::Mat& est, const cv::Mat& gt, const cv::Mat& mask) {
  if (est.size() != gt.size() || est.type() != CV_32F || gt.type() != CV_32F) {
    throw InvalidArgument("estimate (" + std::to_string(est.cols) + "x" + std::to_string(est.rows) +
                          ") and ground truth (" + std::to_string(gt.cols) + "x" + std::to_string(gt.rows) +
                          ") must be float disparity maps of the same size");
  }
  if (!mask.empty() && mask.size() != gt.size()) throw InvalidArgument("mask size differs from the ground truth");
  StereoMetrics m;
  std::size_t n = 0, b05 = 0, b1 = 0, b2 = 0, b4 = 0, inv = 0;
  double sum = 0, sum2 = 0;
  for (int y = 0; y < gt.rows; ++y) {
    const float* g = gt.ptr<float>(y);
    const float* e = est.ptr<float>(y);
    const uchar* k = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    for (int x = 0; x < gt.cols; ++x) {
      if (!std::isfinite(g[x]) || (k && k[x] != 255)) continue;
      ++n;
      if (!std::isfinite(e[x])) {
        ++inv;
        ++b05, ++b1, ++b2, ++b4;
        continue;
      }
      const double err = std::abs(static_cast<double>(e[x]) - static_cast<double>(g[x]));
      b05 += err > 0.5;
      b1 += err > 1.0;
      b2 += err > 2.0;
      b4 += err > 4.0;
      sum += err;
      sum2 += err * err;
    }
  }
  m.evaluated = n;
  if (n == 0) return m;
  const double pct = 100.0 / static_cast<double>(n);
  m.bad05 = static_cast<double>(b05) * pct;
  m.bad1 = static_cast<double>(b1) * pct;
  m.bad2 = static_cast<double>(b2) * pct;
  m.bad4 = static_cast<double>(b4) * pct;
  m.invalid = static_cast<double>(inv) * pct;
  m.density = 100.0 - m.invalid;
  const std::size_t valid = n - inv;
  if (valid > 0) {
    m.avg_err = sum / static_cast<double>(valid);
    m.rms_err = std::sqrt(sum2 / static_cast<double>(valid));
  }
  return m;
}

}  // namespace nav4d::stereo
