/// @file
/// @brief sensor.yaml loading.
#include "sensor_yaml.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "nav4d/core/error.hpp"

namespace nav4d::io::detail {
namespace fs = std::filesystem;

YAML::Node load_sensor_yaml(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError("cannot open '" + file.string() + "'");
  std::stringstream ss;
  std::string line;
  while (std::getline(in, line)) {
    // OpenCV's "%YAML:1.0" is not YAML 1.2; it becomes an empty line, so line numbers stay the file's.
    if (line.rfind("%YAML", 0) != 0) ss << line;
    ss << '\n';
  }
  try {
    return YAML::Load(ss.str());
  } catch (const YAML::Exception& e) {
    throw ParseError(file.string(), static_cast<std::size_t>(e.mark.line + 1), "",
                     std::string("invalid YAML: ") + e.msg);
  }
}

double yaml_positive(const YAML::Node& n, const char* key, const fs::path& file) {
  if (!n[key]) throw ParseError(file.string(), 0, key, "missing");
  try {
    const double v = n[key].as<double>();
    if (!(v > 0) || !std::isfinite(v)) {
      throw ParseError(file.string(), static_cast<std::size_t>(n[key].Mark().line + 1), key,
                       "must be a finite number > 0");
    }
    return v;
  } catch (const YAML::Exception&) {
    throw ParseError(file.string(), static_cast<std::size_t>(n[key].Mark().line + 1), key, "is not a number");
  }
}

Eigen::Isometry3d yaml_transform(const YAML::Node& d, const fs::path& file) {
  if (!d.IsSequence() || d.size() != 16) {
    throw ParseError(file.string(), static_cast<std::size_t>(d.Mark().line + 1), "T_BS.data",
                     "expected 16 numbers (4x4 row-major)");
  }
  Eigen::Matrix4d m;
  try {
    for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = d[static_cast<std::size_t>(i)].as<double>();
  } catch (const YAML::Exception&) {
    throw ParseError(file.string(), static_cast<std::size_t>(d.Mark().line + 1), "T_BS.data", "is not 16 numbers");
  }
  // A body <- sensor transform must be rigid: a rotation (orthonormal, det +1), a finite
  // translation and the row (0 0 0 1). Kalibr writes its rotations to 1e-9 or better.
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double ortho = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double last = (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
  if (!m.allFinite() || !(ortho < 1e-3) || !(r.determinant() > 0) || !(last < 1e-9)) {
    std::ostringstream why;
    why << "is not a rigid transform (expected a rotation, a translation and the last row 0 0 0 1; |R^T R - I| = "
        << ortho << ", det R = " << r.determinant() << ", last row off by " << last << ")";
    throw ParseError(file.string(), static_cast<std::size_t>(d.Mark().line + 1), "T_BS.data", why.str());
  }
  Eigen::Isometry3d t;
  t.matrix() = m;
  return t;
}

}  // namespace nav4d::io::detail
