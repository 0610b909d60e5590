/// @file
/// @brief Perception jobs.
#include "nav4d/jobs/perception_job.hpp"

#include <algorithm>
#include <chrono>
#include <opencv2/imgcodecs.hpp>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/statistics.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/jobs/run_folder.hpp"
#include "nav4d/perception/truth_score.hpp"
#include "nav4d/planning/scenario.hpp"
#include "nav4d/sim/perception_scene.hpp"
#include "nav4d/stereo/rectification.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
namespace pe = perception_files;
using nlohmann::json;

namespace {

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// The summary's per-frame figures: the upper median, 0 for none.
double median(const std::vector<double>& v) { return upper_median(v).value_or(0.0); }

/// Per-frame pictures: depth, dynamic depth residual, moving mask, sensor maps.
void write_frame(const fs::path& d, const perception::FrameResult& r, const cv::Mat& left) {
  ensure_directory(d);
  stereo::write_png(d / pe::kLeft, left);
  stereo::write_preview(d / pe::kDepth, r.depth, 0.0, 8.0, "m");
  if (!r.has_previous) return;
  stereo::write_preview(d / pe::kPredictedDepth, r.predicted_depth, 0.0, 8.0, "m");
  cv::Mat res = r.residual.clone();
  res.setTo(std::numeric_limits<float>::infinity(), res != res);  // NaN -> invalid (black)
  stereo::write_preview(d / pe::kResidual, res, -0.5, 0.5, "m (measured - predicted)");
  stereo::write_png(d / pe::kMovingMask, r.moving);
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

/// regions.json: every moving region of every frame (world frame, t from the first frame).
void write_regions(const fs::path& file, const std::vector<perception::FrameResult>& frames, double c) {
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

/// Summary figures of a sequence, plus the obstacles and regions files and the 4D cloud.
json finish(const perception::Perceiver& p, const std::vector<perception::FrameResult>& frames, const fs::path& dir,
            double c, double stereo_total_ms, double total_ms) {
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
          {"stereo_ms_per_frame", stereo_total_ms / n},
          {"ms_per_frame", total_ms / n},
          {"fps", n / (total_ms * 1e-3)},
          {"files", {std::string(pe::kFrames.name) + "/", pe::kMap4d.name, pe::kObstacles.name, pe::kRegions.name}}};
}

}  // namespace

json perceive_simulated(const imu::Recording& walk, const std::vector<imu::Pose4D>& trajectory, const fs::path& dir,
                        const PerceptionOptions& o) {
  if (walk.truth.size() < 2) throw InvalidArgument("the simulated perception needs the walk's ground truth");
  const std::vector<imu::Pose4D> truth = imu::poses_of(walk.truth);
  const sim::PerceptionScene world = sim::perception_scene(truth.front().p, truth.front().q_world_body);
  const sim::StereoRigModel& rig = world.rig;
  const stereo::SgmSettings ms = perception::perception_matcher_settings();  // depth >= f B / 96 = 0.66 m
  perception::PerceptionSettings ps = o.settings;
  perception::Perceiver perceiver(stereo::StereoCalib{rig.f, rig.cx, rig.cy, 0.0, rig.baseline_m, 0}, ms, ps);
  ensure_directory(dir);
  const std::int64_t t_first = truth.front().t_ns + 2'500'000'000LL;
  const int n_frames = o.max_frames ? static_cast<int>(o.max_frames) : 21;
  std::vector<perception::FrameResult> frames;
  json written = json::array();  // the frames with pictures, on the trajectory's clock
  std::vector<double> iou, speed_err, pix_err;
  double stereo_ms = 0, total_ms = 0;
  for (int k = 0; k < n_frames; ++k) {
    const std::int64_t t = t_first + static_cast<std::int64_t>(k) * 200'000'000LL;  // 5 Hz
    if (t > truth.back().t_ns || t > trajectory.back().t_ns) break;
    const double ts = static_cast<double>(t - truth.front().t_ns) * 1e-9;
    const imu::PoseAt true_pose = imu::pose_at(truth, t, world.t_body_cam);
    const sim::RenderedPair rp =
        sim::render_stereo(world.scene, rig, world.t_world_scene.inverse() * true_pose.t_world_sensor, ts,
                           static_cast<std::uint64_t>(k + 1));
    const imu::PoseAt est = imu::pose_at(trajectory, t, world.t_body_cam);
    const auto t0 = std::chrono::steady_clock::now();
    perception::FrameResult r = perceiver.push(t, rp.left, rp.right, est.t_world_sensor, est.v_world);
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    stereo_ms += r.stereo_ms;
    if (r.has_previous) {
      // Exact truth: which pixels see a moving sphere, and every pixel's world velocity.
      perception::TruthScore sc =
          perception::score_frame(r, rp.object_id, [&](std::uint16_t id) { return world.moving_velocity(id); });
      if (sc.mask_iou) iou.push_back(*sc.mask_iou);
      pix_err.insert(pix_err.end(), sc.pixel_change_errors_mps.begin(), sc.pixel_change_errors_mps.end());
      speed_err.insert(speed_err.end(), sc.region_velocity_errors_mps.begin(), sc.region_velocity_errors_mps.end());
    }
    if (k % std::max(1, o.every) == 0) {
      write_frame(dir / pe::kFrames / std::to_string(k), r, rp.left);
      written.push_back({{"frame", k}, {"t_ns", t}});
    }
    frames.push_back(std::move(r));
  }
  write_json(dir / pe::kFramesJson, written);
  json j = finish(perceiver, frames, dir, ps.c, stereo_ms, total_ms);
  j["source"] = "simulated room with two moving spheres along the built-in walk (t = 2.5 .. 6.5 s, 5 Hz, 480x360)";
  j["truth"] = {{"mask_iou_median", median(iou)},
                {"mask_iou_frames", iou.size()},
                {"object_velocity_error_median_mps", median(speed_err)},
                {"object_velocity_samples", speed_err.size()},
                {"pixel_change_error_median_mps", median(pix_err)}};
  return j;
}

json perceive_asl(const fs::path& recording, const std::vector<imu::Pose4D>& trajectory, const fs::path& dir,
                  const PerceptionOptions& o) {
  const fs::path root = io::find_stereo_root(recording);
  const io::CameraFolder cam0 = io::read_camera_folder(root / "cam0");
  const io::CameraFolder cam1 = io::read_camera_folder(root / "cam1");
  const stereo::Rectifier rect(cam0.sensor, cam1.sensor);
  perception::Perceiver perceiver(rect.calib(), perception::perception_matcher_settings(), o.settings);
  ensure_directory(dir);
  std::vector<perception::FrameResult> frames;
  json written = json::array();  // the frames with pictures, on the trajectory's clock
  double stereo_ms = 0, total_ms = 0;
  std::size_t outside = 0;
  std::vector<std::string> unreadable;
  const auto offset = static_cast<std::int64_t>(std::llround(o.time_offset_s * 1e9));
  std::vector<stereo::PairReader::Frame> pairs;
  for (auto& f : stereo::matched_frames(cam0, cam1)) {
    const std::int64_t t_imu = f.t_ns + offset;
    if (trajectory.empty() || t_imu < trajectory.front().t_ns || t_imu > trajectory.back().t_ns) {
      ++outside;
      continue;
    }
    pairs.push_back(std::move(f));
  }
  // Each pair is decoded and rectified while the previous one is perceived.
  stereo::PairReader reader(rect, std::move(pairs));
  while (const auto next = reader.next()) {
    if (!next->unreadable.empty()) {
      // A corrupt or truncated image: the pair is skipped and named in the summary.
      unreadable.push_back(next->unreadable.string());
      continue;
    }
    const stereo::StereoPair& pr = next->rectified;
    const std::int64_t t_imu = next->t_ns + offset;
    const imu::PoseAt pose = imu::pose_at(trajectory, t_imu, rect.t_body_rectified());
    const auto t0 = std::chrono::steady_clock::now();
    perception::FrameResult res = perceiver.push(next->t_ns, pr.left, pr.right, pose.t_world_sensor, pose.v_world);
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    stereo_ms += res.stereo_ms;
    const std::size_t k = frames.size();
    if (k % static_cast<std::size_t>(std::max(1, o.every)) == 0) {
      write_frame(dir / pe::kFrames / std::to_string(k), res, pr.left);
      written.push_back({{"frame", k}, {"t_ns", t_imu}});
    }
    frames.push_back(std::move(res));
    if (o.max_frames && frames.size() >= o.max_frames) break;
  }
  if (frames.empty())
    throw NoResult("no stereo frame of '" + recording.string() + "' lies within the trajectory (time offset " +
                   fmt_num(o.time_offset_s) + " s)");
  write_json(dir / pe::kFramesJson, written);
  json j = finish(perceiver, frames, dir, o.settings.c, stereo_ms, total_ms);
  j["source"] = recording.string();
  j["frames_outside_trajectory"] = outside;
  j["unreadable_images"] = unreadable;
  return j;
}

}  // namespace nav4d::jobs
