/// @file
/// @brief A GNSS-referenced run against a geo-referenced truth.
#include "nav4d/gnss/gnss_score.hpp"

#include <algorithm>
#include <cmath>

#include "nav4d/core/error.hpp"
#include "nav4d/core/stamped_pose.hpp"
#include "nav4d/geo/geodesy.hpp"

namespace nav4d::gnss {

std::optional<GnssScore> score_against_truth(const imu::Recording& rec, const std::vector<imu::Pose4D>& poses,
                                             WorldFrame frame, const Geodetic& run_datum,
                                             const std::vector<Outage>& outages) {
  if (rec.truth.empty() || rec.truth_frame != WorldFrame::kEnu || poses.size() < 2 || rec.imu.empty()) {
    return std::nullopt;
  }
  // The truth is ENU at the recording's datum; the estimate ENU at the run's.
  const geo::LocalFrame run_enu(run_datum);
  const std::optional<geo::LocalFrame> truth_enu =
      rec.datum ? std::optional<geo::LocalFrame>(*rec.datum) : std::nullopt;
  StampedTrajectory ref, est;
  for (const auto& t : rec.truth) {
    if (!t.position_valid) continue;
    StampedPose p{t.t_ns, t.p_world, t.q_world_body};
    if (truth_enu) {
      p.p = run_enu.enu_from_ecef(truth_enu->ecef_from_enu(t.p_world));
      p.q = Eigen::Quaterniond(run_enu.r_ecef_enu().transpose() * truth_enu->r_ecef_enu() *
                               t.q_world_body.toRotationMatrix());
    }
    ref.push_back(p);
  }
  if (ref.empty()) return std::nullopt;
  const Eigen::Matrix3d r_enu_frame = rotation_from_enu(frame).transpose();
  const Eigen::Quaterniond q_enu_frame(r_enu_frame);
  for (const auto& p : poses) est.push_back({p.t_ns, r_enu_frame * p.p, (q_enu_frame * p.q_world_body).normalized()});
  GnssScore s;
  try {
    s.errors = eval::local_frame_errors(ref, est);
  } catch (const NoResult&) {
    return std::nullopt;
  }
  // Per outage: the error at its end and its maximum inside it.
  const double t_ref0 = static_cast<double>(ref[0].t_ns - rec.imu.front().t_ns) * 1e-9;
  for (const auto& o : outages) {
    double at_end = -1.0, max_in = 0.0, best_dt = 1e9;
    for (std::size_t k = 0; k < s.errors.t_s.size(); ++k) {
      const double t = s.errors.t_s[k] + t_ref0;
      if (t >= o.start_s && t <= o.start_s + o.duration_s) max_in = std::max(max_in, s.errors.horizontal_series_m[k]);
      const double dt = std::abs(t - (o.start_s + o.duration_s));
      if (dt < best_dt) best_dt = dt, at_end = s.errors.horizontal_series_m[k];
    }
    if (best_dt < 0.5) s.outages.push_back({o, at_end, max_in});
  }
  return s;
}

}  // namespace nav4d::gnss
