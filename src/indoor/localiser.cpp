/// @file
/// @brief The particle filter on the magnetic map, waypoint errors and the indoor 4D trajectory.
#include "nav4d/indoor/localiser.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"

namespace nav4d::indoor {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Particle {
  Eigen::Vector2d p;
  double dh;     ///< heading offset beyond the map's calibration, rad
  double scale;  ///< step-length scale
  /// The walk's field offset from the map (a phone's calibration differs from walk to walk), per
  /// component: its estimate and variance, a Kalman filter per particle (Rao-Blackwellised).
  Eigen::Vector3d bias, bias_var;
};

/// Log-likelihood of a step's mean field at a place of the map, marginalised over the particle's
/// field offset, whose estimate it then updates. Student's t with `nu` degrees of freedom: the
/// residuals at the waypoints have heavy tails (docs/indoor.md).
double field_log_likelihood(const MagneticMap& map, Particle& q, const Eigen::Vector3d& z, double sigma2, double nu) {
  const MagneticMap::Query m = map.at(q.p);
  double ll = 0;
  for (int i = 0; i < 3; ++i) {
    const double s = m.var[i] + sigma2 + q.bias_var[i];
    const double r = z[i] - m.mean[i] - q.bias[i];
    const double u = r * r / s;
    ll -= 0.5 * ((nu + 1.0) * std::log1p(u / nu) + std::log(s));
    if (m.has_data) {
      // The offset's update with the t's weight of this residual (an outlier moves it little).
      const double w = (nu + 1.0) / (nu + u);
      const double k = q.bias_var[i] / (q.bias_var[i] + (s - q.bias_var[i]) / w);
      q.bias[i] += k * r;
      q.bias_var[i] *= 1.0 - k;
    }
  }
  return ll;
}

}  // namespace

void LocaliseSettings::validate() const {
  require_in_range("particles", particles, 1, 1e7);
  require_in_range("start_sigma_m", start_sigma_m, 0.0, 1e3);
  require_in_range("start_heading_sigma_deg", start_heading_sigma_deg, 0.0, 180.0);
  require_in_range("heading_walk_deg", heading_walk_deg, 0.0, 90.0);
  require_in_range("length_sigma", length_sigma, 0.0, 1.0);
  require_in_range("step_noise_m", step_noise_m, 0.0, 10.0);
  require_in_range("field_sigma_ut", field_sigma_ut, 1e-3, 1e3);
  require_in_range("off_floor_weight", off_floor_weight, 0.0, 1.0);
  require_in_range("field_offset_sigma_ut", field_offset_sigma_ut, 0.0, 1e3);
  require_in_range("field_weight", field_weight, 0.0, 1.0);
  require_in_range("field_nu", field_nu, 0.5, 1e6);
}

