/// @file
/// @brief Perception over time on EuRoC MH_01 (120 stereo pairs while the camera is carried, a
/// static scene): the share of valid pixels flagged moving, the median dynamic-depth residual,
/// the sensor map's consistency with the ground-truth camera motion, and frames per second of the
/// whole per-frame work (rectification, stereo, flow, maps, cloud) at 752x480 on 2 threads.
/// The ego-motion comes from the reference cam0 poses (MH01_GT.txt, read as its SOURCE.md
/// establishes: (c5, c6, c7, c8) = (w, x, y, z) of R_c_w), because nav4d's IMU-only INS has no
/// zero-velocity updates on this hand-carried MAV and drifts within seconds.
/// With --own-poses the ego-motion is nav4d's own visual-inertial trajectory instead (vio:
/// the cameras as visual fixed points; no reference involved).
/// Usage: perception_mh01 [DATA_DIR] [--own-poses] [--speed-only] [--flow-preset ultrafast|fast|medium] [--flow-stride
/// N]
/// [--flow-descent N] [--flow-refine N] (negative: the preset's) [--paths 4|8] [--coarse-paths 4|8] [--levels L]
/// [--band B] [--disparities N] [--keep-band-edges] [--dump DIR]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

#include "nav4d/core/memory.hpp"
#include "nav4d/core/statistics.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/io/recording_io.hpp"
#include "nav4d/perception/perceiver.hpp"
#include "nav4d/stereo/rectification.hpp"
#include "nav4d/vio/vio.hpp"

