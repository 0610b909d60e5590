/// @file
/// @brief The indoor trace reader and floor_info.json (docs/indoor.md).
#include "nav4d/io/indoor_io.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "nav4d/core/error.hpp"
#include "nav4d/core/json_file.hpp"
#include "nav4d/core/parse.hpp"
#include "recording_validate.hpp"

namespace nav4d::io {
namespace fs = std::filesystem;
namespace {

struct Stamped3 {
  std::int64_t t_ns;
  Eigen::Vector3d v;
};

/// The n numbers after the type of a data line, each finite.
Eigen::Vector4d numbers(const std::vector<std::string_view>& f, std::size_t n, const std::string& file,
                        std::size_t line) {
  if (f.size() < 2 + n) {
    throw ParseError(file, line, std::string(f[1]),
                     std::to_string(f.size() - 2) + " values where at least " + std::to_string(n) + " are expected");
  }
  Eigen::Vector4d out = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = parse_double(trim(f[2 + i]));
    if (!v || !std::isfinite(*v)) {
      throw ParseError(file, line, std::string(f[1]) + " value " + std::to_string(i + 1),
                       "'" + std::string(f[2 + i]) + "' is not a finite number");
    }
    out[static_cast<Eigen::Index>(i)] = *v;
  }
  return out;
}

/// The value after `key:` in a header line's tab-separated fields ("" if absent).
std::string header_value(std::string_view line, std::string_view key) {
  for (const auto field : split(line, '\t')) {
    const auto t = trim(field);
    if (t.size() > key.size() && t.substr(0, key.size()) == key && t[key.size()] == ':') {
      return std::string(t.substr(key.size() + 1));
    }
  }
  return {};
}

}  // namespace

bool is_indoor_trace(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  if (!in || !std::getline(in, line)) return false;
  return line.rfind("#\tstartTime:", 0) == 0;
}

IndoorTrace read_indoor_trace(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError("cannot open indoor trace '" + file.string() + "'");
  const std::string name = file.string();
  IndoorTrace trace;
  trace.rec.source = name;
  trace.rec.format = imu::RecordingFormat::kIndoor;
  std::vector<Stamped3> accel, gyro, mag;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (trace.site_id.empty()) trace.site_id = header_value(line, "SiteID");
      if (trace.floor_id.empty()) trace.floor_id = header_value(line, "FloorId");
      if (trace.floor_name.empty()) trace.floor_name = header_value(line, "FloorName");
      continue;
    }
    const auto f = split(line, '\t');
    if (f.size() < 2) throw ParseError(name, n, "type", "a data line needs '<unix ms>\\t<TYPE>\\t<values>'");
    const auto ms = parse_int64(trim(f[0]));
    if (!ms || *ms < 0 || *ms > 9'000'000'000'000) {  // (in ns it must fit 64 bits: up to the year 2255)
      throw ParseError(name, n, "time", "'" + std::string(f[0]) + "' is not a unix time in milliseconds");
    }
    const std::int64_t t_ns = *ms * 1'000'000;
    const std::string_view type = trim(f[1]);
    if (type == "TYPE_ACCELEROMETER") {
      accel.push_back({t_ns, numbers(f, 3, name, n).head<3>()});
    } else if (type == "TYPE_GYROSCOPE") {
      gyro.push_back({t_ns, numbers(f, 3, name, n).head<3>()});
    } else if (type == "TYPE_MAGNETIC_FIELD") {
      mag.push_back({t_ns, numbers(f, 3, name, n).head<3>()});
    } else if (type == "TYPE_WAYPOINT") {
      const Eigen::Vector4d v = numbers(f, 2, name, n);
      trace.waypoints.push_back({t_ns, v.head<2>()});
    } else if (type == "TYPE_ROTATION_VECTOR") {
      const Eigen::Vector4d v = numbers(f, 3, name, n);
      const double w2 = 1.0 - v.head<3>().squaredNorm();
      if (w2 < -1e-3) {
        throw ParseError(name, n, "TYPE_ROTATION_VECTOR", "the vector part's norm exceeds 1: not a unit quaternion");
      }
      trace.rotation_vector.push_back(
          {t_ns, Eigen::Quaterniond(std::sqrt(std::max(0.0, w2)), v[0], v[1], v[2]).normalized()});
    } else {
      ++trace.skipped[std::string(type)];
    }
  }
  if (accel.empty() || gyro.empty()) {
    throw InvalidArgument("indoor trace '" + name + "' has no TYPE_ACCELEROMETER or no TYPE_GYROSCOPE records");
  }
  if (mag.empty()) {
    throw InvalidArgument("indoor trace '" + name +
                          "' has no TYPE_MAGNETIC_FIELD records: the magnetic map and heading need them");
  }
  const auto by_time = [](const auto& a, const auto& b) { return a.t_ns < b.t_ns; };
  std::stable_sort(accel.begin(), accel.end(), by_time);
  std::stable_sort(gyro.begin(), gyro.end(), by_time);
  std::stable_sort(mag.begin(), mag.end(), by_time);
  std::stable_sort(trace.waypoints.begin(), trace.waypoints.end(), by_time);
  // The gyroscope at each accelerometer stamp: the record of the same stamp, or interpolated.
  std::size_t j = 0;
  for (std::size_t i = 0; i < accel.size(); ++i) {
    const auto& a = accel[i];
    while (j + 1 < gyro.size() && gyro[j + 1].t_ns <= a.t_ns) ++j;
    Eigen::Vector3d w = gyro[j].v;
    if (gyro[j].t_ns != a.t_ns) {
      ++trace.gyro_interpolated;
      if (gyro[j].t_ns < a.t_ns && j + 1 < gyro.size()) {
        const double u =
            static_cast<double>(a.t_ns - gyro[j].t_ns) / static_cast<double>(gyro[j + 1].t_ns - gyro[j].t_ns);
        w = (1 - u) * gyro[j].v + u * gyro[j + 1].v;
      }
    }
    imu::ImuSample s;
    s.t_ns = a.t_ns;
    s.accel_mps2 = a.v;
    s.gyro_radps = w;
    detail::append_imu(trace.rec, s, name, 0, true);
  }
  for (const auto& m : mag) detail::append_mag(trace.rec, {m.t_ns, m.v}, name, 0);
  detail::finish_recording(trace.rec, name);
  return trace;
}

FloorInfo read_floor_info(const fs::path& dir) {
  const fs::path info = dir / "floor_info.json";
  if (!fs::exists(info)) throw IoError("floor folder '" + dir.string() + "' has no floor_info.json");
  const nlohmann::json j = read_json(info, "floor_info.json");
  FloorInfo f;
  f.dir = dir;
  const auto size = [&](const char* key) {
    if (!j.contains("map_info") || !j["map_info"].contains(key) || !j["map_info"][key].is_number()) {
      throw ParseError(info.string(), 0, std::string("map_info.") + key, "missing or not a number");
    }
    const double v = j["map_info"][key].get<double>();
    if (!std::isfinite(v) || v <= 0 || v > 1e5) {
      throw ParseError(info.string(), 0, std::string("map_info.") + key,
                       std::to_string(v) + " is not a floor size in metres (0, 1e5]");
    }
    return v;
  };
  f.width_m = size("width");
  f.height_m = size("height");
  if (fs::exists(dir / "floor_image.png")) f.image = dir / "floor_image.png";
  return f;
}

}  // namespace nav4d::io
