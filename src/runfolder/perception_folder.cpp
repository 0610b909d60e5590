/// @file
/// @brief A run's perception/ folder: the pictures of a frame, regions.json, obstacles.json, the
/// 4D cloud and the summary's "perception".
#include "nav4d/runfolder/perception_folder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/json_file.hpp"
#include "nav4d/core/statistics.hpp"
#include "nav4d/image/png.hpp"
#include "nav4d/planning/scenario.hpp"
#include "nav4d/runfolder/layout.hpp"

namespace nav4d::runfolder {
namespace fs = std::filesystem;
namespace pe = perception_files;
using nlohmann::json;

namespace {

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// The summary's per-frame figures: the upper median, 0 for none.
double median(const std::vector<double>& v) { return upper_median(v).value_or(0.0); }

/// regions.json: every moving region of every frame (world frame, t from the first frame).
void write_regions(const fs::path& file, const std::vector<PerceptionFolder::FrameDigest>& frames, double c) {
  json regions = json::array();
  for (const auto& f : frames) {
    for (const auto& reg : f.regions) {
      regions.push_back({{"t_s", static_cast<double>(f.t_ns - frames.front().t_ns) * 1e-9},
                         {"track", reg.track},
                         {"pixels", reg.pixels},
                         {"centroid_w", vec(reg.centroid_w)},
                         {"radius_m", reg.radius_m},
                         {"velocity_w", vec(reg.velocity_w)},
                         {"relative_plain", vec(reg.relative_plain)},
                         {"relative_lorentz", reg.superluminal ? json(nullptr) : vec(reg.relative_lorentz)},
                         {"superluminal", reg.superluminal}});
    }
  }
  write_json(file, {{"c", c}, {"regions", regions}});
}

void write_perception_frame(const fs::path& d, const perception::FrameResult& r, const cv::Mat& left) {
  ensure_directory(d);
  image::write_png(d / pe::kLeft, left);
  stereo::write_preview(d / pe::kDepth, r.depth, 0.0, 8.0, "m");
  if (!r.has_previous) return;
  stereo::write_preview(d / pe::kPredictedDepth, r.predicted_depth, 0.0, 8.0, "m");
  cv::Mat res = r.residual.clone();
  res.setTo(std::numeric_limits<float>::infinity(), res != res);  // NaN -> invalid (black)
  stereo::write_preview(d / pe::kResidual, res, -0.5, 0.5, "m (measured - predicted)");
  image::write_png(d / pe::kMovingMask, r.moving, image::PngFilter::kNone);
  perception::write_flow_picture(d / pe::kSensorMap, r.sensor_flow, 2.0, "relative to the sensor");
  // The unexplained change is kept in the world frame; drawn in the camera's axes like the other.
  cv::Mat unexplained_cam = r.unexplained_flow.clone();
  const Eigen::Matrix3d r_cw = r.t_world_cam.linear().transpose();
  unexplained_cam.forEach<cv::Vec3f>([&](cv::Vec3f& w, const int*) {
    if (!std::isfinite(w[0])) return;
    const Eigen::Vector3d c = r_cw * Eigen::Vector3d(w[0], w[1], w[2]);
    w = cv::Vec3f(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()));
  });
  perception::write_flow_picture(d / pe::kSensorMapUnexplained, unexplained_cam, 1.0, "not explained by ego-motion");
}

json perception_summary(const perception::Perceiver& p, const std::vector<PerceptionFolder::FrameDigest>& frames,
                        const fs::path& dir, double c, double stereo_total_ms, double total_ms) {
  std::vector<planning::MovingObstacle> obstacles;
  for (const auto& t : p.tracks()) {
    if (t.waypoints.size() < 2) continue;
    planning::MovingObstacle o{"seen" + std::to_string(t.id), std::max(0.1, t.radius_m), {}};
    for (const auto& q : t.waypoints) o.waypoints.emplace_back(q(0), q(1), q(2));  // (t, x, y)
    obstacles.push_back(std::move(o));
  }
  planning::write_obstacles(dir / pe::kObstacles, obstacles, c,
                            "moving regions seen by nav4d, world frame; waypoints [t s since the first frame, x, y]; "
                            "nav4d plan SCENARIO --obstacles FILE adds them to a scenario");
  write_regions(dir / pe::kRegions, frames, c);
  const std::size_t points = p.cloud().write_ply(dir / pe::kMap4d);
  std::vector<double> moving, residual;
  std::size_t regions = 0;
  for (const auto& f : frames) {
    if (!f.has_previous) continue;
    moving.push_back(f.moving_share);
    residual.push_back(f.median_abs_residual_m);
    regions += f.regions.size();
  }
  const double n = static_cast<double>(frames.size());
  return {{"frames", frames.size()},
          {"moving_share_median", median(moving)},
          {"median_abs_depth_residual_m", median(residual)},
          {"regions", regions},
          {"obstacles", obstacles.size()},
          {"map4d_points", points},
          {"map4d_moving_points", p.cloud().moving_size()},
          {"map4d_dropped", p.cloud().dropped()},
          // Work, not wall: a frame matched on another thread beside the trajectory's estimation
          // (or beside the previous frame) counts its matcher's time as well.
          {"stereo_ms_per_frame", stereo_total_ms / n},
          {"work_ms_per_frame", total_ms / n},
          {"work_fps", n / (total_ms * 1e-3)},
          {"files", {std::string(pe::kFrames.name) + "/", pe::kMap4d.name, pe::kObstacles.name, pe::kRegions.name}}};
}

}  // namespace

