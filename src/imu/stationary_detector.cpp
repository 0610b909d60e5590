/// @file
/// @brief Windowed SHOE stationary detector.
#include "nav4d/imu/stationary_detector.hpp"

#include <algorithm>
#include <cmath>

#include "nav4d/core/check.hpp"

namespace nav4d::imu {

void StationarySettings::validate() const {
  require_positive("stationary window_s", window_s);
  require_non_negative("stationary sigma_accel", sigma_accel);
  require_non_negative("stationary sigma_gyro", sigma_gyro);
  require_positive("stationary threshold", threshold);
}

StationaryDetector::StationaryDetector(const StationarySettings& settings, double rate_hz, double sigma_accel,
                                       double sigma_gyro, double gravity) {
  settings.validate();
  require_positive("IMU rate", rate_hz);
  require_positive("detector sigma_accel", sigma_accel);
  require_positive("detector sigma_gyro", sigma_gyro);
  size_ = std::max<std::size_t>(3, static_cast<std::size_t>(std::lround(settings.window_s * rate_hz)));
  window_.reserve(size_);
  hold_in_ = settings.hold_in;
  inv_var_a_ = 1.0 / (sigma_accel * sigma_accel);
  inv_var_w_ = 1.0 / (sigma_gyro * sigma_gyro);
  gravity_ = gravity;
  threshold_ = settings.threshold * 6.0;
}

bool StationaryDetector::push(const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro_unbiased) {
  const Entry e{accel, accel.squaredNorm(), gyro_unbiased.squaredNorm()};
  sum_a_ += e.a;
  sum_a2_ += e.a2;
  sum_w2_ += e.w2;
  if (window_.size() < size_) {
    window_.push_back(e);
  } else {
    Entry& old = window_[head_];
    sum_a_ -= old.a;
    sum_a2_ -= old.a2;
    sum_w2_ -= old.w2;
    old = e;
    head_ = head_ + 1 == size_ ? 0 : head_ + 1;
  }
  // Running sums drift by rounding; rebuild them once per window length.
  if (++pushes_since_rebuild_ >= size_) {
    pushes_since_rebuild_ = 0;
    sum_a_.setZero();
    sum_a2_ = 0.0;
    sum_w2_ = 0.0;
    for (const auto& w : window_) {
      sum_a_ += w.a;
      sum_a2_ += w.a2;
      sum_w2_ += w.w2;
    }
  }
  const double n = static_cast<double>(window_.size());
  // sum |a_k - g u|^2 with u = mean(a)/|mean(a)| equals sum|a|^2 - 2 g |sum a| + n g^2.
  const double acc_term = std::max(0.0, sum_a2_ - 2.0 * gravity_ * sum_a_.norm() + n * gravity_ * gravity_);
  statistic_ = (acc_term * inv_var_a_ + sum_w2_ * inv_var_w_) / n;
  if (window_.size() < size_) {
    below_ = 0;
    at_rest_ = false;
    return false;
  }
  below_ = statistic_ < threshold_ ? below_ + 1 : 0;
  at_rest_ = below_ >= hold_in_;
  return at_rest_;
}

namespace {

StartWindow window_of(const std::vector<ImuSample>& v, std::size_t n) {
  StartWindow w;
  w.samples = n;
  if (n == 0) return w;
  for (std::size_t i = 0; i < n; ++i) {
    w.mean_accel += v[i].accel_mps2;
    w.mean_gyro += v[i].gyro_radps;
  }
  w.mean_accel /= static_cast<double>(n);
  w.mean_gyro /= static_cast<double>(n);
  if (n < 2) return w;
  double da = 0.0, dw = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    da += (v[i].accel_mps2 - w.mean_accel).squaredNorm();
    dw += (v[i].gyro_radps - w.mean_gyro).squaredNorm();
  }
  w.accel_std = std::sqrt(da / (3.0 * static_cast<double>(n - 1)));
  w.gyro_std = std::sqrt(dw / (3.0 * static_cast<double>(n - 1)));
  return w;
}

}  // namespace

bool StartWindow::steady(double gravity) const {
  return accel_std < 0.3 && gyro_std < 0.05 && std::abs(mean_accel.norm() - gravity) < 1.5;
}

bool StartWindow::at_rest(double gravity) const { return samples >= 2 && steady(gravity) && mean_gyro.norm() < 0.1; }

StartWindow start_window(const std::vector<ImuSample>& samples) { return window_of(samples, samples.size()); }

StartWindow start_window(const std::vector<ImuSample>& imu, double align_s) {
  std::size_t n = 0;
  while (n < imu.size()) {
    ++n;
    if (static_cast<double>(imu[n - 1].t_ns - imu[0].t_ns) * 1e-9 >= align_s) break;
  }
  return window_of(imu, n);
}

}  // namespace nav4d::imu
