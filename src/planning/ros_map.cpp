/// @file
/// @brief ROS map_server maps: the YAML and its PGM image (P5 or P2) as an occupancy grid.
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <string>
#include <vector>

#include "nav4d/core/error.hpp"
#include "nav4d/planning/scenario.hpp"

namespace nav4d::planning {
namespace fs = std::filesystem;

namespace {

/// Reads a binary (P5) or ASCII (P2) PGM, 8 or 16 bit.
std::vector<int> read_pgm(const fs::path& file, int& w, int& h, int& maxval) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError("cannot open map image '" + file.string() + "'");
  auto token = [&]() {
    std::string t;
    while (in >> t) {
      if (t[0] == '#') {
        std::string rest;
        std::getline(in, rest);
        continue;
      }
      return t;
    }
    throw ParseError(file.string(), 0, "header", "truncated PGM header");
  };
  const std::string magic = token();
  if (magic != "P5" && magic != "P2")
    throw ParseError(file.string(), 1, "magic", "'" + magic + "' is not a PGM (expected P5 or P2)");
  try {
    w = std::stoi(token());
    h = std::stoi(token());
    maxval = std::stoi(token());
  } catch (const std::exception&) {
    throw ParseError(file.string(), 1, "header", "width, height and maxval must be numbers");
  }
  if (w <= 0 || h <= 0 || maxval <= 0 || maxval > 65535 || static_cast<long long>(w) * h > 100'000'000) {
    throw ParseError(file.string(), 1, "header", "implausible size or maxval");
  }
  std::vector<int> px(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  if (magic == "P5") {
    in.get();  // the single whitespace after maxval
    const int bytes = maxval > 255 ? 2 : 1;
    std::vector<unsigned char> buf(px.size() * static_cast<std::size_t>(bytes));
    in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
    if (in.gcount() != static_cast<std::streamsize>(buf.size())) {
      throw ParseError(file.string(), 0, "pixels",
                       "truncated: expected " + std::to_string(buf.size()) + " bytes of pixels");
    }
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = bytes == 2 ? (buf[2 * i] << 8) | buf[2 * i + 1] : buf[i];
  } else {
    for (auto& v : px) {
      if (!(in >> v)) throw ParseError(file.string(), 0, "pixels", "truncated ASCII PGM");
    }
  }
  return px;
}

}  // namespace

GridMap read_ros_map(const fs::path& yaml_file) {
  YAML::Node y;
  try {
    y = YAML::LoadFile(yaml_file.string());
  } catch (const YAML::BadFile&) {
    throw IoError("cannot open map YAML '" + yaml_file.string() + "'");
  } catch (const YAML::Exception& e) {
    throw ParseError(yaml_file.string(), static_cast<std::size_t>(e.mark.line + 1), "", "invalid YAML: " + e.msg);
  }
  auto need = [&](const char* key) {
    if (!y[key]) throw ParseError(yaml_file.string(), 0, key, "missing");
    return y[key];
  };
  GridMap m;
  double occ_th = 0.65, free_th = 0.196;
  int negate = 0;
  std::string image;
  try {
    image = need("image").as<std::string>();
    m.resolution = need("resolution").as<double>();
    const auto o = need("origin");
    m.origin = {o[0].as<double>(), o[1].as<double>()};
    occ_th = need("occupied_thresh").as<double>();
    free_th = need("free_thresh").as<double>();
    negate = y["negate"] ? y["negate"].as<int>() : 0;
  } catch (const YAML::Exception& e) {
    throw ParseError(yaml_file.string(), static_cast<std::size_t>(e.mark.line + 1), "", "bad value: " + e.msg);
  }
  if (!(m.resolution > 0)) throw ParseError(yaml_file.string(), 0, "resolution", "must be > 0");
  if (!(free_th >= 0 && free_th < occ_th && occ_th <= 1)) {
    throw ParseError(yaml_file.string(), 0, "occupied_thresh",
                     "thresholds must satisfy 0 <= free_thresh < occupied_thresh <= 1");
  }
  fs::path img = image;
  if (img.is_relative()) img = yaml_file.parent_path() / img;
  int w = 0, h = 0, maxval = 0;
  const std::vector<int> px = read_pgm(img, w, h, maxval);
  m.width = w;
  m.height = h;
  m.occupied.assign(px.size(), 0);
  for (int r = 0; r < h; ++r) {
    for (int x = 0; x < w; ++x) {
      const double v =
          static_cast<double>(
              px[static_cast<std::size_t>(r) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)]) /
          maxval;
      const double p = negate ? v : 1.0 - v;  // map_server: occupancy probability
      const bool free = p < free_th;
      const int iy = h - 1 - r;  // image row 0 is the top
      m.occupied[static_cast<std::size_t>(iy) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] =
          free ? 0 : 1;
    }
  }
  return m;
}

}  // namespace nav4d::planning
