/// @file
/// @brief The census transform and the image pyramid of the coarse-to-fine matcher (private to
/// stereo).
#pragma once
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>

#include "simd.hpp"

namespace nav4d {
class WorkerPool;
}

namespace nav4d::stereo::detail {

void census_row(const std::uint8_t* const* rows, int w, std::uint64_t* __restrict out);
cv::Mat census_padded(const cv::Mat& gray);
std::array<const std::uint8_t*, kCensusH> census_rows(const cv::Mat& padded, int y);
cv::Mat half_size(const cv::Mat& g, WorkerPool& pool);
cv::Mat to_gray(const cv::Mat& img);

}  // namespace nav4d::stereo::detail
