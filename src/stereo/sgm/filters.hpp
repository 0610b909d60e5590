/// @file
/// @brief The disparity filters of a level (private to stereo).
#pragma once
#include <opencv2/core.hpp>

namespace nav4d {
class WorkerPool;
}

namespace nav4d::stereo::detail {

/// The 3x3 median over valid pixels of a disparity map (invalid = inf), in place, rows in parallel.
void median3_valid(cv::Mat& disp, WorkerPool& pool);

}  // namespace nav4d::stereo::detail
