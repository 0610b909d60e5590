/// @file
/// @brief TUM, EuRoC and trajectory4d.csv files.
#include "nav4d/io/trajectory_io.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/memory.hpp"
#include "nav4d/core/parse.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/io/csv_reader.hpp"

namespace nav4d::io {
namespace {

constexpr std::int64_t kPow10[] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000, 1000000000};

/// Appends the digits of 0 <= v < 10^width, zero-padded to `width`.
void put_padded(std::string& out, std::int64_t v, int width) {
  char buf[20];
  for (int i = width - 1; i >= 0; --i) {
    buf[i] = static_cast<char>('0' + v % 10);
    v /= 10;
  }
  out.append(buf, static_cast<std::size_t>(width));
}

/// Appends a double with fixed decimals (0..9), locale-free. Values below 1e9 in magnitude take
/// the integer path (v * 10^decimals rounded to the nearest integer: the same text as printf's
/// "%.*f" except, at most, in the last digit of a value within one ulp of a rounding tie);
/// larger and non-finite values go through std::to_chars.
void put(std::string& out, double v, int decimals) {
  const auto scale = static_cast<double>(kPow10[decimals]);
  if (std::isfinite(v) && std::abs(v) < 1e9) {
    const auto q = static_cast<std::int64_t>(std::llround(std::abs(v) * scale));
    if (q != 0 && v < 0) out += '-';
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof(buf), q / kPow10[decimals]);
    out.append(buf, r.ptr);
    if (decimals > 0) {
      out += '.';
      put_padded(out, q % kPow10[decimals], decimals);
    }
    return;
  }
  char buf[400];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, decimals);
  out.append(buf, r.ptr);
}

