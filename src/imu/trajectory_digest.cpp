/// @file
/// @brief Figures and decimated copies of long trajectories.
#include "nav4d/imu/trajectory_digest.hpp"

#include <algorithm>

#include "nav4d/core/error.hpp"
#include "nav4d/imu/positioner4d.hpp"

namespace nav4d::imu {

void FiguresAccumulator::add(const Pose4D& p) {
  if (n_ == 0) {
    t0_ns_ = p.t_ns;
    f_.gamma_min = f_.gamma_max = p.gamma;
  } else {
    f_.distance_m += (p.p - prev_p_).norm();
    f_.duration_s = static_cast<double>(p.t_ns - t0_ns_) * 1e-9;
  }
  if (p.speed > f_.top_speed_mps) {
    f_.top_speed_mps = p.speed;
    f_.top_speed_t_s = static_cast<double>(p.t_ns - t0_ns_) * 1e-9;
  }
  f_.gamma_min = std::min(f_.gamma_min, p.gamma);
  f_.gamma_max = std::max(f_.gamma_max, p.gamma);
  prev_p_ = p.p;
  ++n_;
}

TrajectoryDecimator::TrajectoryDecimator(std::size_t capacity) : capacity_(capacity) {
  if (capacity_ < 16) throw InvalidArgument("a decimated trajectory needs room for at least 16 poses");
}

void TrajectoryDecimator::keep_extreme(std::size_t slot, bool better) {
  if (better) extremes_[slot] = {n_, *current_};
}

void TrajectoryDecimator::add(const Pose4D& p) {
  current_ = &p;
  if (!have_extremes_) {
    for (auto& e : extremes_) e = {n_, p};
    have_extremes_ = true;
  }
  keep_extreme(0, p.speed > extremes_[0].pose.speed);
  keep_extreme(1, p.gamma < extremes_[1].pose.gamma);
  keep_extreme(2, p.gamma > extremes_[2].pose.gamma);
  for (int k = 0; k < 3; ++k) {
    keep_extreme(static_cast<std::size_t>(3 + 2 * k), p.p(k) < extremes_[3 + 2 * k].pose.p(k));
    keep_extreme(static_cast<std::size_t>(4 + 2 * k), p.p(k) > extremes_[4 + 2 * k].pose.p(k));
  }
  // The last pose is kept by poses() from the newest one seen.
  extremes_[kExtremes - 1] = {n_, p};
  constexpr std::uint32_t kEventFlags = kFlagSuperluminal;
  if ((p.flags & kEventFlags) != 0 && events_.size() < 64) events_.push_back({n_, p});
  if (n_ % stride_ == 0) {
    if (kept_.empty()) kept_.reserve(capacity_ + 1);
    kept_.push_back({n_, p});
    if (kept_.size() > capacity_) {
      stride_ *= 2;
      std::erase_if(kept_, [&](const Kept& k) { return k.index % stride_ != 0; });
    }
  }
  ++n_;
  current_ = nullptr;
}

void TrajectoryDecimator::release() {
  std::vector<Kept>().swap(kept_);
  std::vector<Kept>().swap(events_);
}

std::vector<Pose4D> TrajectoryDecimator::poses() const {
  std::vector<Kept> all = kept_;
  all.insert(all.end(), events_.begin(), events_.end());
  if (have_extremes_) all.insert(all.end(), std::begin(extremes_), std::end(extremes_));
  std::sort(all.begin(), all.end(), [](const Kept& a, const Kept& b) { return a.index < b.index; });
  std::vector<Pose4D> out;
  out.reserve(all.size());
  std::size_t last = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (i > 0 && all[i].index == last) continue;
    out.push_back(all[i].pose);
    last = all[i].index;
  }
  return out;
}

}  // namespace nav4d::imu
