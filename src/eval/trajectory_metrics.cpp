/// @file
/// @brief ATE/RPE and orientation errors.
#include "nav4d/eval/trajectory_metrics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/parse.hpp"
#include "nav4d/core/statistics.hpp"

namespace nav4d::eval {
namespace {
constexpr double kRadToDeg = 180.0 / M_PI;

double angle_of(const Eigen::Quaterniond& q) {
  const double w = std::min(1.0, std::abs(q.normalized().w()));
  return 2.0 * std::acos(w);
}
}  // namespace

Alignment parse_alignment(const std::string& text) {
  const std::string t = to_lower(text);
  if (const auto a = value_of(kAlignmentNames, t)) return *a;
  if (t == "4dof") return Alignment::kPosYaw;  // evo's name for the position + yaw alignment
  throw InvalidArgument("alignment '" + text + "' must be one of se3, sim3, posyaw, none");
}

std::string to_string(Alignment a) { return std::string(name_of(kAlignmentNames, a)); }

Association associate(const StampedTrajectory& gt, const StampedTrajectory& est, double max_dt_s) {
  Association a;
  a.gt.reserve(est.size());
  a.est.reserve(est.size());
  const auto max_dt = static_cast<std::int64_t>(std::llround(max_dt_s * 1e9));
  std::size_t j = 0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const std::int64_t t = est[i].t_ns;
    while (j + 1 < gt.size() && std::llabs(gt[j + 1].t_ns - t) <= std::llabs(gt[j].t_ns - t)) ++j;
    if (!gt.empty() && std::llabs(gt[j].t_ns - t) <= max_dt) {
      if (!a.gt.empty() && a.gt.back() == j) continue;  // one est per gt sample
      a.gt.push_back(j);
      a.est.push_back(i);
    }
  }
  return a;
}

Similarity umeyama(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& gt, bool with_scale) {
  const Eigen::Index n = est.cols();
  if (n < 3 || gt.cols() != n) {
    throw InvalidArgument("alignment needs at least 3 matched positions, got " + std::to_string(n));
  }
  const Eigen::Vector3d mu_e = est.rowwise().mean();
  const Eigen::Vector3d mu_g = gt.rowwise().mean();
  const Eigen::Matrix3Xd ec = est.colwise() - mu_e;
  const Eigen::Matrix3Xd gc = gt.colwise() - mu_g;
  const double var_e = ec.squaredNorm() / static_cast<double>(n);
  if (!(var_e > 1e-18)) throw InvalidArgument("alignment is degenerate: the estimate does not move");
  const Eigen::Matrix3d cov = gc * ec.transpose() / static_cast<double>(n);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(2, 2) = -1;
  Similarity out;
  out.r = svd.matrixU() * s * svd.matrixV().transpose();
  out.s = with_scale ? (svd.singularValues().asDiagonal() * s).trace() / var_e : 1.0;
  out.t = mu_g - out.s * out.r * mu_e;
  return out;
}

namespace {

/// Least squares over a rotation about z and a translation: the yaw from the centred horizontal
/// coordinates (closed form), the translation from the centroids.
Similarity align_position_yaw(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& gt) {
  const Eigen::Index n = est.cols();
  if (n < 3 || gt.cols() != n) {
    throw InvalidArgument("alignment needs at least 3 matched positions, got " + std::to_string(n));
  }
  const Eigen::Vector3d mu_e = est.rowwise().mean();
  const Eigen::Vector3d mu_g = gt.rowwise().mean();
  double sxy = 0.0, sxx = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Vector3d e = est.col(k) - mu_e, g = gt.col(k) - mu_g;
    sxx += e.x() * g.x() + e.y() * g.y();
    sxy += e.x() * g.y() - e.y() * g.x();
  }
  Similarity out;
  out.r = Eigen::AngleAxisd(std::atan2(sxy, sxx), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.t = mu_g - out.r * mu_e;
  return out;
}

}  // namespace

ErrorStats stats_of(std::vector<double> e) {
  ErrorStats s;
  s.count = e.size();
  if (e.empty()) return s;
  double sum = 0.0;
  double sum2 = 0.0;
  for (double x : e) {
    sum += x;
    sum2 += x * x;
  }
  const double n = static_cast<double>(e.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum2 / n);
  s.std = std::sqrt(std::max(0.0, sum2 / n - s.mean * s.mean));
  const auto [lo, hi] = std::minmax_element(e.begin(), e.end());
  s.min = *lo;
  s.max = *hi;
  s.median = *median(std::move(e));
  return s;
}