void put_seconds(std::string& out, std::int64_t t_ns) {
  // Magnitude in unsigned arithmetic: defined for every int64 value, the most negative included.
  auto mag = static_cast<std::uint64_t>(t_ns);
  if (t_ns < 0) {
    out += '-';
    mag = ~mag + 1;
  }
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof(buf), mag / 1'000'000'000u);
  out.append(buf, r.ptr);
  out += '.';
  put_padded(out, static_cast<std::int64_t>(mag % 1'000'000'000u), 9);
}

std::int64_t seconds_to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

/// Seconds as text ("1403715523.912140000") to nanoseconds without the rounding of a double.
std::optional<std::int64_t> text_seconds_to_ns(std::string_view t) {
  t = trim(t);
  const auto dot = t.find('.');
  if (dot == std::string_view::npos || t.find_first_of("eE") != std::string_view::npos) {
    const auto d = parse_double(t);
    if (!d) return std::nullopt;
    return seconds_to_ns(*d);
  }
  const bool negative = !t.empty() && t.front() == '-';
  const auto whole = parse_int64(t.substr(negative ? 1 : 0, dot - (negative ? 1 : 0)));
  std::string frac(t.substr(dot + 1));
  if (!whole || *whole < 0 || *whole > 9'000'000'000LL || frac.size() > 9 ||
      frac.find_first_not_of("0123456789") != std::string::npos) {
    const auto d = parse_double(t);
    if (!d) return std::nullopt;
    return seconds_to_ns(*d);
  }
  frac.resize(9, '0');
  const auto f = parse_int64(frac);
  if (!f) return std::nullopt;
  const std::int64_t ns = *whole * 1'000'000'000LL + *f;
  return negative ? -ns : ns;
}

}  // namespace

StampedTrajectory read_trajectory(const std::filesystem::path& file) {
  LineReader reader(file);
  StampedTrajectory out;
  std::string line;
  while (reader.next(line)) {
    const std::string_view t = trim(line);
    if (t.front() == '#') continue;
    const bool csv = t.find(',') != std::string_view::npos;
    StampedPose p;
    if (csv) {
      // EuRoC: t_ns, p, q_w, q_x, q_y, q_z, ...
      CsvRow row(reader, line);
      row.require_fields(8, "EuRoC ground truth: timestamp [ns], p_x, p_y, p_z, q_w, q_x, q_y, q_z");
      p.t_ns = row.stamp_ns(0, "timestamp [ns]");
      p.p = {row.number(1, "p_x"), row.number(2, "p_y"), row.number(3, "p_z")};
      p.q = Eigen::Quaterniond(row.number(4, "q_w"), row.number(5, "q_x"), row.number(6, "q_y"), row.number(7, "q_z"));
    } else {
      const auto f = split_whitespace(t);
      if (f.size() != 8) {
        throw ParseError(
            reader.name(), reader.line_number(), "",
            "expected 8 space-separated fields (TUM: timestamp x y z qx qy qz qw), got " + std::to_string(f.size()));
      }
      static const char* names[] = {"timestamp", "x", "y", "z", "qx", "qy", "qz", "qw"};
      double v[8];
      for (int i = 0; i < 8; ++i) {
        const auto d = parse_double(f[static_cast<std::size_t>(i)]);
        if (!d) {
          throw ParseError(reader.name(), reader.line_number(), names[i],
                           "value '" + std::string(f[static_cast<std::size_t>(i)]) + "' is not a finite number");
        }
        v[i] = *d;
      }
      p.p = {v[1], v[2], v[3]};
      if (v[0] > 1e15) {
        // Stamps in nanoseconds: the ORB-SLAM3 ground-truth file (t_ns p (qw qx qy qz) of the
        // world-to-camera rotation, docs/formats.md); its stamp read from the integer digits.
        const std::string_view digits = f[0].substr(0, f[0].find('.'));
        const auto ns = parse_int64(digits);
        if (!ns) {
          throw ParseError(reader.name(), reader.line_number(), "timestamp",
                           "value '" + std::string(f[0]) + "' is not an integer count of nanoseconds");
        }
        p.t_ns = *ns;
        p.q = Eigen::Quaterniond(v[4], -v[5], -v[6], -v[7]);
      } else {
        p.t_ns = *text_seconds_to_ns(f[0]);  // f[0] parsed as a number above
        p.q = Eigen::Quaterniond(v[7], v[4], v[5], v[6]);
      }
    }
    if (std::abs(p.q.norm() - 1.0) > 1e-3) {
      throw ParseError(reader.name(), reader.line_number(), "q",
                       "quaternion norm " + std::to_string(p.q.norm()) + " is not 1");
    }
    p.q.normalize();
    if (!out.empty() && p.t_ns <= out.back().t_ns) {
      throw ParseError(reader.name(), reader.line_number(), "timestamp", "timestamps must increase strictly");
    }
    out.push_back(p);
  }
  if (out.empty()) throw ParseError(reader.name(), 0, "", "no poses in file");
  return out;
}

StampedTrajectory to_stamped(const std::vector<imu::Pose4D>& poses) {
  StampedTrajectory out;
  reserve_large(out, poses.size());
  for (const auto& p : poses) out.push_back({p.t_ns, p.p, p.q_world_body});
  return out;
}

namespace {

void append_tum_row(std::string& buf, const StampedPose& p) {
  put_seconds(buf, p.t_ns);
  for (double v : {p.p.x(), p.p.y(), p.p.z(), p.q.x(), p.q.y(), p.q.z(), p.q.w()}) {
    buf += ' ';
    put(buf, v, 6);
  }
  buf += '\n';
}

void append_trajectory4d_row(std::string& buf, const imu::Pose4D& p) {
  put_seconds(buf, p.t_ns);
  const auto& a = p.angles;
  for (double v : {p.zeta,
                   p.p.x(),
                   p.p.y(),
                   p.p.z(),
                   a.psi,
                   a.theta,
                   a.phi,
                   a.psi_p,
                   a.theta_p,
                   a.phi_p,
                   p.speed,
                   p.gamma,
                   p.tau,
                   p.t_zeta,
                   p.zeta_temporal,
                   p.q_world_body.w(),
                   p.q_world_body.x(),
                   p.q_world_body.y(),
                   p.q_world_body.z(),
                   p.v.x(),
                   p.v.y(),
                   p.v.z(),
                   p.rest_statistic}) {
    buf += ',';
    put(buf, v, 6);
  }
  buf += ',';
  buf += std::to_string(p.flags);
  buf += '\n';
}

constexpr const char* kTumHeader = "# timestamp x y z qx qy qz qw (nav4d; body-to-world orientation)\n";
constexpr std::size_t kWriteBlock = std::size_t{1} << 20;

}  // namespace

void write_tum(const std::filesystem::path& file, const StampedTrajectory& poses) {
  TrajectoryWriter w(file, TrajectoryWriter::Format::kTum);
  for (const auto& p : poses) w.add(p);
  w.commit();
}

void write_tum(const std::filesystem::path& file, const std::vector<imu::Pose4D>& poses) {
  TrajectoryWriter w(file, TrajectoryWriter::Format::kTum);
  for (const auto& p : poses) w.add(p);
  w.commit();
}

const char* trajectory4d_header() {
  return "t_s,zeta_m,x_m,y_m,z_m,psi_rad,theta_rad,phi_rad,psi_p_rad,theta_p_rad,phi_p_rad,"
         "speed_mps,gamma,tau,t_zeta_m,zeta_temporal_m,qw,qx,qy,qz,vx_mps,vy_mps,vz_mps,"
         "rest_statistic,flags";
}

void write_trajectory4d(const std::filesystem::path& file, const std::vector<imu::Pose4D>& poses) {
  TrajectoryWriter w(file, TrajectoryWriter::Format::kTrajectory4d);
  for (const auto& p : poses) w.add(p);
  w.commit();
}

TrajectoryWriter::TrajectoryWriter(const std::filesystem::path& file, Format format) : file_(file), format_(format) {
  buf_.reserve(kWriteBlock);
  if (format_ == Format::kTum) {
    buf_ += kTumHeader;
  } else {
    buf_ += trajectory4d_header();
    buf_ += '\n';
  }
}

void TrajectoryWriter::add(const imu::Pose4D& p) {
  if (format_ == Format::kTum) {
    append_tum_row(buf_, StampedPose{p.t_ns, p.p, p.q_world_body});
  } else {
    append_trajectory4d_row(buf_, p);
  }
  flush_if_full();
}

void TrajectoryWriter::add(const StampedPose& p) {
  if (format_ != Format::kTum) throw InvalidArgument("trajectory4d.csv rows need the 4D pose, not an SE(3) pose");
  append_tum_row(buf_, p);
  flush_if_full();
}

void TrajectoryWriter::flush_if_full() {
  if (buf_.size() < kWriteBlock - 1024) return;
  file_.write(buf_);
  buf_.clear();
}

void TrajectoryWriter::commit() {
  file_.write(buf_);
  buf_.clear();
  file_.commit();
}

std::vector<imu::Pose4D> read_trajectory4d(const std::filesystem::path& file) {
  std::vector<imu::Pose4D> out;
  read_trajectory4d(file, [&](const imu::Pose4D& p) { out.push_back(p); });
  return out;
}

void read_trajectory4d(const std::filesystem::path& file, const std::function<void(const imu::Pose4D&)>& each) {
  LineReader reader(file);
  std::string line;
  if (!reader.next(line) || trim(line) != trajectory4d_header()) {
    throw ParseError(reader.name(), 1, "", "expected the trajectory4d.csv header");
  }
  while (reader.next(line)) {
    CsvRow row(reader, line);
    row.require_fields(25, "trajectory4d.csv");
    imu::Pose4D p;
    (void)row.number(0, "t_s");
    p.t_ns = *text_seconds_to_ns(row.field(0));
    p.zeta = row.number(1, "zeta_m");
    p.p = {row.number(2, "x_m"), row.number(3, "y_m"), row.number(4, "z_m")};
    p.angles = {row.number(5, "psi_rad"),   row.number(6, "theta_rad"),   row.number(7, "phi_rad"),
                row.number(8, "psi_p_rad"), row.number(9, "theta_p_rad"), row.number(10, "phi_p_rad")};
    p.speed = row.number(11, "speed_mps");
    p.gamma = row.number(12, "gamma");
    p.tau = row.number(13, "tau");
    p.t_zeta = row.number(14, "t_zeta_m");
    p.zeta_temporal = row.number(15, "zeta_temporal_m");
    p.q_world_body =
        Eigen::Quaterniond(row.number(16, "qw"), row.number(17, "qx"), row.number(18, "qy"), row.number(19, "qz"))
            .normalized();
    p.v = {row.number(20, "vx_mps"), row.number(21, "vy_mps"), row.number(22, "vz_mps")};
    p.rest_statistic = row.number(23, "rest_statistic");
    const auto f = parse_int64(row.field(24));
    if (!f || *f < 0) throw ParseError(reader.name(), reader.line_number(), "flags", "not a flag set");
    p.flags = static_cast<std::uint32_t>(*f);
    each(p);
  }
}

std::vector<imu::TruthSample> read_truth(const std::filesystem::path& file, const Eigen::Isometry3d& t_body_sensor) {
  const StampedTrajectory gt = read_trajectory(file);
  const Eigen::Isometry3d t_sensor_body = t_body_sensor.inverse();
  std::vector<imu::TruthSample> out;
  out.reserve(gt.size());
  for (const auto& g : gt) {
    Eigen::Isometry3d t_w = Eigen::Isometry3d::Identity();
    t_w.linear() = g.q.normalized().toRotationMatrix();
    t_w.translation() = g.p;
    const Eigen::Isometry3d t_wb = t_w * t_sensor_body;
    imu::TruthSample s;
    s.t_ns = g.t_ns;
    s.p_world = t_wb.translation();
    s.q_world_body = Eigen::Quaterniond(t_wb.linear()).normalized();
    out.push_back(s);
  }
  return out;
}

std::vector<imu::TruthSample> read_truth(const std::filesystem::path& file, GroundTruthFrame frame,
                                         const std::optional<std::filesystem::path>& stereo_root) {
  if (frame == GroundTruthFrame::kBody) return read_truth(file);
  if (!stereo_root) {
    throw InvalidArgument("--groundtruth-frame cam0 needs a recording with cam0/sensor.yaml (for its T_BS)");
  }
  return read_truth(file, read_camera_yaml(*stereo_root / "cam0" / "sensor.yaml").t_body_sensor);
}

}  // namespace nav4d::io
