/// @file
/// @brief Winner-take-all selection of one row with subpixel refinement, uniqueness and the
/// left-right check (private to stereo).
#pragma once
#include <cstdint>
#include <vector>

#include "nav4d/stereo/sgm_matcher.hpp"
#include "simd.hpp"

namespace nav4d::stereo::detail {

/// Winner takes all on one row: the sum of both sweeps' costs, the left disparities with subpixel
/// parabola and the uniqueness test, and the left-right check (invalid = inf). Pixels are dp
/// entries apart; entry k of pixel x is disparity index b[x] + k (b = 0 without a band), of which
/// the first `lanes` are real. The right view's winners (right pixel xr sees left pixel
/// xr + d + dmin):
///  - search: the minimum over the disparities searched for every right pixel, as in
///    Hirschmüller's paper;
///  - from the left: right pixel xr keeps the disparity of the cheapest left pixel whose winner
///    lands on it, as OpenCV's StereoSGBM does (cheaper, more permissive).
/// With a band and `reject_edges`, a winner on an edge of its band that is not an end of the
/// range [0, range) is invalid; with `reject_ends`, one on the last index of the range, or on the
/// first when dmin > 0. `max_total` bounds the summed costs.
struct SelectParams {
  int w = 0;
  int lanes = 0;  ///< real entries per pixel
  int dp = 0;     ///< entries per pixel
  int span = 0;   ///< the padded full range
  int range = 0;  ///< disparities of the level
  int dmin = 0;
  int max_total = 0;
  bool reject_edges = false;
  bool reject_ends = false;
  int uniqueness = 0;
  int lr_max_diff = 0;
  bool right_search = false;
};

/// One thread's scratch for select_row: per pixel of the row the winner's index (-1: invalid)
/// and the subpixel parabola's numerator and denominator (0: none); the
/// right view's costs and winners with w + 2 span + dmin + 16 entries (entry xr at
/// xr + span + dmin + 16, so that the blocks of the search, and the 16 entries below the sliding
/// window's, stay inside).
struct SelectScratch {
  std::vector<int> best, num, den;
  std::vector<std::uint16_t> cost_r, disp_r;
  explicit SelectScratch(const SelectParams& p) {
    const auto n = static_cast<std::size_t>(p.w);
    best.resize(n);
    num.resize(n);
    den.resize(n);
    cost_r.resize(static_cast<std::size_t>(p.w + 2 * p.span + p.dmin + kLanes));
    disp_r.resize(cost_r.size());
  }
};

void select_row(const SelectParams& p, const std::uint16_t* __restrict sa, const std::uint16_t* __restrict sb,
                const std::int16_t* __restrict band_base, float* __restrict dl, SelectScratch& scratch);

}  // namespace nav4d::stereo::detail
