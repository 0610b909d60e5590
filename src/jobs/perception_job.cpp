/// @file
/// @brief Perception jobs.
#include "nav4d/jobs/perception_job.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/sim/stereo_scene.hpp"
#include "nav4d/stereo/rectification.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

/// Per-frame pictures: depth, dynamic depth residual, moving mask, sensor maps.
void write_frame(const fs::path& d, const perception::FrameResult& r, const cv::Mat& left) {
  ensure_directory(d);
  stereo::write_png(d / "left.png", left);
  stereo::write_preview(d / "depth.png", r.depth, 0.0, 8.0, "m");
  if (!r.has_previous) return;
  stereo::write_preview(d / "predicted_depth.png", r.predicted_depth, 0.0, 8.0, "m");
  cv::Mat res = r.residual.clone();
  res.setTo(std::numeric_limits<float>::infinity(), res != res);  // NaN -> invalid (black)
  stereo::write_preview(d / "residual.png", res, -0.5, 0.5, "m (measured - predicted)");
  stereo::write_png(d / "moving_mask.png", r.moving);
  perception::write_flow_picture(d / "sensor_map.png", r.sensor_flow, 2.0, "relative to the sensor");
  // The unexplained change is kept in the world frame; drawn in the camera's axes like the other.
  cv::Mat unexplained_cam = r.unexplained_flow.clone();
  const Eigen::Matrix3d r_cw = r.t_world_cam.linear().transpose();
  unexplained_cam.forEach<cv::Vec3f>([&](cv::Vec3f& w, const int*) {
    if (!std::isfinite(w[0])) return;
    const Eigen::Vector3d c = r_cw * Eigen::Vector3d(w[0], w[1], w[2]);
    w = cv::Vec3f(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()));
  });
  perception::write_flow_picture(d / "sensor_map_unexplained.png", unexplained_cam, 1.0, "not explained by ego-motion");
}

/// Summary figures of a sequence, plus the obstacles file and the 4D cloud.
json finish(const perception::Perceiver& p, const std::vector<perception::FrameResult>& frames, const fs::path& dir,
            double c, double stereo_total_ms, double total_ms) {
  json obstacles = json::array();
  for (const auto& t : p.tracks()) {
    if (t.waypoints.size() < 2) continue;
    json w = json::array();
    for (const auto& q : t.waypoints) w.push_back({q(0), q(1), q(2)});
    obstacles.push_back(
        {{"id", "seen" + std::to_string(t.id)}, {"radius", std::max(0.1, t.radius_m)}, {"waypoints", w}});
  }
  write_json(dir / "obstacles.json", {{"comment",
                                       "moving regions seen by nav4d, world frame; waypoints [t s since the first "
                                       "frame, x, y]; nav4d plan SCENARIO --obstacles FILE adds them to a scenario"},
                                      {"c", c},
                                      {"obstacles", obstacles}});
  const std::size_t points = p.cloud().write_ply(dir / "map4d.ply");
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
          {"files", {"frames/", "map4d.ply", "obstacles.json"}}};
}

}  // namespace

PoseAt camera_pose(const std::vector<imu::Pose4D>& tr, std::int64_t t_ns, const Eigen::Isometry3d& t_body_cam) {
  if (tr.empty() || t_ns < tr.front().t_ns || t_ns > tr.back().t_ns) {
    throw InvalidArgument("camera time " + std::to_string(t_ns) + " ns is outside the trajectory");
  }
  const auto it =
      std::lower_bound(tr.begin(), tr.end(), t_ns, [](const imu::Pose4D& p, std::int64_t t) { return p.t_ns < t; });
  const imu::Pose4D& b = *it;
  const imu::Pose4D& a = it == tr.begin() ? b : *(it - 1);
  const double u = b.t_ns == a.t_ns ? 0.0 : static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  Eigen::Isometry3d t_wb = Eigen::Isometry3d::Identity();
  t_wb.linear() = a.q_world_body.slerp(u, b.q_world_body).toRotationMatrix();
  t_wb.translation() = a.p + u * (b.p - a.p);
  return {t_wb * t_body_cam, a.v + u * (b.v - a.v)};
}

