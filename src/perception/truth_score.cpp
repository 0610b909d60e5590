/// @file
/// @brief Perception against exact truth.
#include "nav4d/perception/truth_score.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "nav4d/core/error.hpp"

namespace nav4d::perception {

TruthScore score_frame(const FrameResult& r, const cv::Mat& object_id, const MovingTruth& truth) {
  TruthScore s;
  if (!r.has_previous) return s;
  if (object_id.size() != r.moving.size() || object_id.type() != CV_16U) {
    throw InvalidArgument("score_frame: the object ids must be CV_16U of the frame's size");
  }
  std::map<std::uint16_t, std::optional<Eigen::Vector3d>> velocity;  // truth per id, asked once
  const auto v_of = [&](std::uint16_t id) -> const std::optional<Eigen::Vector3d>& {
    auto it = velocity.find(id);
    if (it == velocity.end()) it = velocity.emplace(id, truth(id)).first;
    return it->second;
  };
  std::size_t inter = 0, uni = 0;
  for (int v = 0; v < object_id.rows; ++v) {
    for (int u = 0; u < object_id.cols; ++u) {
      const cv::Vec3f w = r.unexplained_flow.at<cv::Vec3f>(v, u);
      if (!std::isfinite(w[0])) continue;
      const auto& v_true = v_of(object_id.at<std::uint16_t>(v, u));
      const bool truly = v_true.has_value();
      const bool est = r.moving.at<std::uint8_t>(v, u) != 0;
      inter += truly && est;
      uni += truly || est;
      s.pixel_change_errors_mps.push_back(
          (Eigen::Vector3d(w[0], w[1], w[2]) - v_true.value_or(Eigen::Vector3d::Zero())).norm());
    }
  }
  if (uni > 0) s.mask_iou = static_cast<double>(inter) / static_cast<double>(uni);
  for (const auto& reg : r.regions) {
    // The object the region's moving pixels overlap most.
    std::map<std::uint16_t, int> votes;
    for (int v = reg.bbox.y; v < reg.bbox.y + reg.bbox.height; ++v) {
      for (int u = reg.bbox.x; u < reg.bbox.x + reg.bbox.width; ++u) {
        if (r.moving.at<std::uint8_t>(v, u)) ++votes[object_id.at<std::uint16_t>(v, u)];
      }
    }
    const auto best =
        std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    if (best == votes.end()) continue;
    const auto& v_true = v_of(best->first);
    if (!v_true) continue;
    s.region_velocity_errors_mps.push_back((reg.velocity_w - *v_true).norm());
  }
  return s;
}

}  // namespace nav4d::perception
