/// @file
/// @brief landmarks.ply written and read (see landmarks_ply.hpp).
#include "nav4d/vio/landmarks_ply.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/frames.hpp"
#include "nav4d/core/parse.hpp"

namespace nav4d::vio {

void write_landmarks_ply(const std::filesystem::path& file, const std::vector<Landmark>& landmarks,
                         const imu::PositionerSettings& settings, std::int64_t t0_ns) {
  const Eigen::Matrix3d r_fe = rotation_from_enu(settings.frame);
  write_file_atomically(file, [&](std::ostream& os) {
    os << "ply\nformat ascii 1.0\ncomment nav4d visual fixed points, world frame " << to_string(settings.frame)
       << ", zeta = c (t - t0), c = " << fmt_num(settings.c) << " m/s\n"
       << "element vertex " << landmarks.size() << "\n"
       << "property double x\nproperty double y\nproperty double z\nproperty double zeta_first\n"
       << "property double zeta_last\nproperty double sigma\nproperty int id\nproperty int sightings\n"
       << "end_header\n";
    os << std::setprecision(10);
    for (const auto& l : landmarks) {
      const Eigen::Vector3d p = r_fe * l.p_world;
      os << p.x() << ' ' << p.y() << ' ' << p.z() << ' '
         << settings.c * static_cast<double>(l.first_t_ns - t0_ns) * 1e-9 << ' '
         << settings.c * static_cast<double>(l.last_t_ns - t0_ns) * 1e-9 << ' '
         << std::sqrt(std::max(0.0, l.cov.trace())) << ' ' << l.id << ' ' << l.sightings << '\n';
    }
  });
}

std::vector<Eigen::Vector3d> read_landmark_positions(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError("cannot read the landmarks '" + file.string() + "'");
  const std::string name = file.string();
  std::string line;
  std::size_t n = 0, line_no = 0;
  bool counted = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1 && line != "ply") throw ParseError(name, 1, "magic", "expected 'ply', got '" + line + "'");
    if (line_no == 2 && line != "format ascii 1.0") {
      throw ParseError(name, 2, "format", "expected 'format ascii 1.0', got '" + line + "'");
    }
    if (line.rfind("element vertex ", 0) == 0) {
      const auto v = parse_double(line.substr(15));
      if (!v || *v < 0 || *v != std::floor(*v) || *v > 1e8) {
        throw ParseError(name, line_no, "element vertex", "expected a count, got '" + line.substr(15) + "'");
      }
      n = static_cast<std::size_t>(*v);
      counted = true;
    }
    if (line == "end_header") break;
  }
  if (!counted || line != "end_header") {
    throw ParseError(name, line_no, "header", "expected 'element vertex N' and 'end_header'");
  }
  // A vertex line holds at least "0 0 0\n": a header that announces more vertices than the
  // file's bytes can hold reserves no more than those bytes could (the count is checked below).
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(file, ec);
  std::vector<Eigen::Vector3d> out;
  out.reserve(ec ? 0 : std::min<std::size_t>(n, static_cast<std::size_t>(bytes / 6)));
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::getline(in, line)) {
      throw ParseError(name, line_no, "vertex",
                       "the header announces " + std::to_string(n) + " vertices, the file has " + std::to_string(i));
    }
    ++line_no;
    std::istringstream row(line);
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
      std::string field;
      row >> field;
      const auto v = parse_double(field);
      if (!v || !std::isfinite(*v)) {
        throw ParseError(name, line_no, std::string(1, static_cast<char>('x' + k)),
                         "expected a finite number, got '" + field + "'");
      }
      p[k] = *v;
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace nav4d::vio
