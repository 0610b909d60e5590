/// @file
/// @brief The visual-inertial batch run (see vio.hpp and docs/vio.md).
#include "nav4d/vio/vio.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <memory>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/statistics.hpp"
#include "nav4d/spacetime/so3.hpp"

namespace nav4d::vio {
namespace {

/// The per-frame figures: the upper median, 0 without frames.
double median_of(std::vector<double> v) { return upper_median_inplace(v).value_or(0.0); }

/// The gyro's reading in force at t (the last sample at or before it).
Eigen::Vector3d gyro_at(const std::vector<imu::ImuSample>& imu, std::int64_t t) {
  auto it =
      std::upper_bound(imu.begin(), imu.end(), t, [](std::int64_t v, const imu::ImuSample& s) { return v < s.t_ns; });
  if (it != imu.begin()) --it;
  return it == imu.end() ? Eigen::Vector3d::Zero() : it->gyro_radps;
}

}  // namespace

std::optional<DynamicInit> initialise_dynamic(const std::vector<TrackedFrame>& frames,
                                              const std::vector<imu::ImuSample>& imu, const stereo::StereoCalib& calib,
                                              const Eigen::Isometry3d& t_body_cam, double gravity) {
  if (frames.size() < 5) return std::nullopt;
  // Stereo odometry against the first frame: its corners triangulated, later frames by PnP.
  const auto points = stereo_points(frames.front(), calib);
  const Eigen::Isometry3d t_cam_body = t_body_cam.inverse();
  std::vector<Eigen::Isometry3d> t_c0_b;  // body poses in the first camera's frame
  std::vector<std::int64_t> stamps;
  t_c0_b.push_back(t_cam_body);
  stamps.push_back(frames.front().t_ns);
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const auto t_ck_c0 = pnp_pose(points, frames[i], calib, 100, 0.999);
    if (!t_ck_c0) break;
    t_c0_b.push_back(t_ck_c0->inverse() * t_cam_body);
    stamps.push_back(frames[i].t_ns);
  }
  const std::size_t n = t_c0_b.size();
  if (n < 5) return std::nullopt;
  // Gyro bias from the frame-to-frame rotations: log(dR_gyro^T dR_vision) = -bg dt.
  Eigen::Vector3d num = Eigen::Vector3d::Zero();
  double den = 0;
  for (std::size_t i = 1; i < n; ++i) {
    const Eigen::Matrix3d r_vis = t_c0_b[i - 1].linear().transpose() * t_c0_b[i].linear();
    const Eigen::Matrix3d r_gyr = integrate_gyro(imu, stamps[i - 1], stamps[i]);
    const double dt = static_cast<double>(stamps[i] - stamps[i - 1]) * 1e-9;
    num += spacetime::log_so3(Eigen::Quaterniond(r_gyr.transpose() * r_vis)) * dt;
    den += dt * dt;
  }
  const Eigen::Vector3d bg = -num / den;
  // Velocity and gravity (first camera frame) from p_k - p_0 - S_k = v0 t_k + g t_k^2 / 2, S_k
  // the accelerometer integrated twice along the bias-corrected gyro's rotation.
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(3 * (n - 1)), 6);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * (n - 1)));
  Eigen::Matrix3d r = t_c0_b.front().linear();
  Eigen::Vector3d vel = Eigen::Vector3d::Zero(), pos = Eigen::Vector3d::Zero();
  std::size_t j = static_cast<std::size_t>(
      std::max<std::ptrdiff_t>(0, std::upper_bound(imu.begin(), imu.end(), stamps.front(),
                                                   [](std::int64_t t, const imu::ImuSample& s) { return t < s.t_ns; }) -
                                      imu.begin() - 1));
  std::int64_t t_cur = stamps.front();
  for (std::size_t i = 1; i < n; ++i) {
    // Each IMU sample held over its interval (as the gyro prediction of the tracker).
    while (t_cur < stamps[i]) {
      while (j + 1 < imu.size() && imu[j + 1].t_ns <= t_cur) ++j;
      const std::int64_t t_next = j + 1 < imu.size() ? std::min(imu[j + 1].t_ns, stamps[i]) : stamps[i];
      const double dt = static_cast<double>(t_next - t_cur) * 1e-9;
      const Eigen::Vector3d acc = r * imu[j].accel_mps2;
      pos += vel * dt + 0.5 * acc * dt * dt;
      vel += acc * dt;
      r = r * spacetime::exp_so3((imu[j].gyro_radps - bg) * dt).toRotationMatrix();
      t_cur = t_next;
    }
    const double tk = static_cast<double>(stamps[i] - stamps.front()) * 1e-9;
    const Eigen::Index o = static_cast<Eigen::Index>(3 * (i - 1));
    a.block<3, 3>(o, 0) = Eigen::Matrix3d::Identity() * tk;
    a.block<3, 3>(o, 3) = Eigen::Matrix3d::Identity() * 0.5 * tk * tk;
    b.segment<3>(o) = t_c0_b[i].translation() - t_c0_b.front().translation() - pos;
  }
  const Eigen::VectorXd sol = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector3d v0 = sol.head<3>(), g = sol.tail<3>();
  if (!sol.allFinite() || std::abs(g.norm() - gravity) > 0.5) return std::nullopt;
  // World: z up (gravity along -z), yaw that of the first camera (the smallest rotation).
  const Eigen::Matrix3d r_w_c0 =
      Eigen::Quaterniond::FromTwoVectors(g.normalized(), -Eigen::Vector3d::UnitZ()).toRotationMatrix();
  DynamicInit out;
  out.frames_used = n;
  out.gravity_residual_mps2 = std::abs(g.norm() - gravity);
  out.state.t_ns = stamps.front();
  out.state.q = Eigen::Quaterniond(r_w_c0 * t_c0_b.front().linear()).normalized();
  out.state.v = r_w_c0 * v0;
  out.state.p = Eigen::Vector3d::Zero();
  out.state.bg = bg;
  return out;
}

