/// @file
/// @brief Visual fixed-point updates (see visual_update.hpp and docs/vio.md).
#include "nav4d/vio/visual_update.hpp"
#include "nav4d/spacetime/so3.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/imu/positioner4d.hpp"

namespace nav4d::vio {
namespace {

constexpr int kP = 0, kV = 3, kT = 6;

}  // namespace

void VisualUpdateSettings::validate() const {
  require_positive("pixel_sigma", pixel_sigma);
  require_positive("gate_chi2", gate_chi2);
  require_positive("min_depth_m", min_depth_m);
  if (!(max_depth_m > min_depth_m)) throw InvalidArgument("max_depth_m must exceed min_depth_m");
  require_positive("init_velocity_sigma_mps", init_velocity_sigma_mps);
  require_positive("anchor_position_sigma_m", anchor_position_sigma_m);
  if (ungated_frames < 0) throw InvalidArgument("ungated_frames must be >= 0");
  if (max_corners_per_update < 3) throw InvalidArgument("max_corners_per_update must be >= 3");
  if (refine_sightings < 0) throw InvalidArgument("refine_sightings must be >= 0");
}

std::optional<StereoProjection> project_stereo(const imu::NavState& x, double dt, const Eigen::Isometry3d& t_body_cam,
                                               const stereo::StereoCalib& calib, const Eigen::Vector3d& p_world,
                                               const Eigen::Vector3d& omega_body) {
  // The body at the frame's time: moved back by dt along the velocity and the body rate.
  const Eigen::Matrix3d r_wb = x.q.toRotationMatrix() * spacetime::exp_so3(-omega_body * dt).toRotationMatrix();
  const Eigen::Matrix3d r_cb = t_body_cam.linear().transpose();
  const Eigen::Matrix3d r_cw = r_cb * r_wb.transpose();
  const Eigen::Vector3d p_wb = x.p - x.v * dt;
  const Eigen::Vector3d a = p_world - p_wb;
  const Eigen::Vector3d pc = r_cw * a - r_cb * t_body_cam.translation();
  if (!(pc.z() > 0.01)) return std::nullopt;
  const double f = calib.f, b = calib.baseline_m, iz = 1.0 / pc.z();
  StereoProjection out;
  out.depth = pc.z();
  out.z = Eigen::Vector3d(f * pc.x() * iz + calib.cx0, f * pc.y() * iz + calib.cy, f * (pc.x() - b) * iz + calib.cx0);
  Eigen::Matrix3d jp;
  jp << f * iz, 0, -f * pc.x() * iz * iz,  //
      0, f * iz, -f * pc.y() * iz * iz,    //
      f * iz, 0, -f * (pc.x() - b) * iz * iz;
  out.h_point = jp * r_cw;
  out.h_state.block<3, 3>(0, kP) = -out.h_point;
  out.h_state.block<3, 3>(0, kV) = out.h_point * dt;
  out.h_state.block<3, 3>(0, kT) = jp * r_cw * spacetime::skew(a);
  return out;
}

std::optional<Triangulated> triangulate(const stereo::StereoCalib& calib, double u_left, double v, double u_right,
                                        double pixel_sigma) {
  const double d = u_left - u_right - calib.doffs;
  if (!(d > 0.0)) return std::nullopt;
  const double f = calib.f, b = calib.baseline_m, du = u_left - calib.cx0, dv = v - calib.cy;
  Triangulated t;
  t.p_cam = Eigen::Vector3d(du * b / d, dv * b / d, f * b / d);
  Eigen::Matrix3d j;  // d(x, y, z) / d(u_left, v, u_right)
  const double d2 = d * d;
  j << b / d - du * b / d2, 0, du * b / d2,  //
      -dv * b / d2, b / d, dv * b / d2,      //
      -f * b / d2, 0, f * b / d2;
  t.cov = pixel_sigma * pixel_sigma * j * j.transpose();
  return t;
}

std::unordered_map<std::uint64_t, Eigen::Vector3d> stereo_points(const TrackedFrame& frame,
                                                                 const stereo::StereoCalib& calib, double min_depth_m,
                                                                 double max_depth_m) {
  std::unordered_map<std::uint64_t, Eigen::Vector3d> points;
  points.reserve(frame.features.size());
  for (const auto& f : frame.features) {
    if (!f.right_u) continue;
    const auto t = triangulate(calib, f.left.x(), f.left.y(), *f.right_u, 1.0);
    if (t && t->p_cam.z() > min_depth_m && t->p_cam.z() < max_depth_m) points.emplace(f.id, t->p_cam);
  }
  return points;
}

std::optional<Eigen::Isometry3d> pnp_pose(const std::unordered_map<std::uint64_t, Eigen::Vector3d>& points,
                                          const TrackedFrame& frame, const stereo::StereoCalib& calib, int iterations,
                                          double confidence) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (const auto& f : frame.features) {
    const auto it = points.find(f.id);
    if (it == points.end()) continue;
    obj.emplace_back(it->second.x(), it->second.y(), it->second.z());
    img.emplace_back(f.left.x(), f.left.y());
  }
  if (obj.size() < 12) return std::nullopt;
  const cv::Matx33d k(calib.f, 0, calib.cx0, 0, calib.f, calib.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  if (!cv::solvePnPRansac(obj, img, k, cv::noArray(), rvec, tvec, false, iterations, 1.5, confidence, inliers,
                          cv::SOLVEPNP_ITERATIVE) ||
      inliers.size() < 10) {
    return std::nullopt;
  }
  cv::Mat rm;
  cv::Rodrigues(rvec, rm);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = rm.at<double>(r, c);
    t.translation()(r) = tvec.at<double>(r);
  }
  return t;
}

