/// @file
/// @brief nav4d's semi-global matcher: census transform, Hamming matching cost, aggregation
/// along 4 or 8 paths, winner-take-all with subpixel refinement, uniqueness and left-right
/// checks, optional speckle and median filtering. Coarse to fine by default: the whole disparity
/// range is searched on a downsampled pair, then each finer level searches only a band of
/// disparities around the coarser result (hierarchical SGM). Multithreaded; AVX2 or a portable
/// path chosen at run time. Buffers are kept and reused across frames of the same size. The
/// stages are private to the library (src/stereo/sgm/).
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "nav4d/core/enum_names.hpp"

namespace nav4d {
class WorkerPool;
}

namespace nav4d::stereo {

/// Where the left-right check takes the right view's disparities from.
enum class RightView {
  kSearch,    ///< each right pixel's own minimum over all disparities (Hirschmüller; strict)
  kFromLeft,  ///< the cheapest left winner landing on each right pixel (OpenCV's StereoSGBM)
};
inline constexpr EnumNames<RightView, 2> kRightViewNames{
    {{RightView::kSearch, "search"}, {RightView::kFromLeft, "left"}}};

struct SgmSettings {
  int min_disparity = 0;
  int num_disparities = 64;                   ///< search range [min, min + num), 1..256
  int paths = 8;                              ///< 4 or 8 aggregation directions
  int p1 = 16;                                ///< penalty for a disparity change of 1 (census cost units, 0..63)
  int p2 = 250;                               ///< penalty for larger changes
  bool adaptive_p2 = true;                    ///< P2 / (1 + |intensity step| / 8), at least P1 + 1
  int uniqueness_percent = 0;                 ///< best must beat the second best (|d - d_best| > 1) by this
  int lr_max_diff = 1;                        ///< left-right consistency tolerance in pixels; < 0 disables
  RightView right_view = RightView::kSearch;  ///< the right view of the left-right check
  int median = 3;                             ///< median filter size (0, 3 or 5)
  int speckle_window = 0;                     ///< remove connected regions smaller than this (0 disables)
  double speckle_range = 2.0;                 ///< disparity step that separates speckle regions
  int threads = 2;                            ///< worker threads (1..64)
  bool fill = false;                          ///< fill invalid pixels from the lower (farther) valid neighbour
  /// Coarse-to-fine levels: 0 searches the whole range at full resolution; L >= 1 searches it
  /// whole at 1/2^L of the size, then a band of `band` disparities per pixel at each finer level,
  /// placed around the coarser level's disparities (upsampled, 3x3 neighbourhood). Each level's
  /// images are the rounded 2x2 means of the finer ones (an odd last row or column taken twice).
  int levels = 1;
  int band = 16;  ///< disparities per pixel at the refined levels (multiple of 16, 16..256)
  /// Aggregation directions (4 or 8) at the coarsest level when levels >= 1; 0 = `paths`.
  int coarse_paths = 4;
  /// A refined level's winner on an edge of its band (not an end of the range) is invalid: the
  /// cost minimum may lie beyond the band.
  bool reject_band_edges = true;
  /// A winner at the largest disparity searched (or at min_disparity when it is above 0) is
  /// invalid: the scene point may be nearer (farther) than the range reaches.
  bool reject_range_ends = true;
  void validate(const cv::Size& size) const;
};

/// Result of one match: disparity in pixels (CV_32F, NaN-free; invalid = +inf) of the left view.
struct DisparityResult {
  cv::Mat disparity;
  double valid_share = 0.0;
  double compute_ms = 0.0;    ///< the whole match, the sum of the stages below
  double cost_ms = 0.0;       ///< pyramid, bands, census transforms and Hamming cost volumes
  double aggregate_ms = 0.0;  ///< path aggregation (both sweeps), less select_ms
  /// Winner-take-all, subpixel, uniqueness, left-right check: run row by row within the sweeps
  /// (each row by the sweep's thread that finishes it second), counted here as the longer of the
  /// two threads' selecting times.
  double select_ms = 0.0;
  double filter_ms = 0.0;  ///< median, speckle and fill filters (of the coarse levels too)
};

class SgmMatcher {
 public:
  explicit SgmMatcher(SgmSettings settings);
  ~SgmMatcher();
  SgmMatcher(SgmMatcher&&) noexcept;
  SgmMatcher& operator=(SgmMatcher&&) noexcept;
  /// Matches a rectified pair (8-bit gray or BGR, same size). Throws InvalidArgument on
  /// mismatched sizes, empty images or a disparity range wider than the image.
  DisparityResult match(const cv::Mat& left, const cv::Mat& right);
  /// Matches at full resolution searching only the band [bases(y, x), bases(y, x) + band) of
  /// disparity indices (relative to min_disparity) at each pixel, for example placed by
  /// band_bases() around a coarser or earlier disparity map; checks and filters as match().
  /// `bases` is CV_16S of the image size with values in [0, num_disparities - band].
  DisparityResult match_in_bands(const cv::Mat& left, const cv::Mat& right, const cv::Mat& bases);
  [[nodiscard]] const SgmSettings& settings() const { return s_; }
  /// Whether the AVX2 kernels run on this CPU.
  [[nodiscard]] static bool uses_avx2();
  /// Whether the Hamming costs use AVX-512's vector popcount (VPOPCNTQ) on this CPU; the
  /// environment variable NAV4D_NO_AVX512 (or NAV4D_NO_AVX2) turns it off.
  [[nodiscard]] static bool uses_vector_popcount();

 private:
  struct Impl;  ///< the volumes, band bases and worker threads, kept across frames (sgm_matcher.cpp)
  SgmSettings s_;
  std::unique_ptr<Impl> impl_;
};

/// The bands of a finer level from a coarse disparity map (CV_32F, inf = invalid, half the size
/// of `fine` rounded up, in coarse pixels): for each fine pixel the first disparity index
/// (relative to dmin) of its band of `band` over the fine range [dmin, dmin + dn). The band holds
/// the fine disparities 2 d of the coarse pixel under it and its 3x3 neighbours (invalid ones left
/// out) with a margin of 2 px, centred, when they fit; otherwise it is centred on the pixel's own
/// coarse disparity. Clamped to [0, dn - band]; a map without valid pixels centres every band on
/// the range. Row-major, fine.width x fine.height; rows on the pool's threads (none: this one).
[[nodiscard]] std::vector<std::int16_t> band_bases(const cv::Mat& coarse, cv::Size fine, int dmin, int dn, int band,
                                                   WorkerPool* pool = nullptr);

/// Fills invalid (inf) pixels along each row with the smaller of the nearest valid disparities to
/// the left and right (the background), as Middlebury's dense evaluation expects.
void fill_invalid(cv::Mat& disparity);

}  // namespace nav4d::stereo
