/// @file
/// @brief Trajectory accuracy as evo defines it: timestamp association, Umeyama alignment
/// (SE3, Sim3 or none), absolute trajectory error (ATE) and relative pose error (RPE); and the
/// orientation error of the BROAD protocol.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/core/enum_names.hpp"
#include "nav4d/core/stamped_pose.hpp"

namespace nav4d::eval {

/// kPosYaw: translation and a rotation about the world z axis only (4 DoF: what a visual-inertial
/// estimate cannot observe, its gravity direction being known).
enum class Alignment { kNone, kSe3, kSim3, kPosYaw };
inline constexpr EnumNames<Alignment, 4> kAlignmentNames{
    {{Alignment::kNone, "none"}, {Alignment::kSe3, "se3"}, {Alignment::kSim3, "sim3"}, {Alignment::kPosYaw, "posyaw"}}};
[[nodiscard]] Alignment parse_alignment(const std::string& text);
[[nodiscard]] std::string to_string(Alignment a);

/// Pairs of indices (gt, est) whose stamps differ by at most max_dt_s (nearest neighbour, evo's
/// t_max_diff default 0.01 s).
struct Association {
  std::vector<std::size_t> gt;
  std::vector<std::size_t> est;
};
[[nodiscard]] Association associate(const StampedTrajectory& gt, const StampedTrajectory& est, double max_dt_s = 0.01);

/// Similarity transform mapping est points onto gt points: gt ~ s R est + t (Umeyama 1991).
struct Similarity {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double s = 1.0;
};
/// Least-squares alignment of corresponding points (columns). Throws InvalidArgument with fewer
/// than 3 points or degenerate (collinear) data for SE3/Sim3.
[[nodiscard]] Similarity umeyama(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& gt, bool with_scale);

struct ErrorStats {
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;
  double min = 0.0;
  double max = 0.0;
  std::size_t count = 0;
};
[[nodiscard]] ErrorStats stats_of(std::vector<double> errors);

struct TrajectoryErrors {
  Alignment alignment = Alignment::kSe3;
  Similarity transform;
  std::size_t matched = 0;
  double gt_length_m = 0.0;  ///< path length of the matched ground truth
  ErrorStats ate_m;          ///< translation ATE, m
  ErrorStats ate_rot_deg;    ///< rotation part of the absolute error, deg
  double rpe_delta_s = 1.0;
  ErrorStats rpe_trans_m;  ///< translation RPE over rpe_delta_s
  ErrorStats rpe_rot_deg;
  /// ATE RMSE as a share of the travelled distance, %.
  [[nodiscard]] double ate_percent_of_distance() const {
    return gt_length_m > 0 ? 100.0 * ate_m.rmse / gt_length_m : 0.0;
  }
};

/// ATE and RPE of `est` against `gt`. Throws InvalidArgument if fewer than 3 stamps match.
[[nodiscard]] TrajectoryErrors evaluate(const StampedTrajectory& gt, const StampedTrajectory& est, Alignment alignment,
                                        double rpe_delta_s = 1.0, double max_dt_s = 0.01);

/// Drift figures: relative translation error of segments of given path lengths (KITTI/evo "RPE
/// by distance": for every matched pose, the first later one at least d metres along the ground
/// truth; the error of the relative motion, as % of the segment's length) and the end-point error
/// after aligning the first pose, as % of the distance.
struct DriftErrors {
  std::vector<std::pair<double, ErrorStats>> rpe_percent;  ///< per segment length d (m)
  double end_drift_percent = 0.0;
  double gt_length_m = 0.0;
};
/// Throws InvalidArgument if fewer than 3 stamps match.
[[nodiscard]] DriftErrors drift_errors(const StampedTrajectory& gt, const StampedTrajectory& est,
                                       const std::vector<double>& segments_m, double max_dt_s = 0.01);

/// Orientation error of q_est * q_ref^-1 (BROAD protocol), split into heading (about world z)
/// and inclination. `scored[i]` selects gt samples (movement = 1 and a valid reference). With
/// `remove_heading_offset`, for an estimate whose heading has no absolute reference (visual
/// fixed points without a magnetometer: its world's yaw is the first camera's), the constant
/// heading offset (the circular mean of the heading errors) is removed first and reported.
struct OrientationErrors {
  ErrorStats total_deg;
  ErrorStats heading_deg;
  ErrorStats inclination_deg;
  std::optional<double> heading_offset_deg;  ///< the offset removed, if it was
};
[[nodiscard]] OrientationErrors orientation_errors(const StampedTrajectory& gt, const std::vector<bool>& scored,
                                                   const StampedTrajectory& est, double max_dt_s = 0.002,
                                                   bool remove_heading_offset = false);

/// A run's accuracy against its reference, as summary.json's "accuracy" reports it.
struct RunAccuracy {
  // Positions (INS runs with at least 3 complete reference poses; max_dt 3 ms).
  std::optional<TrajectoryErrors> se3;     ///< SE(3)-aligned ATE and 1 s RPE
  std::optional<TrajectoryErrors> posyaw;  ///< position + yaw (4-DoF) alignment
  std::optional<DriftErrors> drift;        ///< RPE per 1, 2, 5 m and end-point drift
  std::optional<std::string> error;        ///< why positions could not be scored
  // Orientation (every run with a reference; max_dt 2 ms).
  std::optional<OrientationErrors> orientation;
  std::optional<std::string> orientation_error;
};
/// Scores an estimate against a reference: positions (when `positions`, the INS's runs) and
/// orientation. What cannot be scored (too few matched poses) is named in the error fields.
/// `heading_free`: the estimate's heading has no absolute reference (orientation_errors).
[[nodiscard]] RunAccuracy score_run(const ReferenceTrajectory& reference, const StampedTrajectory& est, bool positions,
                                    bool heading_free = false);

/// Errors of an estimate against a reference in the same local frame (z up), without alignment:
/// what a geo-referenced run is judged by. At each reference time inside the estimate's span
/// (positions interpolated linearly, attitudes by slerp).
struct LocalFrameErrors {
  std::size_t count = 0;
  ErrorStats horizontal_m, vertical_m;      ///< |dx, dy| and |dz|
  ErrorStats along_track_m, cross_track_m;  ///< |horizontal error| along and across the reference's velocity
  double horizontal_p95_m = 0.0;
  /// |attitude difference| about the reference's horizontal forward axis, its left axis and up.
  ErrorStats roll_deg, pitch_deg, yaw_deg;
  std::vector<double> t_s;                  ///< reference times (s after the first reference sample)
  std::vector<double> horizontal_series_m;  ///< the horizontal error at each of them
};
/// Throws NoResult if fewer than 2 reference samples lie in the estimate's span.
[[nodiscard]] LocalFrameErrors local_frame_errors(const StampedTrajectory& reference,
                                                  const StampedTrajectory& estimate);
/// The p-quantile (0..1) of values (linear between order statistics); 0 for none.
[[nodiscard]] double quantile(std::vector<double> values, double p);

/// A fixed-width text table of trajectory errors (rmse, mean, median, max of ATE and RPE).
[[nodiscard]] std::string to_table(const TrajectoryErrors& e);

}  // namespace nav4d::eval
