/// @file
/// @brief The fix latency estimates and the CAN speed's scale (docs/gnss.md, "Time").
#include "latency.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "nav4d/core/statistics.hpp"

namespace nav4d::gnss::detail {

using Eigen::Matrix3d;
using Eigen::Vector3d;

/// CAN speed * scale = GNSS ground speed: the median ratio where both exceed 3 m/s, each fix
/// against the speed `lag_s` before its arrival.
double speed_scale(const imu::Recording& rec, double lag_s) {
  const auto lag_ns = static_cast<std::int64_t>(std::llround(lag_s * 1e9));
  std::vector<double> ratios;
  std::size_t j = 0;
  for (const auto& f : rec.gnss) {
    if (!(f.speed_mps > 3.0)) continue;
    const std::int64_t t = f.t_ns - lag_ns;
    while (j + 1 < rec.speed.size() && rec.speed[j + 1].t_ns <= t) ++j;
    if (j + 1 >= rec.speed.size()) break;
    const auto& a = rec.speed[j];
    const auto& b = rec.speed[j + 1];
    if (a.t_ns > t) continue;
    const double w = seconds(t - a.t_ns) / std::max(1e-9, seconds(b.t_ns - a.t_ns));
    const double can = a.speed_mps + w * (b.speed_mps - a.speed_mps);
    if (can > 3.0) ratios.push_back(f.speed_mps / can);
  }
  if (ratios.size() < 10) return 1.0;
  return *median(ratios);
}

/// The least-squares minimum of cost over [0, max_s] on a 2.5 ms grid, refined by a parabola;
/// nullopt if no candidate has a finite cost.
std::optional<std::pair<double, double>> grid_minimum(const std::function<double(double)>& cost, double max_s) {
  constexpr double kStep = 0.0025;
  double best = 0.0, best_c = std::numeric_limits<double>::infinity();
  std::vector<double> costs;
  for (double d = 0.0; d <= max_s + 1e-9; d += kStep) {
    costs.push_back(cost(d));
    if (costs.back() < best_c) best_c = costs.back(), best = d;
  }
  if (!std::isfinite(best_c)) return std::nullopt;
  const auto k = static_cast<std::size_t>(std::lround(best / kStep));
  if (k > 0 && k + 1 < costs.size() && std::isfinite(costs[k - 1]) && std::isfinite(costs[k + 1])) {
    const double den = costs[k - 1] - 2.0 * costs[k] + costs[k + 1];
    if (den > 0) best += 0.5 * kStep * (costs[k - 1] - costs[k + 1]) / den;
  }
  return std::make_pair(best, std::sqrt(best_c));
}

/// The fix latency from the vehicle speed (not delayed): the d in [0, max_s] for which the
/// fixes' ground speeds best match the speed d earlier (a scale fitted per d). nullopt with fewer
/// than 20 fixes above min_speed inside the speed log. Returns the delay and the rms residual.
std::optional<std::pair<double, double>> latency_from_speed(const std::vector<imu::SpeedSample>& speed,
                                                            const std::vector<imu::GnssFix>& fixes, double min_speed,
                                                            double max_s, double* scale_out) {
  if (speed.size() < 2) return std::nullopt;
  const auto speed_at = [&](std::int64_t t) -> std::optional<double> {
    if (t < speed[0].t_ns || t > speed[speed.size() - 1].t_ns) return std::nullopt;
    const auto it = std::upper_bound(speed.begin(), speed.end(), t,
                                     [](std::int64_t x, const imu::SpeedSample& s) { return x < s.t_ns; });
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(it - speed.begin()), speed.size() - 1);
    const std::size_t j = k == 0 ? 0 : k - 1;
    const double w =
        speed[k].t_ns > speed[j].t_ns ? seconds(t - speed[j].t_ns) / seconds(speed[k].t_ns - speed[j].t_ns) : 0.0;
    return speed[j].speed_mps + w * (speed[k].speed_mps - speed[j].speed_mps);
  };
  std::size_t usable = 0;
  for (const auto& f : fixes) usable += f.speed_mps >= min_speed;
  if (usable < 20) return std::nullopt;
  double scale = 1.0;
  const auto fit = [&](double d) {
    double sgc = 0.0, scc = 0.0, sgg = 0.0;
    std::size_t n = 0;
    for (const auto& f : fixes) {
      if (!(f.speed_mps >= min_speed)) continue;
      const auto c = speed_at(f.t_ns - static_cast<std::int64_t>(std::llround(d * 1e9)));
      if (!c) continue;
      sgc += f.speed_mps * *c, scc += *c * *c, sgg += f.speed_mps * f.speed_mps;
      ++n;
    }
    if (n < 20 || scc <= 0) return std::numeric_limits<double>::infinity();
    scale = sgc / scc;
    return std::max(0.0, (sgg - sgc * sgc / scc) / static_cast<double>(n));
  };
  const auto best = grid_minimum(fit, max_s);
  if (best && scale_out) {
    (void)fit(best->first);  // the scale at the chosen delay
    *scale_out = scale;
  }
  return best;
}

