/// @file
/// @brief A run's perception/ folder (docs/formats.md): the pictures of a frame, and at the end
/// regions.json, obstacles.json, map4d.ply and the summary's "perception".
#pragma once

#include <chrono>
#include <filesystem>
#include <future>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "nav4d/perception/perceiver.hpp"
#include "nav4d/perception/truth_score.hpp"

namespace nav4d::runfolder {

/// The summary's "truth" of a sequence scored against exact truth: the medians (0 for none) and counts.
[[nodiscard]] nlohmann::json to_json(const perception::TruthTally& tally);

/// A perception/ folder as a sequence is perceived into it: each pair pushed to the perceiver and
/// timed, the pictures of every `every`-th frame written (frames/<k>/: the left image, depth; after
/// the first frame the predicted depth, the dynamic depth residual, the moving mask, both sensor
/// maps), and at the end frames.json, obstacles.json (the tracks with two or more waypoints, for
/// `nav4d plan --obstacles`), regions.json (every moving region of every frame), map4d.ply and
/// the summary's "perception" (medians over the frames after the first, counts, times, files).
class PerceptionFolder {
 public:
  PerceptionFolder(std::filesystem::path dir, perception::Perceiver& perceiver, int every);
  /// Waits for the last frame's pictures.
  ~PerceptionFolder();
  PerceptionFolder(const PerceptionFolder&) = delete;
  PerceptionFolder& operator=(const PerceptionFolder&) = delete;
  /// Perceives one rectified pair stamped `t_ns` (the perceiver's clock) from the camera pose
  /// `t_world_cam` moving at `v_world`; `t_trajectory_ns` is its time in frames.json.
  const perception::FrameResult& push(std::int64_t t_ns, std::int64_t t_trajectory_ns, const cv::Mat& left,
                                      const cv::Mat& right, const Eigen::Isometry3d& t_world_cam,
                                      const Eigen::Vector3d& v_world);
  /// The same for a frame matched already (perception::MatchAhead).
  const perception::FrameResult& push(perception::MatchedFrame frame, std::int64_t t_trajectory_ns,
                                      const Eigen::Isometry3d& t_world_cam, const Eigen::Vector3d& v_world);
  [[nodiscard]] std::size_t frames() const { return frames_.size(); }
  /// What the summary and regions.json keep of each frame (its images are written and let go).
  struct FrameDigest {
    std::int64_t t_ns = 0;
    bool has_previous = false;
    double moving_share = 0.0;
    double median_abs_residual_m = 0.0;
    std::vector<perception::Region> regions;
  };
  /// Writes frames.json, obstacles.json, regions.json and map4d.ply (after the last frame's
  /// pictures); returns the summary.
  [[nodiscard]] nlohmann::json finish(double c);

 private:
  std::filesystem::path dir_;
  perception::Perceiver& perceiver_;
  std::size_t every_;
  std::vector<FrameDigest> frames_;
  perception::FrameResult last_;
  nlohmann::json written_ = nlohmann::json::array();  ///< the frames with pictures
  double stereo_ms_ = 0.0, total_ms_ = 0.0;
  std::chrono::steady_clock::time_point opened_ = std::chrono::steady_clock::now();
  const perception::FrameResult& keep(perception::FrameResult r, std::int64_t t_trajectory_ns, const cv::Mat& left);
  /// A frame's pictures are written on a thread of their own while the next frames are
  /// perceived (one frame's at a time); what writing them threw comes out of the next push or
  /// finish.
  std::future<void> pictures_;
  void wait_pictures();
};

}  // namespace nav4d::runfolder
