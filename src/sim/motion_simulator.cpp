/// @file
/// @brief Never-stopping motions (see motion_simulator.hpp): every channel is a constant, a
/// linear term and a sum of sinusoids, so position, velocity, acceleration, the Euler angles and
/// their rates are exact, and the IMU readings are the exact kinematics plus the noise model.
#include "nav4d/sim/motion_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/memory.hpp"

namespace nav4d::sim {
namespace {

struct Wave {
  double a, w, phi;
};

/// c + r t + sum a sin(w t + phi), with the first two derivatives.
struct Channel {
  double c = 0.0, r = 0.0;
  std::vector<Wave> waves;
  [[nodiscard]] double f(double t) const {
    double v = c + r * t;
    for (const auto& x : waves) v += x.a * std::sin(x.w * t + x.phi);
    return v;
  }
  [[nodiscard]] double df(double t) const {
    double v = r;
    for (const auto& x : waves) v += x.a * x.w * std::cos(x.w * t + x.phi);
    return v;
  }
  [[nodiscard]] double ddf(double t) const {
    double v = 0.0;
    for (const auto& x : waves) v -= x.a * x.w * x.w * std::sin(x.w * t + x.phi);
    return v;
  }
  void scale_waves(double s) {
    for (auto& x : waves) x.a *= s;
  }
};

}  // namespace

MotionKind parse_motion_kind(const std::string& text) {
  if (const auto k = value_of(kMotionKindNames, text)) return *k;
  throw InvalidArgument("motion '" + text + "' is not known: expected walk, handheld or drone");
}

std::string to_string(MotionKind kind) { return std::string(name_of(kMotionKindNames, kind)); }

void MotionSettings::validate() const {
  require_positive("duration_s", duration_s);
  if (duration_s > 86400.0) throw InvalidArgument("duration_s = " + fmt_num(duration_s) + " must be <= 86400 s");
  require_positive("imu_rate_hz", imu_rate_hz);
  require_positive("camera_rate_hz", camera_rate_hz);
  if (camera_rate_hz > imu_rate_hz) throw InvalidArgument("camera_rate_hz must not exceed imu_rate_hz");
  if (!std::isfinite(camera_time_offset_s) || std::abs(camera_time_offset_s) > 1.0) {
    throw InvalidArgument("camera_time_offset_s must be finite and within +-1 s");
  }
  require_positive("max_speed_mps", max_speed_mps);
  require_positive("max_yaw_rate_radps", max_yaw_rate_radps);
  noise.validate();
  if (!(gyro_bias_sigma >= 0) || !(accel_bias_sigma >= 0)) throw InvalidArgument("bias sigmas must be >= 0");
}

Eigen::Isometry3d motion_body_camera() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  // Columns: the camera's x (right), y (down), z (forward) in the body (x forward, y left, z up).
  t.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  t.translation() = Eigen::Vector3d(0.05, 0.0, 0.02);
  return t;
}

StereoScene motion_scene() {
  StereoScene s;
  s.room_min = Eigen::Vector3d(-6.0, -6.0, 0.0);
  s.room_max = Eigen::Vector3d(6.0, 6.0, 3.0);
  s.boxes.push_back({{4.6, -3.0, 0.0}, {5.6, -1.2, 1.5}, Eigen::Vector3d::Zero(), 31});
  s.boxes.push_back({{-5.6, 1.0, 0.0}, {-4.6, 2.6, 2.0}, Eigen::Vector3d::Zero(), 32});
  s.boxes.push_back({{-1.2, 4.6, 0.0}, {0.8, 5.6, 1.0}, Eigen::Vector3d::Zero(), 33});
  s.boxes.push_back({{-2.4, -5.6, 0.0}, {-0.6, -4.6, 1.8}, Eigen::Vector3d::Zero(), 34});
  s.spheres.push_back({{4.8, 3.5, 1.2}, 0.6, Eigen::Vector3d::Zero(), 41});
  s.spheres.push_back({{-4.8, -3.6, 0.7}, 0.7, Eigen::Vector3d::Zero(), 42});
  return s;
}

StereoRigModel motion_rig() {
  StereoRigModel r;
  r.width = 376;
  r.height = 240;
  r.f = 235.0;
  r.cx = 187.5;
  r.cy = 119.5;
  r.baseline_m = 0.11;
  r.noise_sigma = 1.0;
  r.supersample = 1;
  return r;
}