using namespace nav4d;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  bool own_poses = false;
  nav4d::keep_freed_memory();  // as the nav4d tool does
  fs::path data = "../shared/data";
  perception::PerceptionSettings ps;
  stereo::SgmSettings ms = perception::perception_matcher_settings();
  fs::path dump;  // frames above 2 % moving: the left image with the moving pixels in red
  // Without the per-frame evaluation: the frame rate is then the loop's wall time alone (with
  // it, the 4D-cloud insertion that runs in the background can overlap the untimed evaluation).
  bool speed_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--own-poses") {
      own_poses = true;
    } else if (a == "--speed-only") {
      speed_only = true;
    } else if (a == "--dump" && i + 1 < argc) {
      dump = argv[++i];
    } else if (a == "--disparities" && i + 1 < argc) {
      ms.num_disparities = std::atoi(argv[++i]);
    } else if (a == "--levels" && i + 1 < argc) {
      ms.levels = std::atoi(argv[++i]);
    } else if (a == "--band" && i + 1 < argc) {
      ms.band = std::atoi(argv[++i]);
    } else if (a == "--paths" && i + 1 < argc) {
      ms.paths = std::atoi(argv[++i]);
    } else if (a == "--coarse-paths" && i + 1 < argc) {
      ms.coarse_paths = std::atoi(argv[++i]);
    } else if (a == "--keep-band-edges") {
      ms.reject_band_edges = false;
    } else if (a == "--flow-stride" && i + 1 < argc) {
      ps.flow_patch_stride = std::atoi(argv[++i]);
    } else if (a == "--flow-descent" && i + 1 < argc) {
      ps.flow_descent_iterations = std::atoi(argv[++i]);
    } else if (a == "--flow-refine" && i + 1 < argc) {
      ps.flow_refinement_iterations = std::atoi(argv[++i]);
    } else if (a == "--flow-preset" && i + 1 < argc) {
      const std::string v = argv[++i];
      ps.flow_preset = v == "ultrafast" ? 0 : v == "fast" ? 1 : v == "medium" ? 2 : -1;
      if (ps.flow_preset < 0) {
        std::fprintf(stderr, "--flow-preset must be ultrafast, fast or medium, got '%s'\n", v.c_str());
        return 2;
      }
    } else {
      data = a;
    }
  }
  const fs::path root = data / "euroc-mh-01-motion/MachineHall01_reduced";
  const fs::path gt_file = data / "euroc-mh-01-motion/evaluation/Ground_truth/EuRoC_left_cam/MH01_GT.txt";
  if (!fs::exists(root) || !fs::exists(gt_file)) {
    std::printf("dataset not found at %s\n", root.string().c_str());
    return 0;
  }
  std::map<std::int64_t, Eigen::Isometry3d> gt;  // T_world_cam0 at the image stamps
  {
    std::ifstream in(gt_file);
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ss(line);
      double t, x, y, z, c5, c6, c7, c8;
      if (!(ss >> t >> x >> y >> z >> c5 >> c6 >> c7 >> c8)) continue;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::Quaterniond(c5, -c6, -c7, -c8).normalized().toRotationMatrix();  // R_w_c
      T.translation() = Eigen::Vector3d(x, y, z);
      gt[static_cast<std::int64_t>(std::llround(t))] = T;
    }
  }
  const io::CameraFolder cam0 = io::read_camera_folder(root / "cam0");
  const io::CameraFolder cam1 = io::read_camera_folder(root / "cam1");
  const stereo::Rectifier rect(cam0.sensor, cam1.sensor);
  if (own_poses) {
    // nav4d's own trajectory: T_world_cam0 = T_world_body(t) T_BS0 at each image's stamp.
    imu::PositionerSettings ps_imu;
    ps_imu.c = 299792458.0;
    const auto vr = vio::run_visual_inertial(io::read_recording(root), root, ps_imu, vio::VioSettings{});
    const auto& tr = vr.trajectory.poses;
    std::map<std::int64_t, Eigen::Isometry3d> own;
    for (const auto& [t, unused] : gt) {
      if (tr.empty() || t < tr[0].t_ns || t > tr[tr.size() - 1].t_ns) continue;
      own[t] = imu::pose_at(tr, t, cam0.sensor.t_body_sensor).t_world_sensor;
    }
    std::printf("ego-motion: nav4d's own visual-inertial poses (%zu images covered)\n", own.size());
    gt = std::move(own);
  }
  // The rectified left camera relative to cam0: T_cam0_rect = T_BS0^-1 T_B_rect.
  const Eigen::Isometry3d t_cam0_rect = cam0.sensor.t_body_sensor.inverse() * rect.t_body_rectified();
  perception::Perceiver p(rect.calib(), ms, ps);
  std::vector<double> moving, residual, unexplained, consistent;
  double total_ms = 0, stereo_ms = 0, flow_ms = 0;
  std::vector<double> shifts;  // the rotation's largest image motion per frame, px
  std::size_t prior_frames = 0;
  int frames = 0, skipped = 0;
  Eigen::Isometry3d prev = Eigen::Isometry3d::Identity();
  std::int64_t prev_t = 0;
  std::vector<stereo::PairReader::Frame> pairs;
  std::size_t unmatched = 0;
  for (auto& f : stereo::matched_frames(cam0, cam1, &unmatched)) {
    if (gt.find(f.t_ns) == gt.end()) {
      ++skipped;
      continue;
    }
    pairs.push_back(std::move(f));
  }
  skipped += static_cast<int>(unmatched);
  const auto t_loop = std::chrono::steady_clock::now();
  // As the perception job reads them: each pair decoded and rectified while the previous one is
  // perceived.
  stereo::PairReader reader(rect, std::move(pairs));
  for (;;) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto next = reader.next();
    if (!next) break;
    if (!next->unreadable.empty()) {
      ++skipped;
      continue;
    }
    const auto& pair = next->rectified;
    const std::int64_t t_ns = next->t_ns;
    const Eigen::Isometry3d t_wc = gt.at(t_ns) * t_cam0_rect;
    const Eigen::Vector3d v =
        prev_t
            ? Eigen::Vector3d((t_wc.translation() - prev.translation()) / (static_cast<double>(t_ns - prev_t) * 1e-9))
            : Eigen::Vector3d::Zero();
    const auto res = p.push(t_ns, pair.left, pair.right, t_wc, v);
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    stereo_ms += res.stereo_ms;
    flow_ms += res.flow_ms;
    ++frames;
    if (res.has_previous) shifts.push_back(res.rotation_shift_px);
    prior_frames += res.flow_prior_used ? 1 : 0;
    if (res.has_previous && !speed_only) {
      moving.push_back(res.moving_share);
      if (!dump.empty() && res.moving_share > 0.02) {
        fs::create_directories(dump);
        cv::Mat view;
        cv::cvtColor(pair.left, view, cv::COLOR_GRAY2BGR);
        view.setTo(cv::Scalar(0, 0, 255), res.moving);
        cv::imwrite((dump / (std::to_string(t_ns) + ".png")).string(), view);
      }
      residual.push_back(res.median_abs_residual_m);
      // Consistency with the ground-truth motion: for a static scene the change not explained
      // by the (ground-truth) ego-motion is noise; its median size and the share within 3 sigma.
      std::vector<double> mags;
      std::size_t ok = 0, n = 0;
      for (int y = 0; y < res.significance.rows; ++y) {
        for (int x = 0; x < res.significance.cols; ++x) {
          const float s = res.significance.at<float>(y, x);
          if (!std::isfinite(s)) continue;
          const cv::Vec3f w = res.unexplained_flow.at<cv::Vec3f>(y, x);
          mags.push_back(std::sqrt(static_cast<double>(w.dot(w))));
          ok += s <= 3.0f;
          ++n;
        }
      }
      if (!mags.empty()) {
        std::nth_element(mags.begin(), mags.begin() + static_cast<std::ptrdiff_t>(mags.size() / 2), mags.end());
        unexplained.push_back(mags[mags.size() / 2]);
        consistent.push_back(static_cast<double>(ok) / static_cast<double>(n));
      }
    }
    prev = t_wc;
    prev_t = t_ns;
  }
  {
    // The last frame's cloud insertion runs in the background: its time belongs to the frames.
    const auto t_wait = std::chrono::steady_clock::now();
    (void)p.cloud();
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_wait).count();
  }
  if (speed_only) {
    // Everything from the first image read to the last frame's cloud insertion.
    total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_loop).count();
  }
  auto median = [](const std::vector<double>& v) { return upper_median(v).value_or(0.0); };
  auto maxv = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); };
  std::printf("EuRoC MH_01: %d frames (%d skipped: no pair, no reference pose or unreadable)\n", frames, skipped);
  double mean_moving = 0.0;
  std::size_t above = 0;
  for (double m : moving) {
    mean_moving += m;
    above += m > 0.02;
  }
  mean_moving = moving.empty() ? 0.0 : mean_moving / static_cast<double>(moving.size());
  if (speed_only) std::printf("(--speed-only: no evaluation; the figures below are the frame rate's alone)\n");
  std::printf(
      "moving share of valid pixels: median %.2f %%, mean %.2f %%, worst frame %.2f %%, %zu of %zu frames above 2 %% "
      "(target < 2 %%)\n",
      100 * median(moving), 100 * mean_moving, 100 * maxv(moving), above, moving.size());
  std::printf("median |dynamic depth residual|: %.3f m (median over frames)\n", median(residual));
  std::printf(
      "sensor map vs ground-truth motion: median unexplained change %.3f m/s; %.1f %% of pixels within 3 sigma\n",
      median(unexplained), 100 * median(consistent));
  std::printf(
      "speed: %.1f ms per frame (stereo %.1f ms, optical flow %.1f ms), %.1f frames/s at %dx%d, 2 threads (goal 20)\n",
      total_ms / frames, stereo_ms / frames, flow_ms / frames, 1000.0 * frames / total_ms, rect.size().width,
      rect.size().height);
  std::sort(shifts.begin(), shifts.end());
  if (!shifts.empty()) {
    std::printf(
        "rotation's image motion between frames: median %.1f px, largest %.1f px; flow started from it on %zu frames\n",
        shifts[shifts.size() / 2], shifts.back(), prior_frames);
  }
  std::printf("4D cloud: %zu voxels (%zu moving), %zu dropped at the bound\n", p.cloud().size(),
              p.cloud().moving_size(), p.cloud().dropped());
  return 0;
}