TrajectoryErrors evaluate(const StampedTrajectory& gt, const StampedTrajectory& est, Alignment alignment,
                          double rpe_delta_s, double max_dt_s) {
  if (!(rpe_delta_s > 0 && std::isfinite(rpe_delta_s))) {
    throw InvalidArgument("RPE delta = " + fmt_num(rpe_delta_s) + " s must be finite and > 0");
  }
  if (!(max_dt_s >= 0 && std::isfinite(max_dt_s))) {
    throw InvalidArgument("max_dt = " + fmt_num(max_dt_s) + " s must be finite and >= 0");
  }
  const Association a = associate(gt, est, max_dt_s);
  if (a.gt.size() < 3) {
    throw InvalidArgument("only " + std::to_string(a.gt.size()) +
                          " timestamps of the estimate match the ground truth within " + fmt_num(max_dt_s) +
                          " s; at least 3 are needed (same clock?)");
  }
  const auto n = static_cast<Eigen::Index>(a.gt.size());
  Eigen::Matrix3Xd pe(3, n);
  Eigen::Matrix3Xd pg(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    pe.col(k) = est[a.est[static_cast<std::size_t>(k)]].p;
    pg.col(k) = gt[a.gt[static_cast<std::size_t>(k)]].p;
  }
  TrajectoryErrors out;
  out.alignment = alignment;
  out.matched = a.gt.size();
  out.rpe_delta_s = rpe_delta_s;
  if (alignment == Alignment::kPosYaw) {
    out.transform = align_position_yaw(pe, pg);
  } else if (alignment != Alignment::kNone) {
    out.transform = umeyama(pe, pg, alignment == Alignment::kSim3);
  }
  const Eigen::Quaterniond qa(out.transform.r);
  std::vector<double> et;
  std::vector<double> er;
  et.reserve(a.est.size());
  er.reserve(a.est.size());
  std::vector<StampedPose> aligned(a.est.size());
  for (std::size_t k = 0; k < a.est.size(); ++k) {
    const auto& e = est[a.est[k]];
    const auto& g = gt[a.gt[k]];
    aligned[k].t_ns = e.t_ns;
    aligned[k].p = out.transform.s * out.transform.r * e.p + out.transform.t;
    aligned[k].q = (qa * e.q).normalized();
    et.push_back((aligned[k].p - g.p).norm());
    er.push_back(angle_of(g.q.conjugate() * aligned[k].q) * kRadToDeg);
    if (k > 0) out.gt_length_m += (g.p - gt[a.gt[k - 1]].p).norm();
  }
  out.ate_m = stats_of(et);
  out.ate_rot_deg = stats_of(er);
  // RPE over pairs (i, j) with t_j - t_i closest to delta (evo: E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j)).
  std::vector<double> rt;
  std::vector<double> rr;
  rt.reserve(aligned.size());
  rr.reserve(aligned.size());
  const auto delta = static_cast<std::int64_t>(std::llround(rpe_delta_s * 1e9));
  std::size_t j = 0;
  for (std::size_t i = 0; i < aligned.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < aligned.size() && aligned[j].t_ns - aligned[i].t_ns < delta) ++j;
    if (j >= aligned.size()) break;
    const auto& gi = gt[a.gt[i]];
    const auto& gj = gt[a.gt[j]];
    const auto& ei = aligned[i];
    const auto& ej = aligned[j];
    const Eigen::Quaterniond dq_g = gi.q.conjugate() * gj.q;
    const Eigen::Vector3d dp_g = gi.q.conjugate() * (gj.p - gi.p);
    const Eigen::Quaterniond dq_e = ei.q.conjugate() * ej.q;
    const Eigen::Vector3d dp_e = ei.q.conjugate() * (ej.p - ei.p);
    // E = dG^-1 dE: translation dq_g^-1 (dp_e - dp_g), rotation dq_g^-1 dq_e.
    rt.push_back((dq_g.conjugate() * (dp_e - dp_g)).norm());
    rr.push_back(angle_of(dq_g.conjugate() * dq_e) * kRadToDeg);
  }
  out.rpe_trans_m = stats_of(rt);
  out.rpe_rot_deg = stats_of(rr);
  return out;
}

