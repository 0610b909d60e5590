/// @file
/// @brief The magnetic map: building, querying, saving and loading; the floor mask; the PDR
/// calibration from waypoints.
#include "nav4d/indoor/magnetic_map.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/json_file.hpp"
#include "nav4d/image/png.hpp"

namespace nav4d::indoor {
namespace fs = std::filesystem;
namespace {

constexpr const char* kFormat = "nav4d-magmap";
constexpr int kVersion = 1;

/// The row-major index of the cell holding `p` in a grid of nx x ny cells of cell_m from the
/// origin; nullopt outside it (the far edges belong to the last cells).
std::optional<std::size_t> cell_index(Eigen::Vector2d p, double width_m, double height_m, double cell_m, int nx,
                                      int ny) {
  if (!(p.x() >= 0 && p.y() >= 0 && p.x() < width_m && p.y() < height_m)) return std::nullopt;
  const int ix = std::min(nx - 1, static_cast<int>(p.x() / cell_m));
  const int iy = std::min(ny - 1, static_cast<int>(p.y() / cell_m));
  return static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(ix);
}

}  // namespace

void MapSettings::validate() const {
  require_in_range("cell_m", cell_m, 0.1, 10.0);
  require_in_range("position_sigma_m", position_sigma_m, 0.05, 10.0);
  require_in_range("position_sigma_per_s", position_sigma_per_s, 0.0, 10.0);
  require_in_range("max_position_sigma_m", max_position_sigma_m, position_sigma_m, 50.0);
  require_in_range("min_weight", min_weight, 0.0, 1e6);
}

bool FloorMask::is_walkable(Eigen::Vector2d p) const {
  const auto i = cell_index(p, width_m, height_m, cell_m, nx, ny);
  return i && walkable[*i] != 0;
}

FloorMask floor_mask(const io::FloorInfo& floor, double cell_m) {
  require_in_range("cell_m", cell_m, 0.05, 10.0);
  if (floor.image.empty()) throw IoError("floor folder '" + floor.dir.string() + "' has no floor_image.png");
  const cv::Mat im = image::read_png(floor.image, image::PngPixels::kAsStored, "floor image");
  if (im.depth() != CV_8U || (im.channels() != 3 && im.channels() != 4)) {
    throw IoError("floor image '" + floor.image.string() + "' is not an 8-bit RGB or RGBA PNG");
  }
  FloorMask m;
  m.width_m = floor.width_m;
  m.height_m = floor.height_m;
  m.cell_m = cell_m;
  m.nx = std::max(1, static_cast<int>(std::ceil(floor.width_m / cell_m)));
  m.ny = std::max(1, static_cast<int>(std::ceil(floor.height_m / cell_m)));
  m.walkable.assign(static_cast<std::size_t>(m.nx) * static_cast<std::size_t>(m.ny), 0);
  // A cell is walkable where the image is clear at its centre: the floor images draw shops and
  // walls opaque (tinted, lines) and leave corridors transparent (or white, in an RGB image).
  for (int iy = 0; iy < m.ny; ++iy) {
    for (int ix = 0; ix < m.nx; ++ix) {
      const double x = (ix + 0.5) * cell_m, y = (iy + 0.5) * cell_m;
      const int c = std::clamp(static_cast<int>(x / floor.width_m * im.cols), 0, im.cols - 1);
      const int r = std::clamp(static_cast<int>((1.0 - y / floor.height_m) * im.rows), 0, im.rows - 1);
      const std::uint8_t* px = im.ptr<std::uint8_t>(r) + c * im.channels();
      const bool clear = im.channels() == 4 && px[3] < 128;
      const bool white = px[0] >= 235 && px[1] >= 235 && px[2] >= 235;
      m.walkable[static_cast<std::size_t>(iy) * static_cast<std::size_t>(m.nx) + static_cast<std::size_t>(ix)] =
          clear || white ? 1 : 0;
    }
  }
  return m;
}

PdrCalibration calibrate_pdr(const std::vector<const PreparedWalk*>& walks) {
  double path = 0, swing = 0, cx = 0, cy = 0;
  for (const PreparedWalk* w : walks) {
    const auto& wp = w->trace.waypoints;
    if (wp.size() < 2) continue;
    for (std::size_t i = 0; i + 1 < wp.size(); ++i) {
      const Eigen::Vector2d d = wp[i + 1].p - wp[i].p;
      const double len = d.norm();
      // The steps inside this segment.
      double sum_q = 0, sx = 0, sy = 0;
      for (const Step& s : w->steps) {
        if (s.t_ns <= wp[i].t_ns || s.t_ns > wp[i + 1].t_ns) continue;
        const double q = std::pow(std::max(s.amplitude_mps2, 0.0), 0.25);
        sum_q += q;
        sx += q * std::cos(s.yaw_rad);
        sy += q * std::sin(s.yaw_rad);
      }
      path += len;
      swing += sum_q;
      // Heading: segments long enough for a direction, walked in a straight-ish line.
      if (len >= 3.0 && std::hypot(sx, sy) > 0.8 * sum_q && sum_q > 0) {
        const double diff = std::atan2(d.y(), d.x()) - std::atan2(sy, sx);
        cx += len * std::cos(diff);
        cy += len * std::sin(diff);
      }
    }
  }
  PdrCalibration c;
  c.path_m = path;
  if (swing > 0 && path > 0) c.weinberg_k = path / swing;
  if (std::hypot(cx, cy) > 0) c.heading_offset_rad = std::atan2(cy, cx);
  return c;
}

MagneticMap build_magnetic_map(const std::vector<const PreparedWalk*>& walks, const io::FloorInfo& floor,
                               const MapSettings& settings) {
  settings.validate();
  MagneticMap m;
  m.width_m = floor.width_m;
  m.height_m = floor.height_m;
  m.cell_m = settings.cell_m;
  m.min_weight = settings.min_weight;
  m.nx = std::max(1, static_cast<int>(std::ceil(floor.width_m / settings.cell_m)));
  m.ny = std::max(1, static_cast<int>(std::ceil(floor.height_m / settings.cell_m)));
  const auto cells = static_cast<std::size_t>(m.nx) * static_cast<std::size_t>(m.ny);
  std::vector<double> w(cells, 0.0);
  std::vector<Eigen::Vector3d> s1(cells, Eigen::Vector3d::Zero()), s2(cells, Eigen::Vector3d::Zero());
  Eigen::Vector3d g1 = Eigen::Vector3d::Zero(), g2 = Eigen::Vector3d::Zero();
  double gn = 0;
  for (const PreparedWalk* walk : walks) {
    if (walk->trace.waypoints.size() < 2) continue;
    if (m.floor_id.empty()) m.floor_id = walk->trace.floor_id;
    if (!walk->trace.floor_id.empty() && walk->trace.floor_id != m.floor_id) {
      throw InvalidArgument("walk '" + walk->trace.rec.source + "' is of floor " + walk->trace.floor_id +
                            ", the map's other walks of floor " + m.floor_id);
    }
    for (const auto& wp : walk->trace.waypoints) {
      if (!(wp.p.x() >= -1 && wp.p.y() >= -1 && wp.p.x() <= floor.width_m + 1 && wp.p.y() <= floor.height_m + 1)) {
        throw InvalidArgument("walk '" + walk->trace.rec.source + "': waypoint (" + std::to_string(wp.p.x()) + ", " +
                              std::to_string(wp.p.y()) + ") lies outside the floor (" + std::to_string(floor.width_m) +
                              " x " + std::to_string(floor.height_m) + " m)");
      }
    }
    ++m.walks;
    // Between two waypoints the walk's own dead-reckoned shape, fitted to both ends by a
    // similarity: the steps' timing and turns place the samples better than constant speed.
    const std::vector<Eigen::Vector2d> pdr = dead_reckon(*walk, Eigen::Vector2d::Zero(), 0.0, kDefaultWeinbergK);
    const auto& wp = walk->trace.waypoints;
    for (std::size_t i = 0; i < walk->field_t_ns.size(); ++i) {
      auto at = waypoint_position(wp, walk->field_t_ns[i]);
      if (!at) continue;
      if (settings.pdr_between_waypoints && !walk->steps.empty()) {
        const std::int64_t t = walk->field_t_ns[i];
        const auto it =
            std::upper_bound(wp.begin(), wp.end(), t, [](std::int64_t v, const io::Waypoint& p) { return v < p.t_ns; });
        if (it != wp.end() && it != wp.begin()) {
          const io::Waypoint& b = *it;
          const io::Waypoint& a = *(it - 1);
          const Eigen::Vector2d pa = track_at(walk->steps, pdr, Eigen::Vector2d::Zero(), a.t_ns);
          const Eigen::Vector2d pb = track_at(walk->steps, pdr, Eigen::Vector2d::Zero(), b.t_ns);
          const Eigen::Vector2d dp = pb - pa, dw = b.p - a.p;
          if (dp.norm() > 1.0 && dw.norm() > 1.0) {
            const double scale = dw.norm() / dp.norm();
            const double turn = std::atan2(dp.x() * dw.y() - dp.y() * dw.x(), dp.dot(dw));
            if (scale > 0.5 && scale < 2.0 && std::abs(turn) < std::numbers::pi / 4) {
              const Eigen::Rotation2Dd r(turn);
              at->p = a.p + scale * (r * (track_at(walk->steps, pdr, Eigen::Vector2d::Zero(), t) - pa));
            }
          }
        }
      }
      const double sigma = settings.position_sigma_m + settings.position_sigma_per_s * at->gap_s;
      if (sigma > settings.max_position_sigma_m) continue;
      const Eigen::Vector3d& f = walk->field_ut[i];
      ++m.samples;
      g1 += f;
      g2 += f.cwiseProduct(f);
      gn += 1;
      // Spread the sample over the cells within 2 sigma, Gaussian in distance.
      const double r = 2.0 * sigma;
      const int x0 = std::max(0, static_cast<int>((at->p.x() - r) / m.cell_m));
      const int x1 = std::min(m.nx - 1, static_cast<int>((at->p.x() + r) / m.cell_m));
      const int y0 = std::max(0, static_cast<int>((at->p.y() - r) / m.cell_m));
      const int y1 = std::min(m.ny - 1, static_cast<int>((at->p.y() + r) / m.cell_m));
      for (int iy = y0; iy <= y1; ++iy) {
        for (int ix = x0; ix <= x1; ++ix) {
          const Eigen::Vector2d c((ix + 0.5) * m.cell_m, (iy + 0.5) * m.cell_m);
          const double d2 = (c - at->p).squaredNorm();
          if (d2 > r * r) continue;
          const double k = std::exp(-0.5 * d2 / (sigma * sigma));
          const auto j = static_cast<std::size_t>(iy) * static_cast<std::size_t>(m.nx) + static_cast<std::size_t>(ix);
          w[j] += k;
          s1[j] += k * f;
          s2[j] += k * f.cwiseProduct(f);
        }
      }
    }
  }
  if (m.walks == 0) throw InvalidArgument("no walk with two or more waypoints: the magnetic map needs positions");
  m.floor_mean = g1 / gn;
  m.floor_var = (g2 / gn - m.floor_mean.cwiseProduct(m.floor_mean)).cwiseMax(1e-6);
  m.weight.assign(cells, 0.0f);
  m.mean.assign(cells, Eigen::Vector3f::Zero());
  m.var.assign(cells, Eigen::Vector3f::Zero());
  for (std::size_t j = 0; j < cells; ++j) {
    if (w[j] <= 0) continue;
    const Eigen::Vector3d mu = s1[j] / w[j];
    const Eigen::Vector3d var = (s2[j] / w[j] - mu.cwiseProduct(mu)).cwiseMax(0.0);
    m.weight[j] = static_cast<float>(w[j]);
    m.mean[j] = mu.cast<float>();
    m.var[j] = var.cast<float>();
  }
  const PdrCalibration cal = calibrate_pdr(walks);
  m.weinberg_k = cal.weinberg_k;
  m.heading_offset_rad = cal.heading_offset_rad;
  return m;
}

bool MagneticMap::has_data(Eigen::Vector2d p) const {
  const auto i = cell_index(p, width_m, height_m, cell_m, nx, ny);
  return i && weight[*i] >= static_cast<float>(min_weight);
}

MagneticMap::Query MagneticMap::at(Eigen::Vector2d p) const {
  Query q;
  q.mean = floor_mean;
  q.var = floor_var;
  const double gx = p.x() / cell_m - 0.5, gy = p.y() / cell_m - 0.5;
  if (!(gx > -1 && gy > -1 && gx < nx && gy < ny)) return q;
  const int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
  const double ux = gx - ix, uy = gy - iy;
  double sw = 0;
  Eigen::Vector3d mu = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  for (int dy = 0; dy <= 1; ++dy) {
    for (int dx = 0; dx <= 1; ++dx) {
      const int cx = ix + dx, cy = iy + dy;
      if (cx < 0 || cy < 0 || cx >= nx || cy >= ny) continue;
      const auto j = static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(cx);
      if (weight[j] < static_cast<float>(min_weight)) continue;
      const double b = (dx ? ux : 1 - ux) * (dy ? uy : 1 - uy);
      sw += b;
      mu += b * mean[j].cast<double>();
      // The cell's spread and the uncertainty of its mean (the floor's variance over its weight).
      v += b * (var[j].cast<double>() + floor_var / static_cast<double>(weight[j]));
    }
  }
  if (sw < 1e-9) return q;
  q.has_data = true;
  q.mean = mu / sw;
  q.var = v / sw;
  return q;
}

void MagneticMap::save(const fs::path& file) const {
  nlohmann::json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["floor_id"] = floor_id;
  j["width_m"] = width_m;
  j["height_m"] = height_m;
  j["cell_m"] = cell_m;
  j["nx"] = nx;
  j["ny"] = ny;
  j["walks"] = walks;
  j["samples"] = samples;
  j["weinberg_k"] = weinberg_k;
  j["heading_offset_deg"] = heading_offset_rad * 180.0 / std::numbers::pi;
  j["min_weight"] = min_weight;
  j["components"] = {"magnitude_ut", "horizontal_ut", "vertical_up_ut"};
  j["floor_mean"] = {floor_mean.x(), floor_mean.y(), floor_mean.z()};
  j["floor_var"] = {floor_var.x(), floor_var.y(), floor_var.z()};
  nlohmann::json cells = nlohmann::json::array();
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const auto k = static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(ix);
      if (weight[k] <= 0) continue;
      const auto r = [](float v) { return std::round(static_cast<double>(v) * 1000.0) / 1000.0; };
      cells.push_back({ix, iy, r(weight[k]), r(mean[k].x()), r(mean[k].y()), r(mean[k].z()), r(var[k].x()),
                       r(var[k].y()), r(var[k].z())});
    }
  }
  j["cells_columns"] = {"ix",
                        "iy",
                        "weight",
                        "mean_magnitude",
                        "mean_horizontal",
                        "mean_vertical",
                        "var_magnitude",
                        "var_horizontal",
                        "var_vertical"};
  j["cells"] = std::move(cells);
  write_json(file, j, -1);
}

