/// @file
/// @brief The road drive simulator.
#include "nav4d/sim/drive_simulator.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/geo/geodesy.hpp"

namespace nav4d::sim {
namespace {

/// r t + sum a sin(w t + phi), with two derivatives.
struct Channel {
  double r = 0.0;
  std::vector<Eigen::Vector3d> waves;  // a, w, phi
  [[nodiscard]] double f(double t) const {
    double v = r * t;
    for (const auto& x : waves) v += x(0) * std::sin(x(1) * t + x(2));
    return v;
  }
  [[nodiscard]] double df(double t) const {
    double v = r;
    for (const auto& x : waves) v += x(0) * x(1) * std::cos(x(1) * t + x(2));
    return v;
  }
  [[nodiscard]] double ddf(double t) const {
    double v = 0.0;
    for (const auto& x : waves) v -= x(0) * x(1) * x(1) * std::sin(x(1) * t + x(2));
    return v;
  }
};

}  // namespace

void DriveSettings::validate() const {
  require_in_range("drive duration_s", duration_s, 1.0, 86400.0);
  require_in_range("drive imu_rate_hz", imu_rate_hz, 10.0, 10000.0);
  noise.validate();
  geo::require_valid(datum, "drive datum");
  require_in_range("drive fix_rate_hz", fix_rate_hz, 0.1, 100.0);
  require_positive("drive fix_sigma_h_m", fix_sigma_h_m);
  require_positive("drive fix_sigma_v_m", fix_sigma_v_m);
  require_in_range("drive fix_latency_s", fix_latency_s, 0.0, 2.0);
  require_finite("drive lever_arm_m", lever_arm_m);
  require_in_range("drive speed_rate_hz", speed_rate_hz, 1.0, 1000.0);
  require_non_negative("drive speed_sigma_mps", speed_sigma_mps);
  require_positive("drive speed_scale", speed_scale);
}

imu::Recording simulate_drive(const DriveSettings& cfg) {
  cfg.validate();
  std::mt19937_64 rng(cfg.seed * 0x9E3779B97F4A7C15ULL + 29);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto u = [&](double a, double b) { return a + (b - a) * uni(rng); };
  const auto randn3 = [&] { return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)); };
  // Along x: a cruise of 14-17 m/s with slow speed swings of +-2-5 m/s and quicker ones of
  // +-2.4-5.4 m/s (city traffic: accelerations up to 2.4 m/s^2); across: curves of 100-300 m
  // amplitude over minutes; height: gentle hills (slope below 3 %).
  Channel x, y, z;
  x.r = u(14.0, 17.0);
  x.waves.emplace_back(u(40.0, 60.0), u(0.05, 0.08), u(-M_PI, M_PI));
  x.waves.emplace_back(u(8.0, 12.0), u(0.3, 0.45), u(-M_PI, M_PI));  // stop-and-go: 0.7-2.4 m/s^2
  y.waves.emplace_back(u(100.0, 300.0), u(0.012, 0.02), u(-M_PI, M_PI));
  y.waves.emplace_back(u(5.0, 15.0), u(0.06, 0.1), u(-M_PI, M_PI));
  z.waves.emplace_back(u(5.0, 10.0), u(0.01, 0.03), u(-M_PI, M_PI));
  const double rot = u(-M_PI, M_PI);  // the road's overall direction
  const Eigen::Matrix2d r2 = Eigen::Rotation2Dd(rot).toRotationMatrix();

  imu::Recording rec;
  rec.format = imu::RecordingFormat::kSimulated;
  rec.truth_frame = WorldFrame::kEnu;
  rec.datum = cfg.datum;
  rec.source = "simulated drive (seed " + std::to_string(cfg.seed) + ", " + fmt_num(cfg.duration_s) + " s)";
  rec.noise = cfg.noise;
  const geo::LocalFrame enu(cfg.datum);
  const double g = geo::normal_gravity(cfg.datum);
  const Eigen::Vector3d g_w(0, 0, -g);
  const Eigen::Vector3d earth = enu.earth_rate_enu();
  const double dt = 1.0 / cfg.imu_rate_hz;
  const auto n = static_cast<std::size_t>(std::floor(cfg.duration_s * cfg.imu_rate_hz)) + 1;
  const std::int64_t t0_ns = 1'000'000'000'000LL;
  Eigen::Vector3d bg = cfg.gyro_bias_sigma * randn3(), ba = cfg.accel_bias_sigma * randn3();
  const double sg = cfg.noise.gyro_noise_density / std::sqrt(dt), sa = cfg.noise.accel_noise_density / std::sqrt(dt);
  const double sbg = cfg.noise.gyro_random_walk * std::sqrt(dt), sba = cfg.noise.accel_random_walk * std::sqrt(dt);
  const auto state = [&](double t, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& a, Eigen::Matrix3d& r,
                         Eigen::Vector3d& w_b) {
    const Eigen::Vector2d ph(x.f(t), y.f(t)), vh(x.df(t), y.df(t)), ah(x.ddf(t), y.ddf(t));
    p << r2 * ph, z.f(t);
    v << r2 * vh, z.df(t);
    a << r2 * ah, z.ddf(t);
    // Body x along the velocity (no side slip), z as close to up as that allows.
    const double yaw = std::atan2(v.y(), v.x());
    const double vh_n = v.head<2>().norm();
    const double pitch = -std::atan2(v.z(), vh_n);
    const double yaw_rate = (vh.x() * ah.y() - vh.y() * ah.x()) / vh.squaredNorm();
    const double dvz = z.ddf(t), dvh = vh.dot(ah) / vh.norm();
    const double pitch_rate = -(vh_n * dvz - v.z() * dvh) / (vh_n * vh_n + v.z() * v.z());
    r = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
            .toRotationMatrix();
    // Body rates of z-y Euler angles (roll zero).
    w_b << -yaw_rate * std::sin(pitch), pitch_rate, yaw_rate * std::cos(pitch);
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    Eigen::Vector3d p, v, a, w_b;
    Eigen::Matrix3d r;
    state(t, p, v, a, r, w_b);
    const std::int64_t t_ns = t0_ns + static_cast<std::int64_t>(std::llround(t * 1e9));
    imu::ImuSample s;
    s.t_ns = t_ns;
    // The gyro also senses Earth's rotation; the accelerometer the Coriolis term of the ENU frame.
    s.gyro_radps = w_b + r.transpose() * earth + bg + sg * randn3();
    s.accel_mps2 = r.transpose() * (a + 2.0 * earth.cross(v) - g_w) + ba + sa * randn3();
    rec.imu.push_back(s);
    imu::TruthSample gt;
    gt.t_ns = t_ns;
    gt.p_world = p;
    gt.q_world_body = Eigen::Quaterniond(r).normalized();
    gt.v_world = v;
    gt.gyro_bias = bg;
    gt.accel_bias = ba;
    rec.truth.push_back(gt);
    bg += sbg * randn3();
    ba += sba * randn3();
  }
  // Fixes of the antenna at their epochs, logged `latency` later.
  for (double t = 0.0; t <= cfg.duration_s - cfg.fix_latency_s; t += 1.0 / cfg.fix_rate_hz) {
    Eigen::Vector3d p, v, a, w_b;
    Eigen::Matrix3d r;
    state(t, p, v, a, r, w_b);
    const Eigen::Vector3d p_ant = p + r * cfg.lever_arm_m;
    const Eigen::Vector3d v_ant = v + r * w_b.cross(cfg.lever_arm_m);
    const Eigen::Vector3d noise(cfg.fix_sigma_h_m * gauss(rng), cfg.fix_sigma_h_m * gauss(rng),
                                cfg.fix_sigma_v_m * gauss(rng));
    imu::GnssFix f;
    f.t_ns = t0_ns + static_cast<std::int64_t>(std::llround((t + cfg.fix_latency_s) * 1e9));
    f.position = enu.geodetic_from_enu(p_ant + noise);
    f.speed_mps = v_ant.head<2>().norm() + 0.05 * gauss(rng);
    f.course_rad = std::atan2(v_ant.x(), v_ant.y()) + 0.005 * gauss(rng);
    if (cfg.fix_sigma_in_log) {
      f.sigma_h_m = cfg.fix_sigma_h_m;
      f.sigma_v_m = cfg.fix_sigma_v_m;
    }
    rec.gnss.push_back(f);
  }
  for (double t = 0.0; t <= cfg.duration_s; t += 1.0 / cfg.speed_rate_hz) {
    Eigen::Vector3d p, v, a, w_b;
    Eigen::Matrix3d r;
    state(t, p, v, a, r, w_b);
    rec.speed.push_back({t0_ns + static_cast<std::int64_t>(std::llround(t * 1e9)),
                         std::max(0.0, v.norm() / cfg.speed_scale + cfg.speed_sigma_mps * gauss(rng))});
  }
  return rec;
}

}  // namespace nav4d::sim