DriftErrors drift_errors(const StampedTrajectory& gt, const StampedTrajectory& est,
                         const std::vector<double>& segments_m, double max_dt_s) {
  const Association a = associate(gt, est, max_dt_s);
  if (a.gt.size() < 3) {
    throw InvalidArgument("only " + std::to_string(a.gt.size()) +
                          " timestamps of the estimate match the ground truth; at least 3 are needed");
  }
  const std::size_t n = a.gt.size();
  std::vector<double> along(n, 0.0);  // ground-truth path length up to each matched pose
  for (std::size_t k = 1; k < n; ++k) along[k] = along[k - 1] + (gt[a.gt[k]].p - gt[a.gt[k - 1]].p).norm();
  DriftErrors out;
  out.gt_length_m = along[n - 1];
  for (double d : segments_m) {
    if (!(d > 0.0)) throw InvalidArgument("segment length " + fmt_num(d) + " m must be > 0");
    std::vector<double> err;
    std::size_t j = 0;
    for (std::size_t i = 0; i < n; ++i) {
      j = std::max(j, i + 1);
      while (j < n && along[j] - along[i] < d) ++j;
      if (j >= n) break;
      const auto& gi = gt[a.gt[i]];
      const auto& gj = gt[a.gt[j]];
      const auto& ei = est[a.est[i]];
      const auto& ej = est[a.est[j]];
      const Eigen::Vector3d dp_g = gi.q.conjugate() * (gj.p - gi.p);
      const Eigen::Vector3d dp_e = ei.q.conjugate() * (ej.p - ei.p);
      err.push_back(100.0 * (dp_e - dp_g).norm() / (along[j] - along[i]));
    }
    out.rpe_percent.emplace_back(d, stats_of(err));
  }
  // The estimate's first pose put on the ground truth's, then the last position compared.
  const auto& g0 = gt[a.gt[0]];
  const auto& e0 = est[a.est[0]];
  const Eigen::Quaterniond r = g0.q * e0.q.conjugate();
  const Eigen::Vector3d end = g0.p + r * (est[a.est[n - 1]].p - e0.p);
  out.end_drift_percent = out.gt_length_m > 0 ? 100.0 * (end - gt[a.gt[n - 1]].p).norm() / out.gt_length_m : 0.0;
  return out;
}

OrientationErrors orientation_errors(const StampedTrajectory& gt, const std::vector<bool>& scored,
                                     const StampedTrajectory& est, double max_dt_s, bool remove_heading_offset) {
  if (scored.size() != gt.size()) throw InvalidArgument("scored mask size differs from ground truth");
  const Association a = associate(gt, est, max_dt_s);
  const auto error_of = [&](std::size_t k) { return (est[a.est[k]].q * gt[a.gt[k]].q.conjugate()).normalized(); };
  // The heading part of an error q_e = q_heading(z) q_incl, as a rotation about world z.
  const auto heading_of = [](const Eigen::Quaterniond& qe) {
    const Eigen::Quaterniond qh(qe.w(), 0, 0, qe.z());
    return qh.norm() > 0 ? qh.normalized() : Eigen::Quaterniond::Identity();
  };
  Eigen::Quaterniond offset = Eigen::Quaterniond::Identity();
  std::optional<double> offset_deg;
  if (remove_heading_offset) {
    double s = 0.0, c = 0.0;
    for (std::size_t k = 0; k < a.gt.size(); ++k) {
      if (!scored[a.gt[k]]) continue;
      const Eigen::Quaterniond qh = heading_of(error_of(k));
      const double yaw = 2.0 * std::atan2(qh.z(), qh.w());
      s += std::sin(yaw);
      c += std::cos(yaw);
    }
    const double mean = std::atan2(s, c);
    offset = Eigen::Quaterniond(Eigen::AngleAxisd(mean, Eigen::Vector3d::UnitZ()));
    offset_deg = mean * kRadToDeg;
  }
  std::vector<double> tot;
  std::vector<double> head;
  std::vector<double> incl;
  tot.reserve(a.gt.size());
  head.reserve(a.gt.size());
  incl.reserve(a.gt.size());
  for (std::size_t k = 0; k < a.gt.size(); ++k) {
    if (!scored[a.gt[k]]) continue;
    // Error in the world frame: q_e = q_est q_ref^-1 = q_heading(z) q_incl.
    const Eigen::Quaterniond qe = (offset.conjugate() * error_of(k)).normalized();
    tot.push_back(angle_of(qe) * kRadToDeg);
    const Eigen::Quaterniond qh_n = heading_of(qe);
    head.push_back(angle_of(qh_n) * kRadToDeg);
    incl.push_back(angle_of(qh_n.conjugate() * qe) * kRadToDeg);
  }
  if (tot.empty()) throw InvalidArgument("no scored orientation samples match the estimate");
  return {stats_of(tot), stats_of(head), stats_of(incl), offset_deg};
}