imu::Recording simulate_motion(const MotionSettings& cfg) {
  cfg.validate();
  std::mt19937_64 rng(cfg.seed * 0x9E3779B97F4A7C15ULL + 17);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto u = [&](double a, double b) { return a + (b - a) * uni(rng); };
  const auto randn3 = [&] { return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)); };
  const bool drone = cfg.kind == MotionKind::kDrone;

  // The path: a slow circle of radius 2-2.5 m round the room's centre, perturbed by two
  // sinusoids per axis; height about 1.4 m (hand) or 1.5 +- 0.5 m (drone).
  const double omega = (uni(rng) < 0.5 ? -1 : 1) * u(0.22, 0.32);
  const double radius = u(2.0, 2.5);
  const double phase = u(-M_PI, M_PI);
  Channel x, y, z, yaw, pitch, roll;
  x.waves.push_back({radius, omega, phase + M_PI / 2});
  y.waves.push_back({radius, omega, phase});
  for (Channel* c : {&x, &y}) {
    c->waves.push_back({u(0.2, 0.45), u(0.5, 1.0), u(-M_PI, M_PI)});
    c->waves.push_back({u(0.05, 0.15), u(1.2, 2.2), u(-M_PI, M_PI)});
    // Never at rest: the perturbations' largest speed stays below 60 % of the circle's in each
    // axis' worst case, so the horizontal speed keeps at least 40 % of it.
    const double circle = radius * std::abs(omega);
    double pert = 0.0;
    for (std::size_t k = 1; k < c->waves.size(); ++k) pert += c->waves[k].a * c->waves[k].w;
    const double limit = 0.6 * circle / std::sqrt(2.0);
    if (pert > limit) {
      for (std::size_t k = 1; k < c->waves.size(); ++k) c->waves[k].a *= limit / pert;
    }
  }
  z.c = drone ? 1.5 : 1.4;
  z.waves.push_back({drone ? u(0.3, 0.5) : u(0.08, 0.15), u(0.3, 0.6), u(-M_PI, M_PI)});
  z.waves.push_back({drone ? u(0.05, 0.1) : u(0.02, 0.05), u(1.0, 2.0), u(-M_PI, M_PI)});
  // Yaw: along the circle (looking ahead or a little outwards), swinging from side to side.
  yaw.c = phase + (omega > 0 ? 1 : -1) * (M_PI / 2 + u(-0.6, 0.2));
  yaw.r = omega;
  yaw.waves.push_back({u(0.2, 0.45), u(0.6, 1.2), u(-M_PI, M_PI)});
  yaw.waves.push_back({u(0.03, 0.08), u(2.0, 3.5), u(-M_PI, M_PI)});
  if (drone) {
    pitch.waves.push_back({u(0.04, 0.08), u(0.5, 1.0), u(-M_PI, M_PI)});
    roll.waves.push_back({u(0.04, 0.08), u(0.5, 1.0), u(-M_PI, M_PI)});
  } else {
    pitch.c = u(-0.1, 0.05);
    pitch.waves.push_back({u(0.04, 0.1), u(0.8, 1.6), u(-M_PI, M_PI)});
    pitch.waves.push_back({u(0.005, 0.015), u(6.0, 10.0), u(-M_PI, M_PI)});  // hand tremor
    roll.waves.push_back({u(0.04, 0.1), u(0.7, 1.5), u(-M_PI, M_PI)});
    roll.waves.push_back({u(0.005, 0.015), u(6.0, 10.0), u(-M_PI, M_PI)});
  }
  // Scale the perturbations (not the circle) until the top speed and yaw rate are within bounds.
  for (int it = 0; it < 20; ++it) {
    double vmax = 0.0, wmax = 0.0;
    for (double t = 0; t <= cfg.duration_s; t += 0.05) {
      vmax = std::max(vmax, std::sqrt(x.df(t) * x.df(t) + y.df(t) * y.df(t) + z.df(t) * z.df(t)));
      wmax = std::max(wmax, std::abs(yaw.df(t)));
    }
    if (vmax <= cfg.max_speed_mps && wmax <= cfg.max_yaw_rate_radps) break;
    const double s = vmax > cfg.max_speed_mps ? 0.9 : 1.0;
    for (Channel* c : {&x, &y}) {
      for (std::size_t k = 1; k < c->waves.size(); ++k) c->waves[k].a *= s;
    }
    z.scale_waves(s);
    if (vmax > cfg.max_speed_mps) {
      x.waves[0].a *= 0.95;
      y.waves[0].a *= 0.95;
    }
    if (wmax > cfg.max_yaw_rate_radps) yaw.scale_waves(0.9);
  }

  const double dt_imu = 1.0 / cfg.imu_rate_hz;
  const auto n_imu = static_cast<std::size_t>(std::floor(cfg.duration_s * cfg.imu_rate_hz)) + 1;
  const std::int64_t t0_ns = 1'000'000'000'000LL;
  const Eigen::Vector3d g_w(0, 0, -9.80665);
  imu::Recording rec;
  rec.format = imu::RecordingFormat::kSimulated;
  rec.truth_frame = WorldFrame::kEnu;
  rec.source = "simulated " + to_string(cfg.kind) + " motion (seed " + std::to_string(cfg.seed) + ", " +
               fmt_num(cfg.duration_s) + " s)";
  rec.noise = cfg.noise;
  reserve_large(rec.imu, n_imu);
  reserve_large(rec.truth, n_imu);
  Eigen::Vector3d bg = cfg.gyro_bias_sigma * randn3();
  Eigen::Vector3d ba = cfg.accel_bias_sigma * randn3();
  const double sg = cfg.noise.gyro_noise_density / std::sqrt(dt_imu);
  const double sa = cfg.noise.accel_noise_density / std::sqrt(dt_imu);
  const double sbg = cfg.noise.gyro_random_walk * std::sqrt(dt_imu);
  const double sba = cfg.noise.accel_random_walk * std::sqrt(dt_imu);
  for (std::size_t i = 0; i < n_imu; ++i) {
    const double t = static_cast<double>(i) * dt_imu;
    const double ps = yaw.f(t), th = pitch.f(t), ph = roll.f(t);
    const double dps = yaw.df(t), dth = pitch.df(t), dph = roll.df(t);
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(ps, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(th, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(ph, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    // Body rates of z-y-x Euler angles.
    const Eigen::Vector3d w_b(dph - dps * std::sin(th), dth * std::cos(ph) + dps * std::cos(th) * std::sin(ph),
                              -dth * std::sin(ph) + dps * std::cos(th) * std::cos(ph));
    const Eigen::Vector3d a_w(x.ddf(t), y.ddf(t), z.ddf(t));
    const std::int64_t t_ns = t0_ns + static_cast<std::int64_t>(std::llround(t * 1e9));
    imu::ImuSample s;
    s.t_ns = t_ns;
    s.gyro_radps = w_b + bg + sg * randn3();
    s.accel_mps2 = r.transpose() * (a_w - g_w) + ba + sa * randn3();
    rec.imu.push_back(s);
    imu::TruthSample gt;
    gt.t_ns = t_ns;
    gt.p_world = Eigen::Vector3d(x.f(t), y.f(t), z.f(t));
    gt.q_world_body = Eigen::Quaterniond(r).normalized();
    gt.v_world = Eigen::Vector3d(x.df(t), y.df(t), z.df(t));
    gt.gyro_bias = bg;
    gt.accel_bias = ba;
    rec.truth.push_back(gt);
    bg += sbg * randn3();
    ba += sba * randn3();
  }
  return rec;
}

stereo::StereoSequence motion_stereo_sequence(const imu::Recording& rec, const MotionSettings& motion) {
  // Frames at the camera rate on the IMU's grid, rendered from the exact pose of the body.
  const StereoRigModel rig = motion_rig();
  const Eigen::Isometry3d t_bc = motion_body_camera();
  const auto every = static_cast<std::size_t>(std::max(1L, std::lround(motion.imu_rate_hz / motion.camera_rate_hz)));
  stereo::StereoSequence seq;
  seq.calib.f = rig.f;
  seq.calib.cx0 = rig.cx;
  seq.calib.cy = rig.cy;
  seq.calib.baseline_m = rig.baseline_m;
  seq.t_body_cam = t_bc;
  seq.name = rec.source;
  std::vector<std::size_t> at;
  for (std::size_t i = every; i < rec.truth.size(); i += every) {
    at.push_back(i);
    seq.stamps_ns.push_back(rec.truth[i].t_ns -
                            static_cast<std::int64_t>(std::llround(motion.camera_time_offset_s * 1e9)));
  }
  const auto scene = std::make_shared<const StereoScene>(motion_scene());
  const std::int64_t t0 = rec.truth.front().t_ns;
  seq.read = [&rec, scene, rig, t_bc, at, t0, seed = motion.seed](std::size_t k) {
    const imu::TruthSample& g = rec.truth[at[k]];
    Eigen::Isometry3d t_wb = Eigen::Isometry3d::Identity();
    t_wb.linear() = g.q_world_body.toRotationMatrix();
    t_wb.translation() = g.p_world;
    const double t = static_cast<double>(g.t_ns - t0) * 1e-9;
    RenderedPair r = render_stereo(*scene, rig, t_wb * t_bc, t, seed * 1'000'003ULL + k);
    return stereo::StereoPair{std::move(r.left), std::move(r.right), std::nullopt};
  };
  return seq;
}

}  // namespace nav4d::sim