IndoorTrack localise(const PreparedWalk& walk, const MagneticMap& map, const FloorMask* mask, const IndoorStart& start,
                     const LocaliseSettings& s) {
  s.validate();
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const auto n = static_cast<std::size_t>(s.particles);
  std::vector<Particle> ps(n), next(n);
  std::vector<double> w(n, 1.0 / static_cast<double>(n)), ll(n);
  for (auto& q : ps) {
    q.p = start.p + s.start_sigma_m * Eigen::Vector2d(n01(rng), n01(rng));
    q.dh = s.start_heading_sigma_deg * kDeg * n01(rng);
    q.scale = std::max(0.3, 1.0 + s.length_sigma * n01(rng));
    q.bias = Eigen::Vector3d::Zero();
    q.bias_var = Eigen::Vector3d::Constant(s.field_offset_sigma_ut * s.field_offset_sigma_ut);
  }
  const double sigma2 = s.field_sigma_ut * s.field_sigma_ut;
  const double log_off = s.off_floor_weight > 0 ? std::log(s.off_floor_weight) : -1e9;
  IndoorTrack out;
  out.at_steps.reserve(walk.steps.size());
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  // With smoothing: every step's particle positions and the resampling's parents (empty: none).
  std::vector<std::vector<Eigen::Vector2f>> history;
  std::vector<std::vector<std::uint32_t>> parents;
  std::vector<double> w_final = w;
  for (const Step& st : walk.steps) {
    const double len = step_length(st.amplitude_mps2, map.weinberg_k);
    double best = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      Particle& q = ps[i];
      q.dh += s.heading_walk_deg * kDeg * n01(rng);
      const double h = st.yaw_rad + map.heading_offset_rad + q.dh;
      q.p += q.scale * len * Eigen::Vector2d(std::cos(h), std::sin(h)) +
             s.step_noise_m * Eigen::Vector2d(n01(rng), n01(rng));
      ll[i] = s.field_weight * field_log_likelihood(map, q, st.field_ut, sigma2, s.field_nu);
      if (mask != nullptr && !mask->is_walkable(q.p) && !map.has_data(q.p)) ll[i] += log_off;
      best = std::max(best, ll[i]);
    }
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      w[i] *= std::exp(ll[i] - best);
      sum += w[i];
    }
    if (!(sum > 0) || !std::isfinite(sum)) {  // every particle impossible: keep them, reset weights
      std::fill(w.begin(), w.end(), 1.0 / static_cast<double>(n));
      sum = 1.0;
    }
    Eigen::Vector2d est = Eigen::Vector2d::Zero();
    double w2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      w[i] /= sum;
      est += w[i] * ps[i].p;
      w2 += w[i] * w[i];
    }
    out.at_steps.push_back(est);
    if (s.smooth) w_final = w;
    if (s.smooth) {
      auto& h = history.emplace_back(n);
      for (std::size_t i = 0; i < n; ++i) h[i] = ps[i].p.cast<float>();
      parents.emplace_back();
    }
    if (map.has_data(est)) ++out.steps_with_data;
    if (mask != nullptr && !mask->is_walkable(est) && !map.has_data(est)) ++out.off_floor_steps;
    // Systematic resampling when the effective sample size falls below half.
    if (1.0 / w2 < 0.5 * static_cast<double>(n)) {
      ++out.resamples;
      const double step = 1.0 / static_cast<double>(n);
      double u = u01(rng) * step, c = w[0];
      std::size_t j = 0;
      if (s.smooth) parents.back().resize(n);
      for (std::size_t i = 0; i < n; ++i, u += step) {
        while (u > c && j + 1 < n) c += w[++j];
        next[i] = ps[j];
        if (s.smooth) parents.back()[i] = static_cast<std::uint32_t>(j);
      }
      std::swap(ps, next);
      std::fill(w.begin(), w.end(), step);
    }
  }
  if (s.smooth && !history.empty()) {
    // The final particles' ancestral paths, weighted by the final weights (before a last
    // resampling: `w_final`): the fixed-interval smoothed track.
    out.smoothed.assign(history.size(), Eigen::Vector2d::Zero());
    const std::vector<double>& wf = w_final;
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t a = i;
      for (std::size_t k = history.size(); k-- > 0;) {
        out.smoothed[k] += wf[i] * history[k][a].cast<double>();
        if (k > 0 && !parents[k - 1].empty()) a = parents[k - 1][a];
      }
    }
  }
  return out;
}

WaypointErrors waypoint_errors(const PreparedWalk& walk, const std::vector<Eigen::Vector2d>& track,
                               const IndoorStart& start) {
  WaypointErrors e;
  const auto& wp = walk.trace.waypoints;
  for (std::size_t i = 1; i < wp.size(); ++i) {
    const Eigen::Vector2d p = track_at(walk.steps, track, start.p, wp[i].t_ns);
    e.error_m.push_back((p - wp[i].p).norm());
  }
  if (!e.error_m.empty()) {
    double sum = 0;
    for (const double v : e.error_m) {
      sum += v;
      e.max_m = std::max(e.max_m, v);
    }
    e.mean_m = sum / static_cast<double>(e.error_m.size());
  }
  return e;
}

std::vector<imu::Pose4D> indoor_trajectory(const PreparedWalk& walk, const std::vector<Eigen::Vector2d>& track,
                                           const IndoorStart& start, double heading_offset_rad,
                                           const imu::PositionerSettings& settings) {
  imu::Pose4DBuilder builder(settings);
  std::vector<imu::Pose4D> out;
  out.reserve(walk.attitude.size());
  const Eigen::Quaterniond q_floor_world(Eigen::AngleAxisd(heading_offset_rad, Eigen::Vector3d::UnitZ()));
  const auto& steps = walk.steps;
  std::size_t k = 0;  // first step after t
  for (const imu::Pose4D& a : walk.attitude) {
    while (k < steps.size() && steps[k].t_ns <= a.t_ns) ++k;
    imu::NavState x;
    x.t_ns = a.t_ns;
    const Eigen::Vector2d p = track_at(steps, track, start.p, a.t_ns);
    x.p = Eigen::Vector3d(p.x(), p.y(), 0.0);
    if (k > 0 && k < steps.size()) {
      const double dt = static_cast<double>(steps[k].t_ns - steps[k - 1].t_ns) * 1e-9;
      const Eigen::Vector2d v = (track[k] - track[k - 1]) / dt;
      x.v = Eigen::Vector3d(v.x(), v.y(), 0.0);
    }
    x.q = (q_floor_world * a.q_world_body).normalized();
    out.push_back(builder.next(x, a.flags, a.rest_statistic));
  }
  return out;
}

}  // namespace nav4d::indoor