json perceive_simulated(const imu::Recording& walk, const std::vector<imu::Pose4D>& trajectory, const fs::path& dir,
                        const PerceptionOptions& o) {
  if (walk.truth.size() < 2) throw InvalidArgument("the simulated perception needs the walk's ground truth");
  // The scene lives in a frame attached to the walk's start: origin 1.5 m above the start, x
  // along the initial heading.
  std::vector<imu::Pose4D> truth;
  for (const auto& g : walk.truth) {
    imu::Pose4D p;
    p.t_ns = g.t_ns;
    p.p = g.p_world;
    p.q_world_body = g.q_world_body;
    p.v = g.v_world.value_or(Eigen::Vector3d::Zero());
    truth.push_back(p);
  }
  const Eigen::Vector3d fwd0 = truth.front().q_world_body * Eigen::Vector3d::UnitX();
  const double heading0 = std::atan2(fwd0.y(), fwd0.x());
  Eigen::Isometry3d t_world_scene = Eigen::Isometry3d::Identity();
  t_world_scene.linear() = Eigen::AngleAxisd(heading0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t_world_scene.translation() = truth.front().p - Eigen::Vector3d(0, 0, 1.5);
  sim::StereoScene scene;
  scene.room_min = {-6, -6, 0};
  scene.room_max = {8, 6, 3};
  scene.boxes.push_back({{3.0, 2.2, 0.0}, {3.8, 3.0, 1.0}, Eigen::Vector3d::Zero(), 31});
  scene.boxes.push_back({{4.5, -3.2, 0.0}, {5.3, -2.4, 1.6}, Eigen::Vector3d::Zero(), 32});
  scene.spheres.push_back({{4.0, -2.4, 1.3}, 0.45, {0.0, 0.8, 0.0}, 41});
  scene.spheres.push_back({{3.2, 1.8, 0.7}, 0.4, {0.15, -0.55, 0.0}, 42});
  const std::vector<std::uint16_t> moving_ids = {3, 4};               // boxes 1, 2; spheres 3, 4
  sim::StereoRigModel rig = sim::StereoRigModel{}.resized(480, 360);  // f = 315 px
  rig.baseline_m = 0.2;
  rig.supersample = 1;
  // Camera forward on the body: z_cam = x_body, x_cam = -y_body, y_cam = -z_body, 10 cm ahead.
  Eigen::Isometry3d t_body_cam = Eigen::Isometry3d::Identity();
  t_body_cam.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  t_body_cam.translation() = Eigen::Vector3d(0.1, 0, 0);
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
    const PoseAt true_pose = camera_pose(truth, t, t_body_cam);
    const sim::RenderedPair rp = sim::render_stereo(scene, rig, t_world_scene.inverse() * true_pose.t_world_cam, ts,
                                                    static_cast<std::uint64_t>(k + 1));
    const PoseAt est = camera_pose(trajectory, t, t_body_cam);
    const auto t0 = std::chrono::steady_clock::now();
    perception::FrameResult r = perceiver.push(t, rp.left, rp.right, est.t_world_cam, est.v_world);
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    stereo_ms += r.stereo_ms;
    if (r.has_previous) {
      // Exact truth: which pixels see a moving sphere, and every pixel's world velocity.
      std::size_t inter = 0, uni = 0;
      for (int v = 0; v < rp.object_id.rows; ++v) {
        for (int u = 0; u < rp.object_id.cols; ++u) {
          if (!std::isfinite(r.unexplained_flow.at<cv::Vec3f>(v, u)[0])) continue;
          const std::uint16_t id = rp.object_id.at<std::uint16_t>(v, u);
          const bool truly = std::find(moving_ids.begin(), moving_ids.end(), id) != moving_ids.end();
          const bool est_m = r.moving.at<std::uint8_t>(v, u) != 0;
          inter += truly && est_m;
          uni += truly || est_m;
          Eigen::Vector3d v_true = Eigen::Vector3d::Zero();
          if (truly) v_true = t_world_scene.linear() * scene.spheres[static_cast<std::size_t>(id - 3)].velocity;
          const cv::Vec3f w = r.unexplained_flow.at<cv::Vec3f>(v, u);
          pix_err.push_back((Eigen::Vector3d(w[0], w[1], w[2]) - v_true).norm());
        }
      }
      if (uni > 0) iou.push_back(static_cast<double>(inter) / static_cast<double>(uni));
      for (const auto& reg : r.regions) {
        // The sphere the region overlaps most.
        std::map<std::uint16_t, int> votes;
        for (int v = reg.bbox.y; v < reg.bbox.y + reg.bbox.height; ++v) {
          for (int u = reg.bbox.x; u < reg.bbox.x + reg.bbox.width; ++u) {
            if (r.moving.at<std::uint8_t>(v, u)) ++votes[rp.object_id.at<std::uint16_t>(v, u)];
          }
        }
        const auto best =
            std::max_element(votes.begin(), votes.end(), [](auto& a, auto& b) { return a.second < b.second; });
        if (best == votes.end() || std::find(moving_ids.begin(), moving_ids.end(), best->first) == moving_ids.end())
          continue;
        const Eigen::Vector3d v_true =
            t_world_scene.linear() * scene.spheres[static_cast<std::size_t>(best->first - 3)].velocity;
        speed_err.push_back((reg.velocity_w - v_true).norm());
      }
    }
    if (k % std::max(1, o.every) == 0) {
      write_frame(dir / "frames" / std::to_string(k), r, rp.left);
      written.push_back({{"frame", k}, {"t_ns", t}});
    }
    frames.push_back(std::move(r));
  }
  write_json(dir / "frames.json", written);
  json j = finish(perceiver, frames, dir, ps.c, stereo_ms, total_ms);
  j["source"] = "simulated room with two moving spheres along the built-in walk (t = 2.5 .. 6.5 s, 5 Hz, 480x360)";
  j["truth"] = {{"mask_iou_median", median(iou)},
                {"mask_iou_frames", iou.size()},
                {"object_velocity_error_median_mps", median(speed_err)},
                {"object_velocity_samples", speed_err.size()},
                {"pixel_change_error_median_mps", median(pix_err)}};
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
  write_json(dir / "regions.json", {{"c", ps.c}, {"regions", regions}});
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
    const PoseAt pose = camera_pose(trajectory, t_imu, rect.t_body_rectified());
    const auto t0 = std::chrono::steady_clock::now();
    perception::FrameResult res = perceiver.push(next->t_ns, pr.left, pr.right, pose.t_world_cam, pose.v_world);
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    stereo_ms += res.stereo_ms;
    const std::size_t k = frames.size();
    if (k % static_cast<std::size_t>(std::max(1, o.every)) == 0) {
      write_frame(dir / "frames" / std::to_string(k), res, pr.left);
      written.push_back({{"frame", k}, {"t_ns", t_imu}});
    }
    frames.push_back(std::move(res));
    if (o.max_frames && frames.size() >= o.max_frames) break;
  }
  if (frames.empty())
    throw NoResult("no stereo frame of '" + recording.string() + "' lies within the trajectory (time offset " +
                   fmt_num(o.time_offset_s) + " s)");
  write_json(dir / "frames.json", written);
  json j = finish(perceiver, frames, dir, o.settings.c, stereo_ms, total_ms);
  j["source"] = recording.string();
  j["frames_outside_trajectory"] = outside;
  j["unreadable_images"] = unreadable;
  return j;
}

}  // namespace nav4d::jobs
