/// @file
/// @brief nav4d's semi-global matcher: census transform, Hamming matching cost, aggregation
/// along 4 or 8 paths, winner-take-all with subpixel refinement, uniqueness and left-right
/// checks, optional speckle and median filtering. Multithreaded; AVX2 or a portable path chosen
/// at run time. Buffers are kept and reused across frames of the same size.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

namespace nav4d::stereo {

/// Where the left-right check takes the right view's disparities from.
enum class RightView {
  kSearch,     ///< each right pixel's own minimum over all disparities (Hirschmüller; strict)
  kFromLeft,   ///< the cheapest left winner landing on each right pixel (OpenCV's StereoSGBM)
};

struct SgmSettings {
  int min_disparity = 0;
  int num_disparities = 64;   ///< search range [min, min + num), 1..256
  int paths = 8;              ///< 4 or 8 aggregation directions
  int p1 = 12;                ///< penalty for a disparity change of 1 (census cost units, 0..63)
  int p2 = 300;               ///< penalty for larger changes
  bool adaptive_p2 = true;    ///< P2 / (1 + |intensity step| / 8), at least P1 + 1
  int uniqueness_percent = 0; ///< best must beat the second best (|d - d_best| > 1) by this
  int lr_max_diff = 1;        ///< left-right consistency tolerance in pixels; < 0 disables
  RightView right_view = RightView::kSearch;  ///< the right view of the left-right check
  int median = 3;             ///< median filter size (0, 3 or 5)
  int speckle_window = 0;     ///< remove connected regions smaller than this (0 disables)
  double speckle_range = 2.0; ///< disparity step that separates speckle regions
  int threads = 2;            ///< worker threads (1..64)
  bool fill = false;          ///< fill invalid pixels from the lower (farther) valid neighbour
  void validate(const cv::Size& size) const;
};

/// Result of one match: disparity in pixels (CV_32F, NaN-free; invalid = +inf) of the left view.
struct DisparityResult {
  cv::Mat disparity;
  double valid_share = 0.0;
  double compute_ms = 0.0;  ///< the whole match, the sum of the stages below
  double cost_ms = 0.0;       ///< census transforms and Hamming cost volume
  double aggregate_ms = 0.0;  ///< path aggregation (both sweeps)
  double select_ms = 0.0;     ///< winner-take-all, subpixel, uniqueness, left-right check
  double filter_ms = 0.0;     ///< median, speckle and fill filters
};

class SgmMatcher {
 public:
  explicit SgmMatcher(SgmSettings settings);
  /// Matches a rectified pair (8-bit gray or BGR, same size). Throws InvalidArgument on
  /// mismatched sizes, empty images or a disparity range wider than the image.
  DisparityResult match(const cv::Mat& left, const cv::Mat& right);
  [[nodiscard]] const SgmSettings& settings() const { return s_; }
  /// Whether the AVX2 kernels run on this CPU.
  [[nodiscard]] static bool uses_avx2();

 private:
  SgmSettings s_;
  std::size_t capacity_ = 0;                  // entries of each volume below
  std::unique_ptr<std::uint8_t[]> cost_;      // H x W x D
  std::unique_ptr<std::uint16_t[]> sum_a_;    // H x W x D, forward pass
  std::unique_ptr<std::uint16_t[]> sum_b_;    // H x W x D, backward pass
  std::vector<std::uint64_t> census_l_;
  std::vector<std::uint64_t> census_r_;
};

/// Fills invalid (inf) pixels along each row with the smaller of the nearest valid disparities to
/// the left and right (the background), as Middlebury's dense evaluation expects.
void fill_invalid(cv::Mat& disparity);

}  // namespace nav4d::stereo
