/// @file
/// @brief Synthetic indoor phone walks in the Indoor Location Competition trace format, on a floor
/// with a known magnetic field: fixtures for the reader, PDR, map and localisation tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace nav4d::test {

/// The floor's field (ENU, uT) at p: varying magnitude and a horizontal direction that turns from
/// place to place (as steel does), so a magnetometer heading is wrong where the map is right.
inline Eigen::Vector3d synthetic_field(const Eigen::Vector2d& p, double disturbance = 6.0) {
  return {disturbance * std::sin(p.y() / 5.0), 20.0 + 8.0 * std::sin(p.x() / 4.0),
          -35.0 + 8.0 * std::cos(p.y() / 3.0) + 4.0 * std::sin((p.x() + p.y()) / 6.0)};
}

inline void write_synthetic_floor(const std::filesystem::path& dir, double width = 60, double height = 40) {
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "floor_info.json") << "{\"map_info\": {\"height\": " << height << ", \"width\": " << width
                                         << "}}\n";
}

struct SyntheticWalkOptions {
  std::uint64_t seed = 1;
  double speed = 1.2;        ///< m/s
  double step_hz = 1.8;      ///< steps per second
  double bounce = 2.5;       ///< vertical acceleration amplitude of a step, m/s^2
  double disturbance = 6.0;  ///< the field's east component amplitude, uT
  std::string floor_id = "synthetic-floor";
  bool extra_records = true;  ///< Wi-Fi, beacons and undocumented types (the reader skips them)
};

/// Writes a walk along `corners` (floor metres) at constant speed, turning smoothly at each corner,
/// with a waypoint at every corner; returns the walk's duration, s.
inline double write_synthetic_walk(const std::filesystem::path& file, const std::vector<Eigen::Vector2d>& corners,
                                   const SyntheticWalkOptions& o = {}) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file);
  const std::int64_t t0_ms = 1574589172000 + static_cast<std::int64_t>(o.seed) * 1000;
  out << "#\tstartTime:" << t0_ms << "\n";
  out << "#\tSiteID:synthetic\tSiteName:test\tFloorId:" << o.floor_id << "\tFloorName:F1\n";
  out << "#\ttype:1\tname:synthetic accelerometer\n";
  // Segment headings and the times of the corners.
  std::vector<double> heading, t_corner{0.0};
  for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
    const Eigen::Vector2d d = corners[i + 1] - corners[i];
    heading.push_back(std::atan2(d.y(), d.x()));
    t_corner.push_back(t_corner.back() + d.norm() / o.speed);
  }
  const double duration = t_corner.back();
  const double dt = 0.02, turn_s = 0.6;
  // Heading at t: the segment's, blended linearly over turn_s around each corner.
  const auto heading_at = [&](double t) {
    std::size_t k = 0;
    while (k + 1 < heading.size() && t >= t_corner[k + 1]) ++k;
    double h = heading[k];
    for (std::size_t c = 1; c < heading.size(); ++c) {
      const double u = (t - (t_corner[c] - turn_s / 2)) / turn_s;
      if (u > 0 && u < 1 && (c == k || c == k + 1)) {
        const double d = std::remainder(heading[c] - heading[c - 1], 2 * std::numbers::pi);
        h = heading[c - 1] + u * d;
      }
    }
    return h;
  };
  Eigen::Vector2d p = corners.front();
  std::size_t next_wp = 0;
  double prev_h = heading_at(0.0);
  for (int i = 0;; ++i) {
    const double t = i * dt;
    if (t > duration) break;
    const std::int64_t ms = t0_ms + 20 * i;
    if (next_wp < corners.size() && t + 1e-9 >= t_corner[next_wp]) {
      out << ms << "\tTYPE_WAYPOINT\t" << p.x() << "\t" << p.y() << "\n";  // where the walker is
      ++next_wp;
    }
    const double h = heading_at(t);
    const double rate = i == 0 ? 0.0 : std::remainder(h - prev_h, 2 * std::numbers::pi) / dt;
    prev_h = h;
    // The phone flat, its +y axis along the walk: world <- phone = Rz(h - 90 deg).
    const Eigen::Matrix3d r = Eigen::AngleAxisd(h - std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d f_world(0.0, 0.0, 9.80665 + o.bounce * std::sin(2 * std::numbers::pi * o.step_hz * t));
    const Eigen::Vector3d acc = r.transpose() * f_world + 0.05 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    const Eigen::Vector3d gyr = Eigen::Vector3d(0, 0, rate) + 0.002 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    const Eigen::Vector3d mag =
        r.transpose() * synthetic_field(p, o.disturbance) + 0.4 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    const Eigen::Quaterniond q(r);
    out << ms << "\tTYPE_ACCELEROMETER\t" << acc.x() << "\t" << acc.y() << "\t" << acc.z() << "\t3\n";
    out << ms << "\tTYPE_MAGNETIC_FIELD\t" << mag.x() << "\t" << mag.y() << "\t" << mag.z() << "\t3\n";
    out << ms << "\tTYPE_GYROSCOPE\t" << gyr.x() << "\t" << gyr.y() << "\t" << gyr.z() << "\t3\n";
    const double sign = q.w() < 0 ? -1.0 : 1.0;
    out << ms << "\tTYPE_ROTATION_VECTOR\t" << sign * q.x() << "\t" << sign * q.y() << "\t" << sign * q.z() << "\t3\n";
    if (o.extra_records && i % 50 == 0) {
      out << ms << "\tTYPE_WIFI\tnet\t00:11:22:33:44:55\t-60\t2412\t" << ms << "\n";
      out << ms << "\tTYPE_BLUE\t1\t2\t3\n";
    }
    p += o.speed * dt * Eigen::Vector2d(std::cos(h), std::sin(h));
  }
  if (next_wp < corners.size()) {  // the last corner, at the last sample
    out << t0_ms + 20 * static_cast<std::int64_t>(duration / dt) << "\tTYPE_WAYPOINT\t" << p.x() << "\t" << p.y()
        << "\n";
  }
  out << "#\tendTime:" << t0_ms + static_cast<std::int64_t>(duration * 1000) << "\n";
  return duration;
}

}  // namespace nav4d::test