VisualUpdater::VisualUpdater(const Eigen::Isometry3d& t_body_cam, const stereo::StereoCalib& calib,
                             const VisualUpdateSettings& settings)
    : t_bc_(t_body_cam), calib_(calib), s_(settings) {
  s_.validate();
  require_positive("rectified focal length", calib.f);
  require_positive("baseline", calib.baseline_m);
}

void VisualUpdater::anchor(imu::InsFilter& filter, std::int64_t t_ns) {
  // The map starts here: its frame is the filter's pose now. The position is known to the map's
  // precision by definition (the gauge), its correlations dropped. A velocity the filter knows
  // less well than a hand-held or flying rig's prior (an unaided stretch before the first frame)
  // is replaced by that prior: zero with init_velocity_sigma_mps.
  imu::StateCov p = filter.covariance();
  p.block<3, imu::kStateDim>(kP, 0).setZero();
  p.block<imu::kStateDim, 3>(0, kP).setZero();
  p.block<3, 3>(kP, kP) = Eigen::Matrix3d::Identity() * s_.anchor_position_sigma_m * s_.anchor_position_sigma_m;
  const double v_sigma = std::sqrt(p.block<3, 3>(kV, kV).diagonal().maxCoeff());
  const bool cold = v_sigma > s_.init_velocity_sigma_mps;
  if (cold) {
    p.block<3, imu::kStateDim>(kV, 0).setZero();
    p.block<imu::kStateDim, 3>(0, kV).setZero();
    p.block<3, 3>(kV, kV) = Eigen::Matrix3d::Identity() * 1e6;
  }
  filter.set_covariance(p);
  if (cold) {
    Eigen::Matrix<double, 3, imu::kStateDim> h = Eigen::Matrix<double, 3, imu::kStateDim>::Zero();
    h.block<3, 3>(0, kV).setIdentity();
    const double r = s_.init_velocity_sigma_mps * s_.init_velocity_sigma_mps;
    filter.update(-filter.state().v, h, Eigen::Matrix3d::Identity() * r, 0.0);
  }
  if (stats_.anchors == 0) {
    stats_.first_anchor_t_ns = t_ns;
    stats_.cold_velocity = cold;
  }
  ++stats_.anchors;
  since_anchor_ = 0;
  for (auto& [id, l] : live_) retired_.push_back(l);
  live_.clear();
}