/// The fix latency from the acceleration: each fix's velocity difference to its neighbours (the
/// mean acceleration over their span, at arrival times) against the IMU's world-frame
/// acceleration (attitude of a first pass) averaged over the same span moved `d` earlier; the d
/// in [0, max_s] with the least squared difference (a constant offset removed). nullopt with
/// fewer than 20 usable fixes. Returns the delay and the rms residual.
std::optional<std::pair<double, double>> latency_from_acceleration(const imu::Recording& run_rec,
                                                                   const imu::Trajectory4D& pass, WorldFrame frame,
                                                                   const std::vector<imu::GnssFix>& fixes,
                                                                   double gravity, double min_speed, double max_s) {
  const auto& poses = pass.poses;
  const std::size_t n = std::min(poses.size(), run_rec.imu.size());
  if (n < 100) return std::nullopt;
  // Prefix sums of the IMU's horizontal acceleration over time.
  const Matrix3d r_enu_frame = rotation_from_enu(frame).transpose();
  const Vector3d g(0.0, 0.0, -gravity);
  std::vector<double> tt(n);
  std::vector<Eigen::Vector2d> prefix(n, Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    tt[i] = seconds(run_rec.imu[i].t_ns);
    if (i == 0) continue;
    const Vector3d a0 = r_enu_frame * (poses[i - 1].q_world_body * run_rec.imu[i - 1].accel_mps2) + g;
    const Vector3d a1 = r_enu_frame * (poses[i].q_world_body * run_rec.imu[i].accel_mps2) + g;
    prefix[i] = prefix[i - 1] + 0.5 * (a0 + a1).head<2>() * (tt[i] - tt[i - 1]);
  }
  const auto integral_at = [&](double t) -> std::optional<Eigen::Vector2d> {
    if (t < tt[0] || t > tt[n - 1]) return std::nullopt;
    const auto it = std::upper_bound(tt.begin(), tt.end(), t);
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(it - tt.begin()), n - 1);
    const std::size_t j = k == 0 ? 0 : k - 1;
    const double w = tt[k] > tt[j] ? (t - tt[j]) / (tt[k] - tt[j]) : 0.0;
    return Eigen::Vector2d(prefix[j] + w * (prefix[k] - prefix[j]));
  };
  // The fixes' mean accelerations between neighbours.
  struct Obs {
    double t0, t1;
    Eigen::Vector2d a;
  };
  std::vector<Obs> obs;
  const auto vel = [&](const imu::GnssFix& f) {
    return Eigen::Vector2d(f.speed_mps * std::sin(f.course_rad), f.speed_mps * std::cos(f.course_rad));
  };
  const auto usable = [&](const imu::GnssFix& f) {
    return std::isfinite(f.speed_mps) && std::isfinite(f.course_rad) && f.speed_mps >= min_speed;
  };
  for (std::size_t i = 1; i + 1 < fixes.size(); ++i) {
    const auto& a = fixes[i - 1];
    const auto& b = fixes[i + 1];
    const double t0 = seconds(a.t_ns), t1 = seconds(b.t_ns);
    if (!usable(a) || !usable(b) || t1 - t0 > 0.5 || t1 <= t0) continue;
    obs.push_back({t0, t1, (vel(b) - vel(a)) / (t1 - t0)});
  }
  if (obs.size() < 20) return std::nullopt;
  const auto cost = [&](double d) {
    std::vector<Eigen::Vector2d> diff;
    for (const auto& o : obs) {
      const auto i0 = integral_at(o.t0 - d), i1 = integral_at(o.t1 - d);
      if (!i0 || !i1) continue;
      diff.push_back(o.a - (*i1 - *i0) / (o.t1 - o.t0));
    }
    if (diff.size() < 20) return std::numeric_limits<double>::infinity();
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& x : diff) mean += x;
    mean /= static_cast<double>(diff.size());
    double c = 0.0;
    for (const auto& x : diff) c += (x - mean).squaredNorm();
    return c / static_cast<double>(diff.size());
  };
  return grid_minimum(cost, max_s);
}

}  // namespace nav4d::gnss::detail
