/// @file
/// @brief ASL/EuRoC camera folders.
#include "nav4d/io/camera_io.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "nav4d/core/error.hpp"
#include "nav4d/io/csv_reader.hpp"
#include "sensor_yaml.hpp"

namespace nav4d::io {
namespace fs = std::filesystem;

namespace {

CameraSensor camera_from_yaml(const fs::path& file, const YAML::Node& y) {
  auto line_of = [](const YAML::Node& n) { return static_cast<std::size_t>(n.Mark().line + 1); };
  auto numbers = [&](const char* key, std::size_t n_expected, bool allow_empty) {
    const YAML::Node n = y[key];
    if (!n) {
      if (allow_empty) return std::vector<double>{};
      throw ParseError(file.string(), 0, key, "missing");
    }
    if (!n.IsSequence() || (n.size() != n_expected && !(allow_empty && n.size() == 0))) {
      throw ParseError(file.string(), line_of(n), key, "expected " + std::to_string(n_expected) + " numbers");
    }
    std::vector<double> v;
    try {
      for (const auto& e : n) v.push_back(e.as<double>());
    } catch (const YAML::Exception&) {
      throw ParseError(file.string(), line_of(n), key, "is not a list of numbers");
    }
    for (double x : v) {
      if (!std::isfinite(x)) throw ParseError(file.string(), line_of(n), key, "holds a non-finite number");
    }
    return v;
  };
  CameraSensor s;
  if (y["camera_model"] && y["camera_model"].as<std::string>() != "pinhole") {
    throw ParseError(file.string(), line_of(y["camera_model"]), "camera_model",
                     "'" + y["camera_model"].as<std::string>() + "' is not supported (expected pinhole)");
  }
  const auto res = numbers("resolution", 2, false);
  if (!(res[0] >= 16 && res[1] >= 16 && res[0] <= 65536 && res[1] <= 65536) || res[0] != std::floor(res[0]) ||
      res[1] != std::floor(res[1])) {
    throw ParseError(file.string(), line_of(y["resolution"]), "resolution",
                     "expected two whole numbers in [16, 65536]");
  }
  s.width = static_cast<int>(res[0]);
  s.height = static_cast<int>(res[1]);
  const auto k = numbers("intrinsics", 4, false);
  if (!(k[0] > 0) || !(k[1] > 0)) {
    throw ParseError(file.string(), line_of(y["intrinsics"]), "intrinsics", "focal lengths fu, fv must be > 0");
  }
  std::copy(k.begin(), k.end(), s.intrinsics.begin());
  if (y["distortion_model"]) {
    const auto model = y["distortion_model"].as<std::string>();
    if (model != "radial-tangential" && model != "radtan" && model != "none") {
      throw ParseError(file.string(), line_of(y["distortion_model"]), "distortion_model",
                       "'" + model + "' is not supported (expected radial-tangential)");
    }
    if (model != "none") s.distortion = numbers("distortion_coefficients", 4, true);
  }
  if (!y["T_BS"] || !y["T_BS"]["data"]) throw ParseError(file.string(), 0, "T_BS", "missing");
  s.t_body_sensor = detail::yaml_transform(y["T_BS"]["data"], file);
  return s;
}

}  // namespace

CameraSensor read_camera_yaml(const fs::path& file) {
  const YAML::Node y = detail::load_sensor_yaml(file);
  try {
    return camera_from_yaml(file, y);
  } catch (const YAML::Exception& e) {
    // A field of the wrong kind (a map where a string belongs, a scalar where a map does).
    throw ParseError(file.string(), static_cast<std::size_t>(e.mark.line + 1), "",
                     "unexpected YAML structure: " + e.msg);
  }
}

CameraFolder read_camera_folder(const fs::path& dir) {
  CameraFolder out;
  out.sensor = read_camera_yaml(dir / "sensor.yaml");
  LineReader reader(dir / "data.csv");
  std::string line;
  std::optional<std::int64_t> last_t;  // of the previous row, whether its image is there or not
  while (reader.next(line)) {
    if (line[0] == '#') continue;
    CsvRow row(reader, line);
    row.require_fields(2, "timestamp [ns], filename");
    CameraFrame f;
    f.t_ns = row.stamp_ns(0, "timestamp [ns]");
    std::string name(row.field(1));
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t\r") + 1);
    f.image = dir / "data" / name;
    if (last_t && f.t_ns <= *last_t) {
      throw ParseError(reader.name(), reader.line_number(), "timestamp [ns]", "timestamps must increase strictly");
    }
    last_t = f.t_ns;
    if (!fs::exists(f.image)) {
      ++out.missing_images;
      continue;
    }
    out.frames.push_back(f);
  }
  return out;
}

fs::path find_stereo_root(const fs::path& path) {
  if (!fs::is_directory(path)) throw IoError("dataset folder '" + path.string() + "' does not exist");
  if (auto root = stereo_root_of(path)) return *root;
  throw IoError("'" + path.string() + "' has no stereo cameras: expected mav0/cam0 and mav0/cam1 (or cam0, cam1)");
}

std::optional<fs::path> stereo_root_of(const fs::path& path) {
  for (const fs::path& cand : {path / "mav0", path}) {
    if (fs::is_directory(cand / "cam0") && fs::is_directory(cand / "cam1")) return cand;
  }
  return std::nullopt;
}

}  // namespace nav4d::io
