/// @file
/// @brief Pedestrian dead reckoning: steps, their lengths and headings, the field components.
#include "nav4d/indoor/pdr.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"

namespace nav4d::indoor {
namespace {

constexpr double kG = 9.80665;

double ns_to_s(std::int64_t dt_ns) { return static_cast<double>(dt_ns) * 1e-9; }

/// Zero-phase first-order low-pass (forward, then backward) of a series sampled at `rate_hz`.
std::vector<double> lowpass(std::vector<double> x, double cutoff_hz, double rate_hz) {
  if (x.empty()) return x;
  const double a = 1.0 - std::exp(-2.0 * std::numbers::pi * cutoff_hz / rate_hz);
  for (std::size_t i = 1; i < x.size(); ++i) x[i] = x[i - 1] + a * (x[i] - x[i - 1]);
  for (std::size_t i = x.size() - 1; i-- > 0;) x[i] = x[i + 1] + a * (x[i] - x[i + 1]);
  return x;
}

}  // namespace

void StepSettings::validate() const {
  require_in_range("lowpass_hz", lowpass_hz, 0.1, 20.0);
  require_in_range("min_peak_mps2", min_peak_mps2, 0.0, 50.0);
  require_in_range("min_interval_s", min_interval_s, 0.05, 5.0);
  require_in_range("max_interval_s", max_interval_s, min_interval_s, 60.0);
}

double step_length(double amplitude_mps2, double k) { return k * std::pow(std::max(amplitude_mps2, 0.0), 0.25); }

PreparedWalk prepare_walk(io::IndoorTrace trace, const imu::PositionerSettings& settings, const StepSettings& ss) {
  ss.validate();
  PreparedWalk w;
  w.trace = std::move(trace);
  const imu::Recording& rec = w.trace.rec;
  if (rec.imu.size() < 50) {
    throw InvalidArgument("indoor trace '" + rec.source + "' holds " + std::to_string(rec.imu.size()) +
                          " IMU samples: at least 50 (1 s) are needed for the attitude and steps");
  }
  imu::PositionerSettings s = settings;
  s.mode = imu::EstimatorMode::kAhrs;
  s.frame = WorldFrame::kEnu;  // yaw below is from east towards north
  s.zupt = false;
  imu::Trajectory4D ahrs = imu::run_positioning(rec, s);
  w.attitude = std::move(ahrs.poses);
  w.attitude_stats = ahrs.stats;

  // Steps: peaks of the low-passed specific-force norm.
  const double rate = rec.imu_rate_hz();
  std::vector<double> f(rec.imu.size());
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = rec.imu[i].accel_mps2.norm();
  const std::vector<double> lp = lowpass(std::move(f), ss.lowpass_hz, rate);
  const auto yaw_at = [&](std::size_t i) {
    const Eigen::Vector3d y = w.attitude[i].q_world_body * Eigen::Vector3d::UnitY();
    return std::atan2(y.y(), y.x());
  };
  const auto half = static_cast<std::size_t>(std::max(1.0, std::round(0.5 * ss.min_interval_s * rate)));
  std::size_t prev = 0;
  bool have_prev = false;
  std::size_t mag_i = 0;
  for (std::size_t i = half; i + half < lp.size(); ++i) {
    if (lp[i] - kG < ss.min_peak_mps2) continue;
    bool is_max = true;
    for (std::size_t j = i - half; j <= i + half && is_max; ++j)
      is_max = j == i || lp[j] < lp[i] || (lp[j] == lp[i] && j > i);
    if (!is_max) continue;
    const std::int64_t t = rec.imu[i].t_ns;
    if (have_prev && ns_to_s(t - rec.imu[prev].t_ns) < ss.min_interval_s) continue;
    // The step's window: since the previous step, or one typical step at the start of a bout.
    std::size_t from = prev;
    if (!have_prev || ns_to_s(t - rec.imu[prev].t_ns) > ss.max_interval_s) {
      const auto back = static_cast<std::size_t>(0.6 * rate);
      from = i > back ? i - back : 0;
    }
    double lo = lp[i], hi = lp[i], sx = 0, sy = 0;
    for (std::size_t j = from; j <= i; ++j) {
      lo = std::min(lo, lp[j]);
      hi = std::max(hi, lp[j]);
      const double yw = yaw_at(j);
      sx += std::cos(yw);
      sy += std::sin(yw);
    }
    Step st;
    st.t_ns = t;
    st.amplitude_mps2 = hi - lo;
    st.yaw_rad = std::atan2(sy, sx);
    w.steps.push_back(st);
    prev = i;
    have_prev = true;
  }
  // The field in gravity-aligned components, at every magnetometer sample.
  std::size_t k = 0;
  for (const auto& m : rec.mag) {
    while (k + 1 < w.attitude.size() && w.attitude[k + 1].t_ns <= m.t_ns) ++k;
    const Eigen::Vector3d b = w.attitude[k].q_world_body * m.field_ut;
    w.field_t_ns.push_back(m.t_ns);
    w.field_ut.emplace_back(b.norm(), std::hypot(b.x(), b.y()), b.z());
  }
  // Each step's field: the mean over its window (since the previous step, at most max_interval).
  for (std::size_t s_i = 0; s_i < w.steps.size(); ++s_i) {
    const std::int64_t t1 = w.steps[s_i].t_ns;
    std::int64_t t0 = s_i > 0 ? w.steps[s_i - 1].t_ns : t1 - static_cast<std::int64_t>(0.6e9);
    t0 = std::max(t0, t1 - static_cast<std::int64_t>(ss.max_interval_s * 1e9));
    while (mag_i < w.field_t_ns.size() && w.field_t_ns[mag_i] < t0) ++mag_i;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t j = mag_i; j < w.field_t_ns.size() && w.field_t_ns[j] <= t1; ++j, ++n) sum += w.field_ut[j];
    if (n == 0) {  // no magnetometer sample in the window: the nearest one
      const auto it = std::lower_bound(w.field_t_ns.begin(), w.field_t_ns.end(), t1);
      const auto j = static_cast<std::size_t>(
          std::min<std::ptrdiff_t>(it - w.field_t_ns.begin(), static_cast<std::ptrdiff_t>(w.field_t_ns.size()) - 1));
      sum = w.field_ut[j];
      n = 1;
    }
    w.steps[s_i].field_ut = sum / n;
  }
  return w;
}

