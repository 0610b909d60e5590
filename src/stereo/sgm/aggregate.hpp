/// @file
/// @brief Path aggregation of the cost volume (private to stereo).
#pragma once
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "nav4d/stereo/sgm_matcher.hpp"
#include "row_handoff.hpp"

namespace nav4d::stereo::detail {

/// A path direction (dx, dy) of the forward sweep; the backward sweep takes its opposite.
struct Dir {
  int dx;
  int dy;
};

/// One sweep of the cost volume along `dirs` (sweep_n; for bands of up to five vectors
/// sweep_band), handing its rows to the selection through `ho`.
void sweep(const std::uint8_t* cost, RowHandoff& ho, RowHandoff::Sweep& hs, const cv::Mat& gray, int w, int h, int dn,
           int dp, const std::int16_t* band_base, const std::vector<Dir>& dirs, bool forward, const SgmSettings& st);

}  // namespace nav4d::stereo::detail