std::uint32_t VisualUpdater::apply(imu::InsFilter& filter, std::int64_t state_t_ns, const TrackedFrame& frame,
                                   const Eigen::Vector3d& gyro_raw) {
  ++stats_.frames;
  // The frame was taken td_ later than its stamp says (the online correction; 0 unless estimated).
  const double dt = static_cast<double>(state_t_ns - frame.t_ns) * 1e-9 - td_;
  // Without a single live landmark the map has nothing to hold: start it (again) at the first
  // frame with enough stereo corners to make one; until then the filter runs on the IMU alone.
  if (live_.empty()) {
    std::size_t stereo = 0;
    for (const auto& f : frame.features) stereo += f.right_u ? 1U : 0U;
    if (stereo < 10) return imu::kFlagVisionLost;
    anchor(filter, frame.t_ns);
  }

  // Reprojection updates of the corners whose landmark is known.
  const double r_px = s_.pixel_sigma * s_.pixel_sigma;
  struct Row {
    std::uint64_t id;
    Eigen::Vector3d y;
    Eigen::Matrix<double, 3, imu::kStateDim> h;
    Eigen::Matrix3d r;
    int dim;
  };
  std::vector<Row> rows;
  const imu::NavState x = filter.state();
  const Eigen::Vector3d omega = gyro_raw - x.bg;
  const bool gated = since_anchor_ >= s_.ungated_frames;
  for (const auto& f : frame.features) {
    auto it = live_.find(f.id);
    if (it == live_.end()) continue;
    const auto proj = project_stereo(x, dt, t_bc_, calib_, it->second.p_world, omega);
    if (!proj) continue;
    Row row{f.id, Eigen::Vector3d::Zero(), proj->h_state, Eigen::Matrix3d::Zero(), f.right_u ? 3 : 2};
    row.y = Eigen::Vector3d(f.left.x(), f.left.y(), f.right_u.value_or(proj->z.z())) - proj->z;
    row.r = Eigen::Matrix3d::Identity() * r_px + proj->h_point * it->second.cov * proj->h_point.transpose();
    if (row.dim == 2) {
      row.y.z() = 0.0;
      row.h.row(2).setZero();
      row.r.row(2).setZero();
      row.r.col(2).setZero();
      row.r(2, 2) = 1.0;
    }
    if (gated) {
      const Eigen::Matrix3d s = row.h * filter.covariance() * row.h.transpose() + row.r;
      const double chi2 = row.y.dot(s.ldlt().solve(row.y));
      if (!(chi2 <= s_.gate_chi2)) {
        ++stats_.corners_gated;
        retired_.push_back(it->second);
        live_.erase(it);
        continue;
      }
    }
    rows.push_back(row);
  }
  // The oldest landmarks first (they hold the map best), at most max_corners_per_update.
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.id < b.id; });
  if (rows.size() > static_cast<std::size_t>(s_.max_corners_per_update))
    rows.resize(static_cast<std::size_t>(s_.max_corners_per_update));
  std::uint32_t flags = imu::kFlagVisionLost;
  if (rows.size() >= 3) {
    // Information form: the corners' noise is block diagonal, so H^T R^-1 H and H^T R^-1 y sum
    // over the corners and the update is a 15 x 15 solve (the Kalman form would factor a
    // 3n x 3n innovation covariance; the same posterior, tested).
    imu::StateCov info = imu::StateCov::Zero();
    imu::ErrorState b = imu::ErrorState::Zero();
    for (const auto& row : rows) {
      const Eigen::Matrix3d r_inv = row.r.inverse();
      const Eigen::Matrix<double, imu::kStateDim, 3> ht_rinv = row.h.transpose() * r_inv;
      info.noalias() += ht_rinv * row.h;
      b.noalias() += ht_rinv * row.y;
    }
    const bool updated = filter.update_information(info, b);
    if (updated) {
      flags = imu::kFlagVision;
      ++stats_.frames_updated;
      stats_.corners_used += rows.size();
      for (const auto& row : rows) ++live_[row.id].used;
    }
  }

  // Landmarks: new corners with a stereo match are triangulated at the updated pose (at the
  // frame's time, with the updated offset); young ones are refined with their next sightings.
  const imu::NavState xp = filter.state();
  const double dtp = static_cast<double>(state_t_ns - frame.t_ns) * 1e-9 - td_;
  const Eigen::Vector3d omega_p = gyro_raw - xp.bg;
  const Eigen::Matrix3d r_wb = xp.q.toRotationMatrix() * spacetime::exp_so3(-omega_p * dtp).toRotationMatrix();
  const Eigen::Matrix3d r_wc = r_wb * t_bc_.linear();
  const Eigen::Vector3d p_wb = xp.p - xp.v * dtp;
  const Eigen::Vector3d p_wc = p_wb + r_wb * t_bc_.translation();
  const Eigen::Vector3d w_world = r_wb * omega_p;
  std::unordered_map<std::uint64_t, bool> seen;
  seen.reserve(frame.features.size());
  for (const auto& f : frame.features) {
    seen[f.id] = true;
    auto it = live_.find(f.id);
    if (it != live_.end()) {
      it->second.last_t_ns = frame.t_ns;
      ++it->second.sightings;
    }
    if (!f.right_u) continue;
    const auto tri = triangulate(calib_, f.left.x(), f.left.y(), *f.right_u, s_.pixel_sigma);
    if (!tri || tri->p_cam.z() < s_.min_depth_m || tri->p_cam.z() > s_.max_depth_m) continue;
    const Eigen::Vector3d pw = r_wc * tri->p_cam + p_wc;
    const Eigen::Matrix3d cw = r_wc * tri->cov * r_wc.transpose();
    const Eigen::Vector3d dpw = xp.v + w_world.cross(pw - p_wb);  // the point seen from a later frame
    if (it == live_.end()) {
      Landmark l;
      l.id = f.id;
      l.p_world = pw;
      l.cov = cw;
      l.dp_dtime = dpw;
      l.first_t_ns = l.last_t_ns = frame.t_ns;
      live_.emplace(f.id, l);
      ++stats_.landmarks_made;
    } else if (it->second.sightings <= s_.refine_sightings + 1) {
      Landmark& l = it->second;
      const Eigen::Matrix3d i0 = l.cov.inverse(), i1 = cw.inverse();
      const Eigen::Matrix3d c = (i0 + i1).inverse();
      l.p_world = c * (i0 * l.p_world + i1 * pw);
      l.dp_dtime = c * (i0 * l.dp_dtime + i1 * dpw);
      l.cov = 0.5 * (c + c.transpose());
    }
  }
  // Tracks that ended retire their landmark.
  for (auto it = live_.begin(); it != live_.end();) {
    if (!seen.count(it->first)) {
      retired_.push_back(it->second);
      it = live_.erase(it);
    } else {
      ++it;
    }
  }
  ++since_anchor_;
  return flags;
}

void VisualUpdater::set_time_offset(double correction_s) {
  if (!std::isfinite(correction_s)) throw InvalidArgument("time offset correction must be finite");
  const double d = correction_s - td_;
  for (auto& [id, l] : live_) l.p_world += l.dp_dtime * d;  // made at the old offset
  td_ = correction_s;
  stats_.time_offset_s = td_;
}

std::vector<Landmark> VisualUpdater::landmarks() const {
  std::vector<Landmark> out = retired_;
  for (const auto& [id, l] : live_) out.push_back(l);
  std::sort(out.begin(), out.end(), [](const Landmark& a, const Landmark& b) { return a.id < b.id; });
  return out;
}

}  // namespace nav4d::vio
