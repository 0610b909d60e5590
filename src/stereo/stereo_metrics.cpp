/// @file
/// @brief Middlebury metrics.
#include "nav4d/stereo/stereo_metrics.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "nav4d/core/error.hpp"
#include "nav4d/core/statistics.hpp"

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

DepthErrors depth_errors(const cv::Mat& disparity, const cv::Mat& true_depth, const StereoCalib& calib) {
  if (disparity.size() != true_depth.size()) throw InvalidArgument("disparity and true depth differ in size");
  const cv::Mat z = depth_from_disparity(disparity, calib);
  std::vector<double> abs_err, rel_err;
  std::size_t within = 0, est = 0;
  for (int y = 0; y < z.rows; ++y) {
    for (int x = 0; x < z.cols; ++x) {
      const double zt = true_depth.at<float>(y, x);
      const double ze = z.at<float>(y, x);
      if (std::isfinite(ze)) ++est;
      if (!std::isfinite(zt)) continue;
      if (!std::isfinite(ze)) continue;
      abs_err.push_back(std::abs(ze - zt));
      rel_err.push_back(std::abs(ze - zt) / zt);
      if (rel_err.back() <= 0.05) ++within;
    }
  }
  DepthErrors e;
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  e.median_abs_m = upper_median_inplace(abs_err).value_or(kNone);
  e.median_rel = upper_median_inplace(rel_err).value_or(kNone);
  e.share_within_5pc = rel_err.empty() ? 0.0 : static_cast<double>(within) / static_cast<double>(rel_err.size());
  e.valid_share = static_cast<double>(est) / static_cast<double>(z.total());
  cv::Mat true_disp(true_depth.size(), CV_32F);
  for (int y = 0; y < z.rows; ++y) {
    for (int x = 0; x < z.cols; ++x) {
      const float zt = true_depth.at<float>(y, x);
      true_disp.at<float>(y, x) =
          std::isfinite(zt) ? static_cast<float>(calib.f * calib.baseline_m / static_cast<double>(zt) - calib.doffs)
                            : std::numeric_limits<float>::infinity();
    }
  }
  e.bad2_percent = evaluate_disparity(disparity, true_disp).bad2;
  return e;
}

}  // namespace nav4d::stereo