std::optional<WaypointPosition> waypoint_position(const std::vector<io::Waypoint>& w, std::int64_t t_ns) {
  if (w.empty() || t_ns < w.front().t_ns || t_ns > w.back().t_ns) return std::nullopt;
  const auto it =
      std::upper_bound(w.begin(), w.end(), t_ns, [](std::int64_t t, const io::Waypoint& p) { return t < p.t_ns; });
  if (it == w.end()) return WaypointPosition{w.back().p, 0.0, 0.0};
  const io::Waypoint& b = *it;
  const io::Waypoint& a = *(it - 1);
  const double span = ns_to_s(b.t_ns - a.t_ns);
  const double u = span > 0 ? ns_to_s(t_ns - a.t_ns) / span : 0.0;
  return WaypointPosition{a.p + u * (b.p - a.p), std::min(u, 1.0 - u) * span, span};
}

std::vector<Eigen::Vector2d> dead_reckon(const PreparedWalk& walk, Eigen::Vector2d start, double heading_offset_rad,
                                         double weinberg_k) {
  std::vector<Eigen::Vector2d> track;
  track.reserve(walk.steps.size());
  Eigen::Vector2d p = start;
  for (const Step& s : walk.steps) {
    const double h = s.yaw_rad + heading_offset_rad;
    p += step_length(s.amplitude_mps2, weinberg_k) * Eigen::Vector2d(std::cos(h), std::sin(h));
    track.push_back(p);
  }
  return track;
}

Eigen::Vector2d track_at(const std::vector<Step>& steps, const std::vector<Eigen::Vector2d>& track,
                         Eigen::Vector2d start, std::int64_t t_ns) {
  if (steps.empty() || t_ns <= steps.front().t_ns) {
    if (steps.empty()) return start;
    // Before the first step: from the start towards it over one step time.
    return start;
  }
  const auto it =
      std::upper_bound(steps.begin(), steps.end(), t_ns, [](std::int64_t t, const Step& s) { return t < s.t_ns; });
  if (it == steps.end()) return track.back();
  const auto i = static_cast<std::size_t>(it - steps.begin());
  const double u = ns_to_s(t_ns - steps[i - 1].t_ns) / ns_to_s(steps[i].t_ns - steps[i - 1].t_ns);
  return track[i - 1] + u * (track[i] - track[i - 1]);
}

}  // namespace nav4d::indoor
