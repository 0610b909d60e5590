/// @file
/// @brief The comma2k19 segment reader (docs/gnss.md).
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/geo/geodesy.hpp"
#include "nav4d/io/gnss_io.hpp"
#include "nav4d/io/recording_io.hpp"
#include "npy.hpp"
#include "recording_validate.hpp"

namespace nav4d::io {
namespace fs = std::filesystem;
namespace {

bool is_segment(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p / "processed_log" / "IMU", ec);
}

/// An array with the given number of columns (0: any), every value finite.
detail::NpyArray array(const fs::path& file, std::size_t cols, std::size_t rows = 0) {
  if (!fs::exists(file)) throw IoError("comma2k19 segment: '" + file.string() + "' is missing");
  detail::NpyArray a = detail::read_npy(file);
  if (cols != 0 && a.cols != cols) {
    throw ParseError(file.string(), 0, "shape",
                     std::to_string(a.cols) + " columns where " + std::to_string(cols) + " are expected");
  }
  if (rows != 0 && a.rows != rows) {
    throw ParseError(
        file.string(), 0, "shape",
        std::to_string(a.rows) + " rows where " + std::to_string(rows) + " (as many as its t) are expected");
  }
  return a;
}

std::int64_t to_ns(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

void require_finite_row(const detail::NpyArray& a, std::size_t r, const fs::path& file, const char* what) {
  for (std::size_t c = 0; c < a.cols; ++c) {
    if (!std::isfinite(a.at(r, c))) {
      throw ParseError(file.string(), r + 1, what,
                       "row " + std::to_string(r) + " column " + std::to_string(c) + " is " + fmt_num(a.at(r, c)) +
                           " (finite values expected)");
    }
  }
}

/// GPS - UTC in seconds at a UTC time (leap seconds since 1999; the comma2k19 drives are 2018).
double gps_minus_utc_s(double unix_s) {
  struct Leap {
    double from_unix_s;
    double offset_s;
  };
  static constexpr Leap kLeaps[] = {
      {1136073600.0, 14.0}, {1230768000.0, 15.0}, {1341100800.0, 16.0}, {1435708800.0, 17.0}, {1483228800.0, 18.0}};
  double off = 13.0;
  for (const Leap& l : kLeaps) {
    if (unix_s >= l.from_unix_s) off = l.offset_s;
  }
  return off;
}

}  // namespace

std::optional<fs::path> find_comma_segment(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return std::nullopt;
  if (is_segment(path)) return path;
  std::vector<fs::path> found;
  for (fs::recursive_directory_iterator it(path, ec), end; it != end && !ec; it.increment(ec)) {
    if (it.depth() >= 4) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_directory(ec) && is_segment(it->path())) {
      found.push_back(it->path());
      it.disable_recursion_pending();
    }
  }
  if (found.size() != 1) return std::nullopt;
  return found[0];
}

