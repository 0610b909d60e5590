/// @file
/// @brief The tracker that executes a lattice schedule within the robot's speed and acceleration.
#include "tracker.hpp"

#include <algorithm>
#include <cmath>

namespace nav4d::planning::detail {

/// Executes the lattice schedule with bounded speed and acceleration: a tracker with velocity
/// feed-forward; ends at rest at the goal.
std::vector<TrajectorySample> track(const std::vector<Eigen::Vector3d>& ref, const Robot& robot,
                                    const Eigen::Vector2d& v0, double sample_dt, double& arrival) {
  const double h = 0.005;
  const double kp = 2.5;
  // Arc length of the reference at each point, and for each point the arc length of the next
  // stop (a wait or the end), so that the robot brakes in time instead of overshooting.
  std::vector<double> s_at(ref.size(), 0.0), s_stop(ref.size(), 0.0);
  for (std::size_t i = 1; i < ref.size(); ++i) s_at[i] = s_at[i - 1] + (ref[i].tail<2>() - ref[i - 1].tail<2>()).norm();
  s_stop.back() = s_at.back();
  for (std::size_t i = ref.size() - 1; i-- > 0;) {
    const bool still = (ref[i + 1].tail<2>() - ref[i].tail<2>()).norm() < 1e-12;  // a wait starts at i
    s_stop[i] = still ? s_at[i] : s_stop[i + 1];
  }
  auto ref_at = [&](double t, Eigen::Vector2d& p, Eigen::Vector2d& v, double& s_ref, double& s_next_stop) {
    if (t >= ref.back()(0)) {
      p = ref.back().tail<2>();
      v.setZero();
      s_ref = s_next_stop = s_at.back();
      return;
    }
    const auto it =
        std::upper_bound(ref.begin(), ref.end(), t, [](double a, const Eigen::Vector3d& b) { return a < b(0); });
    const auto ib = static_cast<std::size_t>(it - ref.begin());
    const Eigen::Vector3d& b = ref[ib];
    const Eigen::Vector3d& a = ref[ib - 1];
    const double span = b(0) - a(0);
    v = span > 0 ? ((b.tail<2>() - a.tail<2>()) / span).eval() : Eigen::Vector2d::Zero();
    p = a.tail<2>() + v * (t - a(0));
    s_ref = s_at[ib - 1] + (p - a.tail<2>()).norm();
    s_next_stop = s_stop[ib - 1] > s_at[ib - 1] + 1e-12 ? s_stop[ib - 1] : s_stop[ib];
  };
  std::vector<TrajectorySample> out;
  Eigen::Vector2d p = ref.front().tail<2>(), v = v0;
  double t = ref.front()(0);
  const double t_limit = ref.back()(0) + 60.0;
  double next_sample = t;
  arrival = -1;
  const double brake = 0.9 * robot.max_accel;
  out.push_back({t, p, v});
  next_sample += sample_dt;
  while (t < t_limit) {
    Eigen::Vector2d pr, vr;
    double s_ref = 0, s_next = 0;
    ref_at(t, pr, vr, s_ref, s_next);
    Eigen::Vector2d vd = vr + kp * (pr - p);
    // Never faster than what stops the robot at the reference's next stop.
    const double to_stop = std::max(0.0, s_next - s_ref) + (pr - p).norm();
    const double v_cap = std::min(robot.max_speed, std::sqrt(2.0 * brake * to_stop));
    if (vd.norm() > v_cap) vd *= v_cap / vd.norm();
    Eigen::Vector2d a = (vd - v) / h;
    if (a.norm() > robot.max_accel) a *= robot.max_accel / a.norm();
    v += a * h;
    p += v * h;
    t += h;
    if (t + 1e-12 >= next_sample) {
      out.push_back({t, p, v});
      next_sample += sample_dt;
    }
    if (t >= ref.back()(0) && (p - ref.back().tail<2>()).norm() < 0.01 && v.norm() < 0.01) {
      arrival = t;
      break;
    }
  }
  // Settle the last centimetre: one sample later, at rest on the goal.
  out.push_back({out.back().t + sample_dt, ref.back().tail<2>(), Eigen::Vector2d::Zero()});
  return out;
}

}  // namespace nav4d::planning::detail
