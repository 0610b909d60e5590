/// @file
/// @brief The camera-IMU time offset estimated online from the rotations the cameras see: each
/// pair of consecutive tracked frames gives the body's rotation between them (stereo points of
/// the first, PnP in the second), and the offset is the shift of the gyro's clock that makes the
/// gyro's rotation over the same span agree best with them (a constant gyro bias fitted beside
/// it). The signal is the change of the rotation rate; a rig that turns at constant rate, or not
/// at all, leaves the offset open (the estimate then says so through its sigma).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "nav4d/imu/imu_types.hpp"
#include "nav4d/stereo/stereo_io.hpp"
#include "nav4d/vio/stereo_tracker.hpp"

namespace nav4d::vio {

/// The body rotation R_b0_b1 from t0 to t1 integrated from the raw gyro (each sample held over
/// its interval), bias_radps subtracted.
[[nodiscard]] Eigen::Matrix3d integrate_gyro(const std::vector<imu::ImuSample>& imu, std::int64_t t0, std::int64_t t1,
                                             const Eigen::Vector3d& bias_radps = Eigen::Vector3d::Zero());

/// The body rotation R_b0_b1 between two tracked frames from vision: the stereo corners of
/// `prev` triangulated in its camera, located in `cur` by PnP (RANSAC, then refined on the
/// inliers). nullopt with fewer than 12 common corners or 10 inliers.
[[nodiscard]] std::optional<Eigen::Matrix3d> visual_rotation(const TrackedFrame& prev, const TrackedFrame& cur,
                                                             const stereo::StereoCalib& calib,
                                                             const Eigen::Isometry3d& t_body_cam);

struct TimeOffsetSettings {
  double search_s = 0.1;      ///< the offset is sought within +- this of the given one
  double window_s = 30.0;     ///< frame pairs older than this are forgotten
  int every_frames = 10;      ///< re-estimated every this many pairs
  int min_pairs = 40;         ///< no estimate before this many pairs
  double outlier_rad = 0.02;  ///< pairs whose vision and gyro disagree by more (at the best shift) are left out
  void validate() const;
};

struct TimeOffsetEstimate {
  double offset_s = 0.0;  ///< correction to the given offset: the frames were taken this much later
  double sigma_s = 0.0;   ///< from the fit's curvature and its residual
  double gyro_bias_residual_radps = 0.0;
  std::size_t pairs = 0;  ///< frame pairs in the fit
};

class TimeOffsetEstimator {
 public:
  /// `imu` (the raw samples, on the IMU clock) must outlive the estimator.
  explicit TimeOffsetEstimator(const std::vector<imu::ImuSample>& imu, const TimeOffsetSettings& settings = {});
  /// A pair of frames (stamps on the IMU clock at the given offset) and the rotation vision saw.
  void add(std::int64_t t0_ns, std::int64_t t1_ns, const Eigen::Matrix3d& r_b0_b1);
  /// The estimate so far (re-fitted when due); nullopt before min_pairs.
  [[nodiscard]] const std::optional<TimeOffsetEstimate>& estimate() const { return current_; }

 private:
  struct Pair {
    std::int64_t t0, t1;
    Eigen::Matrix3d r;
  };
  /// Sum of squared residuals at shift s (bias fitted), with the pairs within the outlier bound.
  double cost(double shift_s, std::size_t* used, Eigen::Vector3d* bias) const;
  void refit();
  const std::vector<imu::ImuSample>& imu_;
  TimeOffsetSettings s_;
  std::deque<Pair> pairs_;
  std::optional<TimeOffsetEstimate> current_;
  int since_fit_ = 0;
};

}  // namespace nav4d::vio