MagneticMap MagneticMap::load(const fs::path& file) {
  const nlohmann::json j = read_json(file, "magnetic map");
  const std::string name = file.string();
  const auto num = [&](const char* key, double lo, double hi) {
    if (!j.contains(key) || !j[key].is_number()) throw ParseError(name, 0, key, "missing or not a number");
    const double v = j[key].get<double>();
    if (!(v >= lo && v <= hi)) {
      throw ParseError(name, 0, key,
                       std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v;
  };
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat) {
    throw ParseError(name, 0, "format",
                     std::string("not a nav4d magnetic map (expected \"format\": \"") + kFormat + "\")");
  }
  if (num("version", 0, 1e9) != kVersion) {
    throw ParseError(name, 0, "version",
                     "version " + j["version"].dump() + " where " + std::to_string(kVersion) + " is read");
  }
  MagneticMap m;
  m.floor_id = j.value("floor_id", std::string());
  m.width_m = num("width_m", 1e-3, 1e5);
  m.height_m = num("height_m", 1e-3, 1e5);
  m.cell_m = num("cell_m", 0.1, 10);
  m.nx = static_cast<int>(num("nx", 1, 1e6));
  m.ny = static_cast<int>(num("ny", 1, 1e6));
  if (m.nx != static_cast<int>(std::ceil(m.width_m / m.cell_m)) ||
      m.ny != static_cast<int>(std::ceil(m.height_m / m.cell_m))) {
    throw ParseError(name, 0, "nx",
                     "the grid (" + std::to_string(m.nx) + " x " + std::to_string(m.ny) +
                         ") does not match width_m / cell_m and height_m / cell_m");
  }
  m.walks = static_cast<std::size_t>(num("walks", 0, 1e9));
  m.samples = static_cast<std::size_t>(num("samples", 0, 1e15));
  m.weinberg_k = num("weinberg_k", 0.05, 5);
  m.heading_offset_rad = num("heading_offset_deg", -360, 360) * std::numbers::pi / 180.0;
  m.min_weight = num("min_weight", 0, 1e6);
  const auto vec3 = [&](const char* key, double lo) {
    if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3) throw ParseError(name, 0, key, "needs 3 numbers");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      const auto& e = j[key][static_cast<std::size_t>(i)];
      if (!e.is_number() || !std::isfinite(e.get<double>()) || e.get<double>() < lo) {
        throw ParseError(name, 0, key,
                         "component " + std::to_string(i) + " is not a finite number >= " + std::to_string(lo));
      }
      v[i] = e.get<double>();
    }
    return v;
  };
  m.floor_mean = vec3("floor_mean", -1e4);
  m.floor_var = vec3("floor_var", 1e-9);
  const auto cells = static_cast<std::size_t>(m.nx) * static_cast<std::size_t>(m.ny);
  m.weight.assign(cells, 0.0f);
  m.mean.assign(cells, Eigen::Vector3f::Zero());
  m.var.assign(cells, Eigen::Vector3f::Zero());
  if (!j.contains("cells") || !j["cells"].is_array()) throw ParseError(name, 0, "cells", "missing or not an array");
  std::size_t n = 0;
  for (const auto& c : j["cells"]) {
    const std::string field = "cells[" + std::to_string(n++) + "]";
    if (!c.is_array() || c.size() != 9) throw ParseError(name, 0, field, "needs 9 numbers (see cells_columns)");
    for (const auto& e : c) {
      if (!e.is_number() || !std::isfinite(e.get<double>()))
        throw ParseError(name, 0, field, "holds a value that is not a finite number");
    }
    const double ix = c[0].get<double>(), iy = c[1].get<double>();
    if (!(ix >= 0 && iy >= 0 && ix < m.nx && iy < m.ny) || ix != std::floor(ix) || iy != std::floor(iy)) {
      throw ParseError(name, 0, field, "cell index (" + c[0].dump() + ", " + c[1].dump() + ") is outside the grid");
    }
    const auto k = static_cast<std::size_t>(iy) * static_cast<std::size_t>(m.nx) + static_cast<std::size_t>(ix);
    if (c[2].get<double>() < 0 || c[6].get<double>() < 0 || c[7].get<double>() < 0 || c[8].get<double>() < 0) {
      throw ParseError(name, 0, field, "a weight or variance is negative");
    }
    m.weight[k] = c[2].get<float>();
    m.mean[k] = Eigen::Vector3f(c[3].get<float>(), c[4].get<float>(), c[5].get<float>());
    m.var[k] = Eigen::Vector3f(c[6].get<float>(), c[7].get<float>(), c[8].get<float>());
  }
  return m;
}

}  // namespace nav4d::indoor