imu::NavState truth_state_at(const std::vector<imu::TruthSample>& truth, std::int64_t t_ns) {
  if (truth.size() < 2 || t_ns < truth.front().t_ns || t_ns > truth.back().t_ns) {
    throw InvalidArgument("the ground truth (" + std::to_string(truth.size()) +
                          " samples) does not cover t = " + fmt_num(static_cast<double>(t_ns) * 1e-9) + " s");
  }
  const auto pose_at = [&](std::int64_t t) {
    t = std::clamp(t, truth.front().t_ns, truth.back().t_ns);
    auto hi = std::lower_bound(truth.begin(), truth.end(), t,
                               [](const imu::TruthSample& g, std::int64_t v) { return g.t_ns < v; });
    if (hi == truth.begin()) ++hi;
    const auto lo = hi - 1;
    const double u =
        hi->t_ns == lo->t_ns ? 0.0 : static_cast<double>(t - lo->t_ns) / static_cast<double>(hi->t_ns - lo->t_ns);
    return std::pair{lo, std::pair{Eigen::Vector3d(lo->p_world + u * (hi->p_world - lo->p_world)),
                                   lo->q_world_body.slerp(u, hi->q_world_body).normalized()}};
  };
  const auto [lo, pose] = pose_at(t_ns);
  imu::NavState x;
  x.t_ns = t_ns;
  x.p = pose.first;
  x.q = pose.second;
  if (lo->v_world) {
    x.v = *lo->v_world;
  } else {
    constexpr std::int64_t kHalf = 50'000'000;
    const std::int64_t t0 = std::max(truth.front().t_ns, t_ns - kHalf), t1 = std::min(truth.back().t_ns, t_ns + kHalf);
    if (t1 > t0) x.v = (pose_at(t1).second.first - pose_at(t0).second.first) / (static_cast<double>(t1 - t0) * 1e-9);
  }
  x.bg = lo->gyro_bias.value_or(Eigen::Vector3d::Zero());
  x.ba = lo->accel_bias.value_or(Eigen::Vector3d::Zero());
  return x;
}

void VioSettings::validate() const {
  tracker.validate();
  update.validate();
  time_offset.validate();
  if (!std::isfinite(camera_time_offset_s) || std::abs(camera_time_offset_s) > 1.0) {
    throw InvalidArgument("camera time offset = " + std::to_string(camera_time_offset_s) +
                          " s must be finite and within +-1 s");
  }
}

