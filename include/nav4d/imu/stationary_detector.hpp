/// @file
/// @brief Causal stationary (zero-velocity) detector: a windowed accelerometer + gyroscope
/// likelihood test (SHOE, Skog et al. 2010) with a hold-in count.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "nav4d/imu/imu_types.hpp"

namespace nav4d::imu {

struct StationarySettings {
  double window_s = 0.2;     ///< trailing window length, s
  std::size_t hold_in = 10;  ///< consecutive below-threshold samples before "at rest"
  double sigma_accel = 0.0;  ///< per-sample accel noise, m/s^2 (0: from the noise model)
  double sigma_gyro = 0.0;   ///< per-sample gyro noise, rad/s (0: from the noise model)
  /// Threshold on the test statistic in units of its value at rest for pure white noise (6):
  /// rest when T < threshold * 6.
  double threshold = 2.5;
  void validate() const;
};

/// Feeds one sample at a time; reports the statistic and the decision for the newest sample.
class StationaryDetector {
 public:
  StationaryDetector(const StationarySettings& settings, double rate_hz, double sigma_accel, double sigma_gyro,
                     double gravity);
  /// Adds a sample (gyro already bias-corrected); returns true when at rest.
  bool push(const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro_unbiased);
  [[nodiscard]] double statistic() const { return statistic_; }
  [[nodiscard]] bool at_rest() const { return at_rest_; }

 private:
  struct Entry {
    Eigen::Vector3d a;
    double a2;  // |a|^2
    double w2;  // |w|^2
  };
  std::vector<Entry> window_;  // ring buffer of the last size_ samples
  std::size_t head_ = 0;       // index of the oldest entry once the ring is full
  std::size_t size_;
  std::size_t hold_in_;
  double inv_var_a_;
  double inv_var_w_;
  double gravity_;
  double threshold_;
  Eigen::Vector3d sum_a_ = Eigen::Vector3d::Zero();
  double sum_a2_ = 0.0;  // sum of |a|^2
  double sum_w2_ = 0.0;  // sum of |w|^2
  std::size_t below_ = 0;
  std::size_t pushes_since_rebuild_ = 0;
  double statistic_ = 0.0;
  bool at_rest_ = false;
};

/// The statistics of a recording's first samples, the window of the positioner's initial
/// alignment.
struct StartWindow {
  Eigen::Vector3d mean_accel = Eigen::Vector3d::Zero();  ///< m/s^2
  Eigen::Vector3d mean_gyro = Eigen::Vector3d::Zero();   ///< rad/s
  double accel_std = 0.0;                                ///< per-axis sample standard deviation about the mean, m/s^2
  double gyro_std = 0.0;                                 ///< the same for the gyro, rad/s
  std::size_t samples = 0;
  /// A usable stationary alignment: steady accelerometer (std < 0.3 m/s^2) and gyro (< 0.05
  /// rad/s), the specific force within 1.5 m/s^2 of gravity.
  [[nodiscard]] bool steady(double gravity) const;
  /// steady() and no steady turn: a rig turning smoothly at a constant rate has a steady gyro
  /// too, so the mean rate must also be below 0.1 rad/s (above MEMS turn-on biases; EuRoC's
  /// ADIS16448 shows 0.08 rad/s). What a moving-start estimator asks before it trusts a static
  /// start.
  [[nodiscard]] bool at_rest(double gravity) const;
};

/// The statistics of `samples` (all of them).
[[nodiscard]] StartWindow start_window(const std::vector<ImuSample>& samples);
/// The statistics of the alignment window of `imu`: from the first sample up to and including the
/// first one at least align_s after it (all samples if none is), as the positioner aligns.
[[nodiscard]] StartWindow start_window(const std::vector<ImuSample>& imu, double align_s);

}  // namespace nav4d::imu
