/// @file
/// @brief The online camera-IMU time offset (see time_offset.hpp and docs/vio.md).
#include "nav4d/vio/time_offset.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/spacetime/so3.hpp"
#include "nav4d/vio/visual_update.hpp"

namespace nav4d::vio {

Eigen::Matrix3d integrate_gyro(const std::vector<imu::ImuSample>& imu, std::int64_t t0, std::int64_t t1,
                               const Eigen::Vector3d& bias_radps) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (imu.empty() || !(t1 > t0)) return Eigen::Matrix3d::Identity();
  // Each sample is the rate at its stamp, linear between samples (as the filter's midpoint
  // integration reads them); each piece takes the rate at its middle. Outside the samples the
  // first or last rate holds.
  auto it =
      std::upper_bound(imu.begin(), imu.end(), t0, [](std::int64_t t, const imu::ImuSample& s) { return t < s.t_ns; });
  if (it != imu.begin()) --it;
  std::int64_t a = t0;
  while (a < t1) {
    const bool last = it + 1 == imu.end();
    const std::int64_t seg_end = last ? t1 : std::max(a, (it + 1)->t_ns);
    const std::int64_t b = std::min(seg_end, t1);
    Eigen::Vector3d w = it->gyro_radps;
    if (!last && a >= it->t_ns) {
      const double span = static_cast<double>((it + 1)->t_ns - it->t_ns);
      const double u = (0.5 * static_cast<double>(a + b) - static_cast<double>(it->t_ns)) / span;
      w += ((it + 1)->gyro_radps - it->gyro_radps) * u;
    }
    const double dt = static_cast<double>(b - a) * 1e-9;
    if (dt > 0) q = q * spacetime::exp_so3((w - bias_radps) * dt);
    a = b;
    if (!last && b >= (it + 1)->t_ns) ++it;
  }
  return q.normalized().toRotationMatrix();
}

std::optional<Eigen::Matrix3d> visual_rotation(const TrackedFrame& prev, const TrackedFrame& cur,
                                               const stereo::StereoCalib& calib, const Eigen::Isometry3d& t_body_cam) {
  const auto t_cur_prev = pnp_pose(stereo_points(prev, calib), cur, calib, 50, 0.99);
  if (!t_cur_prev) return std::nullopt;
  const Eigen::Matrix3d r_bc = t_body_cam.linear();
  return Eigen::Matrix3d(r_bc * t_cur_prev->linear().transpose() * r_bc.transpose());
}

void TimeOffsetSettings::validate() const {
  require_positive("time offset search_s", search_s);
  require_positive("time offset window_s", window_s);
  require_positive("time offset outlier_rad", outlier_rad);
  if (every_frames < 1) throw InvalidArgument("time offset every_frames must be >= 1");
  if (min_pairs < 10) throw InvalidArgument("time offset min_pairs must be >= 10");
}

TimeOffsetEstimator::TimeOffsetEstimator(const std::vector<imu::ImuSample>& imu, const TimeOffsetSettings& settings)
    : imu_(imu), s_(settings) {
  s_.validate();
}

void TimeOffsetEstimator::add(std::int64_t t0_ns, std::int64_t t1_ns, const Eigen::Matrix3d& r_b0_b1) {
  if (!(t1_ns > t0_ns) || !r_b0_b1.allFinite()) return;
  pairs_.push_back({t0_ns, t1_ns, r_b0_b1});
  const auto window_ns = static_cast<std::int64_t>(s_.window_s * 1e9);
  while (!pairs_.empty() && pairs_.front().t1 < t1_ns - window_ns) pairs_.pop_front();
  if (++since_fit_ >= s_.every_frames && pairs_.size() >= static_cast<std::size_t>(s_.min_pairs)) refit();
}

double TimeOffsetEstimator::cost(double shift_s, std::size_t* used, Eigen::Vector3d* bias) const {
  const auto shift = static_cast<std::int64_t>(std::llround(shift_s * 1e9));
  // r_k = log(R_gyro^T R_vision) = -b dt_k + noise: the bias by least squares, then the
  // residuals, each capped at the outlier bound (a truncated quadratic: continuous in the shift).
  std::vector<Eigen::Vector3d> r;
  std::vector<double> dts;
  r.reserve(pairs_.size());
  dts.reserve(pairs_.size());
  Eigen::Vector3d num = Eigen::Vector3d::Zero();
  double den = 0.0;
  for (const auto& p : pairs_) {
    const Eigen::Matrix3d g = integrate_gyro(imu_, p.t0 + shift, p.t1 + shift);
    const Eigen::Vector3d e = spacetime::log_so3(Eigen::Quaterniond(g.transpose() * p.r));
    const double dt = static_cast<double>(p.t1 - p.t0) * 1e-9;
    r.push_back(e);
    dts.push_back(dt);
    if (e.norm() < 3 * s_.outlier_rad) {
      num += e * dt;
      den += dt * dt;
    }
  }
  const Eigen::Vector3d b = den > 0 ? Eigen::Vector3d(-num / den) : Eigen::Vector3d::Zero();
  double j = 0.0;
  std::size_t n = 0;
  const double cap = s_.outlier_rad * s_.outlier_rad;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double e2 = (r[k] + b * dts[k]).squaredNorm();
    if (e2 < cap) ++n;
    j += std::min(e2, cap);
  }
  if (used) *used = n;
  if (bias) *bias = b;
  return j;
}

void TimeOffsetEstimator::refit() {
  since_fit_ = 0;
  // Coarse on the whole range the first time, then around the last estimate; a parabola through
  // the best step and its neighbours gives the minimum and the curvature.
  const double step = current_ ? 0.001 : 0.002;
  const double centre = current_ ? current_->offset_s : 0.0;
  const double half = current_ ? 0.012 : s_.search_s;
  const int n = static_cast<int>(std::lround(half / step));
  std::vector<double> j(static_cast<std::size_t>(2 * n + 1));
  std::size_t best = 0;
  for (int i = -n; i <= n; ++i) {
    const auto k = static_cast<std::size_t>(i + n);
    j[k] = cost(centre + i * step, nullptr, nullptr);
    if (j[k] < j[best]) best = k;
  }
  if (best == 0 || best + 1 == j.size()) {
    // At the edge of the range: no minimum inside it (the next fit looks around the edge).
    if (current_) current_->offset_s = centre + (static_cast<double>(best) - n) * step;
    return;
  }
  const double jm = j[best - 1], j0 = j[best], jp = j[best + 1];
  const double a = (jm + jp - 2 * j0) / (2 * step * step);  // J = J0 + a (s - s*)^2
  if (!(a > 0.0)) return;
  const double shift = (jp - jm) / (4 * a * step);
  const double s_best = centre + (static_cast<double>(best) - n) * step - shift;
  std::size_t used = 0;
  Eigen::Vector3d bias;
  const double j_best = cost(s_best, &used, &bias);
  if (used < static_cast<std::size_t>(s_.min_pairs) / 2) return;
  const double sigma2 = j_best / std::max(1.0, 3.0 * static_cast<double>(used) - 4.0);
  TimeOffsetEstimate e;
  e.offset_s = s_best;
  e.sigma_s = std::sqrt(sigma2 / a);
  e.gyro_bias_residual_radps = bias.norm();
  e.pairs = used;
  current_ = e;
}

}  // namespace nav4d::vio