VioResult run_visual_inertial(const imu::Recording& rec, const stereo::StereoSequence& seq,
                              const imu::PositionerSettings& positioner, const VioSettings& settings, bool smooth,
                              const imu::ProgressFn& progress) {
  settings.validate();
  if (positioner.mode != imu::EstimatorMode::kIns) {
    throw InvalidArgument("visual fixed points need the full INS (--mode ins); use --no-vision with --mode ahrs");
  }
  if (!seq.read) throw InvalidArgument("stereo sequence '" + seq.name + "' has no frame reader");
  VioResult out;
  out.stats.frames_unmatched = seq.unmatched;
  out.stats.frames_missing = seq.missing;
  // Frame i of the sequence at stamp t (camera clock).
  struct Frame {
    std::size_t index;
    std::int64_t t_ns;
  };
  std::vector<Frame> frames;
  for (std::size_t i = 0; i < seq.stamps_ns.size(); ++i) {
    if (i > 0 && seq.stamps_ns[i] <= seq.stamps_ns[i - 1]) {
      throw InvalidArgument("stereo sequence '" + seq.name + "': frame stamps must increase (t_ns = " +
                            std::to_string(seq.stamps_ns[i]) + " after " + std::to_string(seq.stamps_ns[i - 1]) + ")");
    }
    frames.push_back({i, seq.stamps_ns[i]});
  }
  const auto offset_ns = static_cast<std::int64_t>(std::llround(settings.camera_time_offset_s * 1e9));
  if (rec.imu.size() < 2) throw InvalidArgument("recording '" + rec.source + "' has fewer than 2 IMU samples");
  const std::int64_t t_imu0 = rec.imu.front().t_ns, t_imu1 = rec.imu.back().t_ns;
  const bool stationary = imu::start_window(rec.imu, positioner.align_s).at_rest(positioner.ins.gravity);
  // Frames inside the IMU's span, on the IMU clock.
  const std::int64_t t_min = t_imu0;
  std::erase_if(frames, [&](const Frame& f) {
    const std::int64_t t = f.t_ns + offset_ns;
    return t <= t_min || t >= t_imu1;
  });
  if (settings.max_frames > 0 && frames.size() > settings.max_frames) frames.resize(settings.max_frames);
  if (frames.empty()) {
    throw NoResult("no stereo frame of '" + seq.name + "' lies inside the IMU's span; check --camera-offset");
  }
  out.stats.frames = frames.size();
  out.stats.time_offset_s = settings.camera_time_offset_s;

  StereoTracker tracker(seq.calib, settings.tracker);
  const Eigen::Matrix3d r_bc = seq.t_body_cam.linear();
  std::vector<double> tracks, stereo_n, ms, ms_pyr, ms_tmp, ms_det, ms_st, ms_up;
  std::int64_t prev_frame_t = 0;
  bool have_prev = false;
  // Frames are tracked ahead of the filter on demand (the dynamic start looks a second ahead).
  std::deque<std::shared_ptr<TrackedFrame>> ahead;
  std::size_t next_read = 0;
  std::optional<TimeOffsetEstimator> td_est;
  if (settings.estimate_time_offset) td_est.emplace(rec.imu, settings.time_offset);
  std::shared_ptr<TrackedFrame> last_tracked;
  auto track_next = [&]() -> bool {
    while (next_read < frames.size()) {
      const std::int64_t t_frame = frames[next_read].t_ns + offset_ns;
      const stereo::StereoPair pair = seq.read(frames[next_read].index);
      ++next_read;
      if (pair.left.empty() || pair.right.empty()) {
        ++out.stats.frames_unreadable;
        continue;
      }
      const auto t_a = std::chrono::steady_clock::now();
      std::optional<Eigen::Matrix3d> r_cur_prev;
      if (have_prev) r_cur_prev = r_bc.transpose() * integrate_gyro(rec.imu, prev_frame_t, t_frame).transpose() * r_bc;
      auto tracked = std::make_shared<TrackedFrame>(tracker.track(t_frame, pair.left, pair.right, r_cur_prev));
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_a).count());
      prev_frame_t = t_frame;
      have_prev = true;
      ms_pyr.push_back(tracked->stats.ms_pyramid);
      ms_tmp.push_back(tracked->stats.ms_temporal);
      ms_det.push_back(tracked->stats.ms_detect);
      ms_st.push_back(tracked->stats.ms_stereo);
      tracks.push_back(static_cast<double>(tracked->stats.tracks));
      stereo_n.push_back(static_cast<double>(tracked->stats.stereo));
      out.stats.lost += tracked->stats.lost;
      out.stats.rejected_ransac += tracked->stats.rejected;
      if (td_est && last_tracked) {
        if (const auto r = visual_rotation(*last_tracked, *tracked, seq.calib, seq.t_body_cam)) {
          td_est->add(last_tracked->t_ns, tracked->t_ns, *r);
        }
      }
      last_tracked = tracked;
      ahead.push_back(std::move(tracked));
      return true;
    }
    return false;
  };

  imu::PositionerSettings ps = positioner;
  imu::Recording span = rec;
  std::string init = "static start (the IMU's alignment; the first frames gave no visual-inertial start)";
  // The visual-inertial start whenever the first frames give one: stereo odometry over the first
  // second of frames, then gyro bias, velocity and gravity from the IMU between them; the filter
  // starts at the first frame. It is preferred to the IMU's stationary alignment even where that
  // looks usable: a rig gliding at constant velocity (a drone) reads as rest to the IMU alone.
  // With the online offset, first the frames its first estimate needs (2 s at 20 Hz): the start
  // then uses it too.
  const std::size_t lookahead =
      td_est ? std::max<std::size_t>(21, static_cast<std::size_t>(settings.time_offset.min_pairs) + 1) : 21;
  while (ahead.size() < lookahead && track_next()) {
  }
  const double td0 = td_est && td_est->estimate() ? td_est->estimate()->offset_s : 0.0;
  std::vector<TrackedFrame> first;
  for (const auto& f : ahead) {
    if (first.size() == 21) break;
    first.push_back(*f);
    first.back().t_ns += static_cast<std::int64_t>(std::llround(td0 * 1e9));
  }
  const auto di = settings.warm_start ? std::nullopt
                                      : initialise_dynamic(first, rec.imu, seq.calib, seq.t_body_cam, ps.ins.gravity);
  if (settings.warm_start) {
    if (rec.truth.empty()) throw InvalidArgument("--warm-start starts from the ground truth: give --groundtruth");
    const std::int64_t t_start = frames.front().t_ns + offset_ns + static_cast<std::int64_t>(std::llround(td0 * 1e9));
    ps.initial_state = truth_state_at(rec.truth, t_start);
    ps.ins.init_sigma_velocity = 0.02;
    ps.ins.init_sigma_tilt_rad = 0.005;
    ps.ins.init_sigma_yaw_rad = 0.005;
    std::erase_if(span.imu, [&](const imu::ImuSample& s) { return s.t_ns < t_start; });
    std::erase_if(span.mag, [&](const imu::MagSample& s) { return s.t_ns < t_start; });
    init = "warm start from the ground truth at the first frame (speed " +
           fmt_num(std::round(ps.initial_state->v.norm() * 1000) / 1000) + " m/s)";
  } else if (!di && !stationary) {
    throw NoResult("the recording starts moving and the first " + std::to_string(first.size()) +
                   " stereo frames did not give a visual-inertial start (too few tracked corners, or a gravity "
                   "estimate off by more than 0.5 m/s^2); try --no-vision");
  }
  if (di) {
    ps.initial_state = di->state;
    ps.ins.init_sigma_velocity = 0.1;
    ps.ins.init_sigma_tilt_rad = 0.02;
    ps.ins.init_sigma_gyro_bias = 0.002;
    ps.ins.init_sigma_yaw_rad = 0.01;
    std::erase_if(span.imu, [&](const imu::ImuSample& s) { return s.t_ns < di->state.t_ns; });
    std::erase_if(span.mag, [&](const imu::MagSample& s) { return s.t_ns < di->state.t_ns; });
    init = std::string(stationary ? "visual-inertial start (the IMU alone saw a stationary start)"
                                  : "visual-inertial start (moving)") +
           ": stereo odometry over " + std::to_string(di->frames_used) +
           " frames, then gyro bias, velocity and gravity from the IMU (|g| off by " +
           fmt_num(std::round(di->gravity_residual_mps2 * 1000) / 1000) + " m/s^2, speed " +
           fmt_num(std::round(di->state.v.norm() * 1000) / 1000) + " m/s)";
  }
  const std::int64_t first_frame = frames.front().t_ns + offset_ns;
  const std::int64_t last_frame = frames.back().t_ns + offset_ns;
  out.stats.first_frame_t_ns = first_frame;
  out.stats.last_frame_t_ns = last_frame;
  // The IMU up to the last frame: after it the cameras no longer hold the estimate.
  std::erase_if(span.imu, [&](const imu::ImuSample& s) { return s.t_ns > last_frame + 5'000'000; });
  std::erase_if(span.mag, [&](const imu::MagSample& s) { return s.t_ns > last_frame + 5'000'000; });

  auto updater = std::make_shared<VisualUpdater>(seq.t_body_cam, seq.calib, settings.update);
  auto before = [&](imu::Positioner4D& pos, std::int64_t t_next) {
    for (;;) {
      if (ahead.empty() && !track_next()) return;
      if (ahead.front()->t_ns > t_next) return;
      auto tracked = ahead.front();
      ahead.pop_front();
      pos.push_aiding(
          tracked->t_ns, [updater, tracked, &ms, &ms_up, &rec, &td_est](imu::InsFilter& f, std::int64_t t_state) {
            const auto t0 = std::chrono::steady_clock::now();
            if (td_est && td_est->estimate()) updater->set_time_offset(td_est->estimate()->offset_s);
            const std::uint32_t flags = updater->apply(f, t_state, *tracked, gyro_at(rec.imu, t_state));
            const double up = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            ms_up.push_back(up);
            if (!ms.empty()) ms.back() += up;
            return flags;
          });
    }
  };
  out.trajectory = imu::run_positioning(span, ps, smooth, progress, before);
  // The result covers the cameras' span.
  std::erase_if(out.trajectory.poses, [&](const imu::Pose4D& p) { return p.t_ns < first_frame; });
  const auto& us = updater->stats();
  out.stats.frames_used = us.frames_updated;
  out.stats.gated = us.corners_gated;
  out.stats.anchors = us.anchors;
  out.stats.landmarks = us.landmarks_made;
  out.stats.median_tracks = median_of(tracks);
  out.stats.median_stereo = median_of(stereo_n);
  out.stats.ms_per_frame_median = median_of(ms);
  out.stats.ms_pyramid = median_of(ms_pyr);
  out.stats.ms_temporal = median_of(ms_tmp);
  out.stats.ms_detect = median_of(ms_det);
  out.stats.ms_stereo = median_of(ms_st);
  out.stats.ms_update = median_of(ms_up);
  out.stats.initialised_t_s = static_cast<double>(us.first_anchor_t_ns - t_imu0) * 1e-9;
  out.stats.time_offset_s = settings.camera_time_offset_s + us.time_offset_s;
  out.stats.time_offset_estimated = settings.estimate_time_offset;
  if (td_est && td_est->estimate()) {
    out.stats.time_offset_sigma_s = td_est->estimate()->sigma_s;
    out.stats.time_offset_pairs = td_est->estimate()->pairs;
  }
  out.stats.initialisation = init + (us.cold_velocity ? "; velocity from the prior at the first frame (cold)" : "");
  out.landmarks = updater->landmarks();
  return out;
}

VioResult run_visual_inertial(const imu::Recording& rec, const std::filesystem::path& stereo_root,
                              const imu::PositionerSettings& positioner, const VioSettings& settings, bool smooth,
                              const imu::ProgressFn& progress) {
  return run_visual_inertial(rec, stereo::asl_sequence(stereo_root), positioner, settings, smooth, progress);
}

}  // namespace nav4d::vio
