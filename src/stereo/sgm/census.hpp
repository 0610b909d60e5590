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
/// One row of 8-bit BGR (channels 3) or BGRA (4) as grey, exactly as cv::cvtColor's
/// COLOR_BGR2GRAY of OpenCV 4.6: (3735 B + 19235 G + 9798 R + 2^14) >> 15.
void gray_row(const std::uint8_t* bgr, int channels, int w, std::uint8_t* out);
/// The matcher's grey input: 8-bit colour through gray_row on the pool's threads (cv::cvtColor's
/// first call in a process starts OpenCV's own threads, 3-5 ms of a cold match), grey as it is,
/// other depths through OpenCV.
cv::Mat to_gray(const cv::Mat& img, WorkerPool& pool);

}  // namespace nav4d::stereo::detail