RunAccuracy score_run(const ReferenceTrajectory& ref, const StampedTrajectory& est, bool positions, bool heading_free) {
  RunAccuracy a;
  if (ref.complete.size() >= 3 && positions) {
    try {
      a.se3 = evaluate(ref.complete, est, Alignment::kSe3, 1.0, 0.003);
      a.posyaw = evaluate(ref.complete, est, Alignment::kPosYaw, 1.0, 0.003);
      a.drift = drift_errors(ref.complete, est, {1.0, 2.0, 5.0}, 0.003);
    } catch (const InvalidArgument& e) {
      a.error = e.what();
    }
  }
  try {
    a.orientation = orientation_errors(ref.all, ref.scored, est, 0.002, heading_free);
  } catch (const InvalidArgument& e) {
    a.orientation_error = e.what();
  }
  return a;
}

double quantile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double x = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(x));
  const std::size_t j = std::min(i + 1, values.size() - 1);
  return values[i] + (x - static_cast<double>(i)) * (values[j] - values[i]);
}

LocalFrameErrors local_frame_errors(const StampedTrajectory& reference, const StampedTrajectory& estimate) {
  LocalFrameErrors out;
  if (estimate.size() < 2) throw NoResult("the estimate has fewer than 2 poses");
  std::vector<double> h, v, along, cross, roll, pitch, yaw;
  std::size_t j = 0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const auto& r = reference[i];
    if (r.t_ns < estimate[0].t_ns || r.t_ns > estimate[estimate.size() - 1].t_ns) continue;
    while (j + 2 < estimate.size() && estimate[j + 1].t_ns < r.t_ns) ++j;
    const auto& a = estimate[j];
    const auto& b = estimate[j + 1];
    const double w =
        b.t_ns > a.t_ns ? static_cast<double>(r.t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns) : 0.0;
    const Eigen::Vector3d p = a.p + w * (b.p - a.p);
    const Eigen::Quaterniond q = a.q.slerp(w, b.q);
    const Eigen::Vector3d e = p - r.p;
    h.push_back(e.head<2>().norm());
    v.push_back(std::abs(e.z()));
    // The reference's direction of travel from its neighbours.
    const auto& r0 = reference[i > 0 ? i - 1 : i];
    const auto& r1 = reference[i + 1 < reference.size() ? i + 1 : i];
    Eigen::Vector2d dir = (r1.p - r0.p).head<2>();
    if (dir.norm() > 1e-6) {
      dir.normalize();
      along.push_back(std::abs(dir.dot(e.head<2>())));
      cross.push_back(std::abs(dir.x() * e.y() - dir.y() * e.x()));
    }
    // The attitude difference as a world-frame rotation vector: yaw about up, roll and pitch about
    // the reference's horizontal forward and left axes.
    const Eigen::AngleAxisd aa(q * r.q.conjugate());
    const Eigen::Vector3d th = aa.angle() * aa.axis();
    Eigen::Vector3d fwd = r.q * Eigen::Vector3d::UnitX();
    fwd.z() = 0.0;
    if (fwd.norm() < 1e-6) fwd = Eigen::Vector3d::UnitY();
    fwd.normalize();
    const Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(fwd);
    constexpr double kDeg = 180.0 / M_PI;
    yaw.push_back(std::abs(th.z()) * kDeg);
    roll.push_back(std::abs(th.dot(fwd)) * kDeg);
    pitch.push_back(std::abs(th.dot(left)) * kDeg);
    out.t_s.push_back(static_cast<double>(r.t_ns - reference[0].t_ns) * 1e-9);
  }
  if (h.size() < 2) throw NoResult("fewer than 2 reference samples lie in the estimate's time span");
  out.count = h.size();
  out.horizontal_series_m = h;
  out.horizontal_p95_m = quantile(h, 0.95);
  out.horizontal_m = stats_of(std::move(h));
  out.vertical_m = stats_of(std::move(v));
  out.along_track_m = stats_of(std::move(along));
  out.cross_track_m = stats_of(std::move(cross));
  out.roll_deg = stats_of(std::move(roll));
  out.pitch_deg = stats_of(std::move(pitch));
  out.yaw_deg = stats_of(std::move(yaw));
  return out;
}

}  // namespace nav4d::eval
