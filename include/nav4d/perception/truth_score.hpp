/// @file
/// @brief Perception scored against exact truth (simulated sequences): the moving mask against
/// the objects that move, the per-pixel world change and each region's velocity against theirs.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "nav4d/perception/perceiver.hpp"

namespace nav4d::perception {

/// The true world velocity of the object with an id if it moves, nullopt if it is static.
using MovingTruth = std::function<std::optional<Eigen::Vector3d>(std::uint16_t object_id)>;

struct TruthScore {
  /// Intersection over union of the estimated and the true moving pixels, over the pixels with a
  /// positional change; nullopt when neither has one.
  std::optional<double> mask_iou;
  std::vector<double> pixel_change_errors_mps;     ///< |unexplained change - true velocity| per pixel
  std::vector<double> region_velocity_errors_mps;  ///< per region on a moving object (majority vote)
};

/// The scores of a sequence's frames, gathered.
struct TruthTally {
  std::vector<double> mask_iou;  ///< of the frames that have one
  std::vector<double> pixel_change_errors_mps, region_velocity_errors_mps;
  void add(const TruthScore& score) {
    if (score.mask_iou) mask_iou.push_back(*score.mask_iou);
    pixel_change_errors_mps.insert(pixel_change_errors_mps.end(), score.pixel_change_errors_mps.begin(),
                                   score.pixel_change_errors_mps.end());
    region_velocity_errors_mps.insert(region_velocity_errors_mps.end(), score.region_velocity_errors_mps.begin(),
                                      score.region_velocity_errors_mps.end());
  }
};

/// Scores a frame with a previous one (has_previous) against the renderer's object ids (CV_16U,
/// the frame's size). Throws InvalidArgument on a size mismatch.
[[nodiscard]] TruthScore score_frame(const FrameResult& frame, const cv::Mat& object_id, const MovingTruth& truth);

}  // namespace nav4d::perception