imu::Recording read_comma2k19(const fs::path& path, const ReadOptions& options) {
  const auto seg = find_comma_segment(path);
  if (!seg) {
    throw IoError("'" + path.string() +
                  "' holds no comma2k19 segment (a folder with processed_log/IMU), or more than one: give the "
                  "segment folder");
  }
  const fs::path log = *seg / "processed_log";
  imu::Recording rec;
  rec.source = path.string();
  rec.format = imu::RecordingFormat::kComma2k19;

  // IMU: accelerometer and gyro on the same stamps.
  const fs::path acc_dir = log / "IMU" / "accelerometer", gyr_dir = log / "IMU" / "gyro";
  const auto t_acc = array(acc_dir / "t", 1);
  const auto acc = array(acc_dir / "value", 3, t_acc.rows);
  const auto t_gyr = array(gyr_dir / "t", 1);
  const auto gyr = array(gyr_dir / "value", 3, t_gyr.rows);
  if (t_acc.data != t_gyr.data) {
    throw ParseError((gyr_dir / "t").string(), 0, "t",
                     "the gyro's stamps differ from the accelerometer's (the same stamps are expected)");
  }
  rec.imu.reserve(t_acc.rows);
  for (std::size_t i = 0; i < t_acc.rows; ++i) {
    require_finite_row(acc, i, acc_dir / "value", "accelerometer");
    require_finite_row(gyr, i, gyr_dir / "value", "gyro");
    if (!std::isfinite(t_acc.data[i])) throw ParseError((acc_dir / "t").string(), i + 1, "t", "stamp is not finite");
    imu::ImuSample s;
    s.t_ns = to_ns(t_acc.data[i]);
    s.accel_mps2 = {acc.at(i, 0), acc.at(i, 1), acc.at(i, 2)};
    s.gyro_radps = {gyr.at(i, 0), gyr.at(i, 1), gyr.at(i, 2)};
    detail::append_imu(rec, s, (acc_dir / "t").string(), i + 1, options.drop_exact_duplicates);
  }
  // Magnetometer (Android-calibrated, in uT although the dataset's README says T).
  const fs::path mag_dir = log / "IMU" / "magnetometer";
  if (fs::exists(mag_dir / "t")) {
    const auto t_mag = array(mag_dir / "t", 1);
    const auto mag = array(mag_dir / "value", 3, t_mag.rows);
    for (std::size_t i = 0; i < t_mag.rows; ++i) {
      require_finite_row(mag, i, mag_dir / "value", "magnetometer");
      const std::int64_t t = to_ns(t_mag.data[i]);
      if (t < rec.imu.front().t_ns || t > rec.imu.back().t_ns) {
        ++rec.repairs.mag_samples_dropped;
        continue;
      }
      detail::append_mag(rec, {t, {mag.at(i, 0), mag.at(i, 1), mag.at(i, 2)}}, (mag_dir / "t").string(), i + 1);
    }
  }

  // The pose's clocks: GPS time of week = boot time + a constant (frame_gps_times - frame_times).
  const fs::path pose = *seg / "global_pose";
  std::optional<double> tow_minus_boot;
  std::optional<detail::NpyArray> f_t, f_pos, f_vel, f_q;
  if (fs::exists(pose / "frame_times")) {
    f_t = array(pose / "frame_times", 1);
    const auto f_gps = array(pose / "frame_gps_times", 2, f_t->rows);
    f_pos = array(pose / "frame_positions", 3, f_t->rows);
    f_vel = array(pose / "frame_velocities", 3, f_t->rows);
    f_q = array(pose / "frame_orientations", 4, f_t->rows);
    if (f_t->rows > 0) tow_minus_boot = f_gps.at(0, 1) - f_t->data[0];
  }

  // u-blox fixes: lat, lon, speed, UTC ms, altitude, bearing (deg).
  const fs::path fix_dir = log / "GNSS" / "live_gnss_ublox";
  if (fs::exists(fix_dir / "t")) {
    const auto t_fix = array(fix_dir / "t", 1);
    const auto fix = array(fix_dir / "value", 6, t_fix.rows);
    const std::string fname = (fix_dir / "value").string();
    for (std::size_t i = 0; i < t_fix.rows; ++i) {
      imu::GnssFix f;
      f.t_ns = to_ns(t_fix.data[i]);
      f.position = {fix.at(i, 0), fix.at(i, 1), fix.at(i, 4)};
      f.speed_mps = fix.at(i, 2);
      f.course_rad = fix.at(i, 5) * M_PI / 180.0;
      if (!std::isfinite(f.position.lat_deg) || !std::isfinite(f.position.lon_deg) || !std::isfinite(f.position.h_m)) {
        ++rec.repairs.gnss_fixes_skipped;  // no fix in this record
        continue;
      }
      if (!std::isfinite(f.speed_mps) || !std::isfinite(f.course_rad)) {
        f.speed_mps = f.course_rad = std::numeric_limits<double>::quiet_NaN();
      }
      validate_fix(f, fname, i + 1);
      const double utc_s = fix.at(i, 3) * 1e-3;
      if (tow_minus_boot && std::isfinite(utc_s) && utc_s > 1e9) {
        const double gps_s = utc_s - 315964800.0 + gps_minus_utc_s(utc_s);
        const double tow = std::fmod(gps_s, 604800.0);
        double epoch_boot = tow - *tow_minus_boot;
        // A week roll-over between the fix and the first frame.
        const double log_boot = t_fix.data[i];
        if (epoch_boot - log_boot > 302400.0) epoch_boot -= 604800.0;
        if (log_boot - epoch_boot > 302400.0) epoch_boot += 604800.0;
        f.epoch_t_ns = to_ns(epoch_boot);
      }
      if (!rec.gnss.empty() && f.t_ns <= rec.gnss.back().t_ns) {
        throw ParseError((fix_dir / "t").string(), i + 1, "t", "fix stamps must increase");
      }
      rec.gnss.push_back(f);
    }
  }
  // CAN speed.
  const fs::path spd_dir = log / "CAN" / "speed";
  if (fs::exists(spd_dir / "t")) {
    const auto t_spd = array(spd_dir / "t", 1);
    const auto spd = array(spd_dir / "value", 1, t_spd.rows);
    for (std::size_t i = 0; i < t_spd.rows; ++i) {
      if (!std::isfinite(spd.data[i]) || !std::isfinite(t_spd.data[i])) {
        throw ParseError((spd_dir / "value").string(), i + 1, "speed", "value is not finite");
      }
      const std::int64_t t = to_ns(t_spd.data[i]);
      if (!rec.speed.empty() && t <= rec.speed.back().t_ns) continue;  // repeated CAN frames
      rec.speed.push_back({t, spd.data[i]});
    }
  }

  // The datum and the truth in ENU there.
  if (options.datum) {
    rec.datum = options.datum;
  } else if (!rec.gnss.empty()) {
    rec.datum = rec.gnss[0].position;
  } else if (f_t && f_t->rows > 0) {
    rec.datum = geo::geodetic_from_ecef({f_pos->at(0, 0), f_pos->at(0, 1), f_pos->at(0, 2)});
  }
  if (f_t && rec.datum) {
    const geo::LocalFrame enu(*rec.datum);
    const Eigen::Matrix3d r_enu_ecef = enu.r_ecef_enu().transpose();
    for (std::size_t i = 0; i < f_t->rows; ++i) {
      require_finite_row(*f_pos, i, pose / "frame_positions", "position");
      require_finite_row(*f_vel, i, pose / "frame_velocities", "velocity");
      require_finite_row(*f_q, i, pose / "frame_orientations", "orientation");
      imu::TruthSample t;
      t.t_ns = to_ns(f_t->data[i]);
      t.p_world = enu.enu_from_ecef({f_pos->at(i, 0), f_pos->at(i, 1), f_pos->at(i, 2)});
      t.v_world = r_enu_ecef * Eigen::Vector3d(f_vel->at(i, 0), f_vel->at(i, 1), f_vel->at(i, 2));
      const Eigen::Quaterniond q_ecef_cam(f_q->at(i, 0), f_q->at(i, 1), f_q->at(i, 2), f_q->at(i, 3));
      if (std::abs(q_ecef_cam.norm() - 1.0) > 1e-3) {
        throw ParseError((pose / "frame_orientations").string(), i + 1, "orientation",
                         "quaternion norm " + fmt_num(q_ecef_cam.norm()) + " (a unit quaternion w, x, y, z expected)");
      }
      t.q_world_body = Eigen::Quaterniond(r_enu_ecef * q_ecef_cam.normalized().toRotationMatrix()).normalized();
      if (!rec.truth.empty() && t.t_ns <= rec.truth.back().t_ns) continue;
      rec.truth.push_back(t);
    }
    rec.truth_frame = WorldFrame::kEnu;
  }
  detail::finish_recording(rec, (acc_dir / "t").string());
  return rec;
}

}  // namespace nav4d::io