PerceptionFolder::PerceptionFolder(fs::path dir, perception::Perceiver& perceiver, int every)
    : dir_(std::move(dir)), perceiver_(perceiver), every_(static_cast<std::size_t>(std::max(1, every))) {
  ensure_directory(dir_);
}

const perception::FrameResult& PerceptionFolder::push(std::int64_t t_ns, std::int64_t t_trajectory_ns,
                                                      const cv::Mat& left, const cv::Mat& right,
                                                      const Eigen::Isometry3d& t_world_cam,
                                                      const Eigen::Vector3d& v_world) {
  const auto t0 = std::chrono::steady_clock::now();
  perception::FrameResult r = perceiver_.push(t_ns, left, right, t_world_cam, v_world);
  total_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return keep(std::move(r), t_trajectory_ns, left);
}

const perception::FrameResult& PerceptionFolder::push(perception::MatchedFrame frame, std::int64_t t_trajectory_ns,
                                                      const Eigen::Isometry3d& t_world_cam,
                                                      const Eigen::Vector3d& v_world) {
  const cv::Mat left = frame.left;
  const double stereo_ms = frame.stereo_ms;
  const auto t0 = std::chrono::steady_clock::now();
  perception::FrameResult r = perceiver_.push(std::move(frame), t_world_cam, v_world);
  // The match ran on another thread, beside the previous frame: its time counted as well.
  total_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() + stereo_ms;
  return keep(std::move(r), t_trajectory_ns, left);
}

const perception::FrameResult& PerceptionFolder::keep(perception::FrameResult r, std::int64_t t_trajectory_ns,
                                                      const cv::Mat& left) {
  stereo_ms_ += r.stereo_ms;
  const std::size_t k = frames_.size();
  if (k % every_ == 0) {
    wait_pictures();
    // The frame's images are not written to again: the job shares them.
    pictures_ = std::async(std::launch::async, [d = dir_ / pe::kFrames / std::to_string(k), r, left] {
      write_perception_frame(d, r, left);
    });
    written_.push_back({{"frame", k}, {"t_ns", t_trajectory_ns}});
  }
  frames_.push_back({r.t_ns, r.has_previous, r.moving_share, r.median_abs_residual_m, r.regions});
  last_ = std::move(r);  // the images of one frame only: a long sequence's memory stays flat
  return last_;
}

PerceptionFolder::~PerceptionFolder() {
  try {
    wait_pictures();
  } catch (...) {
    // Nothing left to report a failed picture to at destruction (finish reports it).
  }
}

void PerceptionFolder::wait_pictures() {
  if (pictures_.valid()) pictures_.get();
}

json PerceptionFolder::finish(double c) {
  wait_pictures();
  write_json(dir_ / pe::kFramesJson, written_);
  json j = perception_summary(perceiver_, frames_, dir_, c, stereo_ms_, total_ms_);
  // From the folder's opening to its last file: what the perception took beyond the work that ran
  // beside something else.
  j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - opened_).count();
  return j;
}

json to_json(const perception::TruthTally& t) {
  return {{"mask_iou_median", median(t.mask_iou)},
          {"mask_iou_frames", t.mask_iou.size()},
          {"object_velocity_error_median_mps", median(t.region_velocity_errors_mps)},
          {"object_velocity_samples", t.region_velocity_errors_mps.size()},
          {"pixel_change_error_median_mps", median(t.pixel_change_errors_mps)}};
}

}  // namespace nav4d::runfolder
