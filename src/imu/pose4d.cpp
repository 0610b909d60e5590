/// @file
/// @brief Pose of a trajectory between its samples.
#include "nav4d/imu/pose4d.hpp"

#include <algorithm>
#include <string>

#include "nav4d/core/error.hpp"
#include "nav4d/core/memory.hpp"
#include "nav4d/imu/trajectory_digest.hpp"

namespace nav4d::imu {

PoseAt pose_at(const std::vector<Pose4D>& tr, std::int64_t t_ns, const Eigen::Isometry3d& t_body_sensor) {
  if (tr.empty() || t_ns < tr.front().t_ns || t_ns > tr.back().t_ns) {
    throw InvalidArgument("time " + std::to_string(t_ns) + " ns is outside the trajectory");
  }
  const auto it =
      std::lower_bound(tr.begin(), tr.end(), t_ns, [](const Pose4D& p, std::int64_t t) { return p.t_ns < t; });
  const Pose4D& b = *it;
  const Pose4D& a = it == tr.begin() ? b : *(it - 1);
  const double u = b.t_ns == a.t_ns ? 0.0 : static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  Eigen::Isometry3d t_wb = Eigen::Isometry3d::Identity();
  t_wb.linear() = a.q_world_body.slerp(u, b.q_world_body).toRotationMatrix();
  t_wb.translation() = a.p + u * (b.p - a.p);
  return {t_wb * t_body_sensor, a.v + u * (b.v - a.v)};
}

std::vector<Pose4D> poses_of(const std::vector<TruthSample>& truth) {
  std::vector<Pose4D> out(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    out[i].t_ns = truth[i].t_ns;
    out[i].p = truth[i].p_world;
    out[i].q_world_body = truth[i].q_world_body;
    out[i].v = truth[i].v_world.value_or(Eigen::Vector3d::Zero());
  }
  return out;
}

TrajectoryFigures figures_of(const std::vector<Pose4D>& p) {
  FiguresAccumulator acc;
  for (const auto& pose : p) acc.add(pose);
  return acc.figures();
}

ReferenceTrajectory reference_trajectory(const Recording& rec, WorldFrame frame) {
  return reference_trajectory(rec.truth, rec.truth_frame, frame);
}

ReferenceTrajectory reference_trajectory(const std::vector<TruthSample>& truth, std::optional<WorldFrame> truth_frame,
                                         WorldFrame frame) {
  ReferenceTrajectory r;
  // Geographic references (ENU, NED, NWU) are expressed in the output frame.
  const Eigen::Matrix3d r_out_truth =
      truth_frame ? Eigen::Matrix3d(rotation_from_enu(frame) * rotation_from_enu(*truth_frame).transpose())
                  : Eigen::Matrix3d::Identity();
  reserve_large(r.all, truth.size());
  reserve_large(r.complete, truth.size());
  r.scored.reserve(truth.size());
  for (const auto& g : truth) {
    StampedPose sp{g.t_ns, g.p_world, g.q_world_body};
    if (truth_frame) {
      sp.p = r_out_truth * g.p_world;
      sp.q = Eigen::Quaterniond(r_out_truth * g.q_world_body.toRotationMatrix());
    }
    r.all.push_back(sp);
    r.scored.push_back(g.scored && g.orientation_valid);
    if (g.position_valid && g.orientation_valid) r.complete.push_back(sp);
  }
  return r;
}

}  // namespace nav4d::imu
