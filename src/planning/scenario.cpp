/// @file
/// @brief Scenario files, ROS maps and random scenarios.
#include "nav4d/planning/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"

namespace nav4d::planning {
namespace fs = std::filesystem;
using nlohmann::json;

std::optional<Eigen::Vector2i> GridMap::cell_of(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d q = (p - origin) / resolution;
  const int ix = static_cast<int>(std::floor(q.x()));
  const int iy = static_cast<int>(std::floor(q.y()));
  if (!inside(ix, iy)) return std::nullopt;
  return Eigen::Vector2i(ix, iy);
}

Eigen::Vector2d MovingObstacle::position(double t) const {
  if (waypoints.empty()) return Eigen::Vector2d::Zero();
  if (t <= waypoints.front()(0)) return waypoints.front().tail<2>();
  if (t >= waypoints.back()(0)) return waypoints.back().tail<2>();
  const auto it = std::upper_bound(waypoints.begin(), waypoints.end(), t,
                                   [](double v, const Eigen::Vector3d& w) { return v < w(0); });
  const Eigen::Vector3d& b = *it;
  const Eigen::Vector3d& a = *(it - 1);
  const double u = (t - a(0)) / (b(0) - a(0));
  return (a.tail<2>() + u * (b.tail<2>() - a.tail<2>())).eval();
}

Eigen::Vector2d MovingObstacle::velocity(double t) const {
  if (waypoints.size() < 2 || t < waypoints.front()(0) || t >= waypoints.back()(0)) return Eigen::Vector2d::Zero();
  const auto it = std::upper_bound(waypoints.begin(), waypoints.end(), t,
                                   [](double v, const Eigen::Vector3d& w) { return v < w(0); });
  const Eigen::Vector3d& b = *it;
  const Eigen::Vector3d& a = *(it - 1);
  return ((b.tail<2>() - a.tail<2>()) / (b(0) - a(0))).eval();
}

namespace {

std::string where(const Scenario& s, const std::string& field) {
  return (s.source.empty() ? std::string("scenario") : s.source) + ": field '" + field + "'";
}

std::string fmt_point(const Eigen::Vector2d& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}

/// Distance from a point to the nearest occupied cell's square (capped at `cap`).
double static_distance(const GridMap& m, const Eigen::Vector2d& p, double cap) {
  const int r = static_cast<int>(std::ceil(cap / m.resolution)) + 1;
  const Eigen::Vector2d q = (p - m.origin) / m.resolution;
  const int cx = static_cast<int>(std::floor(q.x())), cy = static_cast<int>(std::floor(q.y()));
  double best = cap;
  for (int iy = cy - r; iy <= cy + r; ++iy) {
    for (int ix = cx - r; ix <= cx + r; ++ix) {
      if (!m.inside(ix, iy) || !m.occ(ix, iy)) continue;
      best = std::min(best, m.distance_to_cell(p, ix, iy));
    }
  }
  return best;
}

GridMap parse_inline_grid(const json& j, const std::string& file) {
  GridMap m;
  const auto& rows = j.at("grid");
  if (!rows.is_array() || rows.empty()) throw ParseError(file, 0, "map.grid", "expected a non-empty array of strings");
  m.height = static_cast<int>(rows.size());
  m.width = static_cast<int>(rows[0].get<std::string>().size());
  m.resolution = j.value("resolution", 0.1);
  if (j.contains("origin")) m.origin = {j["origin"].at(0).get<double>(), j["origin"].at(1).get<double>()};
  if (!(m.resolution > 0)) throw ParseError(file, 0, "map.resolution", "must be > 0");
  m.occupied.assign(static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height), 0);
  for (int r = 0; r < m.height; ++r) {
    const std::string row = rows[static_cast<std::size_t>(r)].get<std::string>();
    if (static_cast<int>(row.size()) != m.width) {
      throw ParseError(file, 0, "map.grid[" + std::to_string(r) + "]",
                       "has " + std::to_string(row.size()) + " cells, expected " + std::to_string(m.width));
    }
    const int iy = m.height - 1 - r;  // first string is the top row, as in an image
    for (int ix = 0; ix < m.width; ++ix) {
      const char c = row[static_cast<std::size_t>(ix)];
      if (c != '.' && c != '#') {
        throw ParseError(file, 0, "map.grid[" + std::to_string(r) + "]",
                         std::string("cell '") + c + "' is neither '.' (free) nor '#' (occupied)");
      }
      m.occupied[static_cast<std::size_t>(iy) * static_cast<std::size_t>(m.width) + static_cast<std::size_t>(ix)] =
          c == '#';
    }
  }
  return m;
}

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

void Scenario::validate() const {
  if (map.width <= 0 || map.height <= 0 ||
      map.occupied.size() != static_cast<std::size_t>(map.width) * static_cast<std::size_t>(map.height)) {
    throw InvalidArgument(where(*this, "map") + ": the map is empty");
  }
  if (!(robot.radius >= 0))
    throw InvalidArgument(where(*this, "robot.radius") + " = " + fmt_num(robot.radius) + " must be >= 0");
  if (!(robot.max_speed > 0))
    throw InvalidArgument(where(*this, "robot.max_speed") + " = " + fmt_num(robot.max_speed) + " must be > 0");
  if (!(robot.max_accel > 0))
    throw InvalidArgument(where(*this, "robot.max_accel") + " = " + fmt_num(robot.max_accel) + " must be > 0");
  if (!(safety_m >= 0))
    throw InvalidArgument(where(*this, "safety_distance") + " = " + fmt_num(safety_m) + " must be >= 0");
  if (!(horizon_s > 0)) throw InvalidArgument(where(*this, "horizon_s") + " must be > 0");
  if (!(idle_weight >= 0)) throw InvalidArgument(where(*this, "idle_weight") + " must be >= 0");
  if (!(c > 0)) throw InvalidArgument(where(*this, "c") + " must be > 0");
  if (robot.max_speed >= c) {
    throw SuperluminalError(where(*this, "robot.max_speed") + " = " + fmt_num(robot.max_speed) +
                                " m/s reaches c = " + fmt_num(c) + " m/s: zeta = c t needs v < c (set a larger \"c\")",
                            robot.max_speed, c);
  }
  if (!start_velocity.allFinite() || start_velocity.norm() > robot.max_speed) {
    throw InvalidArgument(where(*this, "start_velocity") + " " + fmt_point(start_velocity) +
                          " m/s must be finite and no faster than robot.max_speed = " + fmt_num(robot.max_speed) +
                          " m/s");
  }
  const double clear = robot.radius + safety_m;
  for (const auto& [name, p] : {std::pair{"start", start}, std::pair{"goal", goal}}) {
    if (!map.cell_of(p)) throw InvalidArgument(where(*this, name) + " " + fmt_point(p) + " is off the map");
    if (static_distance(map, p, clear + 1.0) < clear) {
      throw InvalidArgument(where(*this, name) + " " + fmt_point(p) +
                            " is in collision with the static map (closer than robot radius + safety distance = " +
                            fmt_num(clear, 3) + " m)");
    }
  }
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const auto& o = obstacles[i];
    const std::string f = "obstacles[" + std::to_string(i) + "]";
    if (!(o.radius >= 0))
      throw InvalidArgument(where(*this, f + ".radius") + " = " + fmt_num(o.radius) + " must be >= 0");
    if (o.waypoints.empty()) throw InvalidArgument(where(*this, f + ".waypoints") + " is empty");
    for (std::size_t k = 1; k < o.waypoints.size(); ++k) {
      if (!(o.waypoints[k](0) > o.waypoints[k - 1](0))) {
        throw InvalidArgument(where(*this, f + ".waypoints[" + std::to_string(k) + "]") +
                              ": t = " + fmt_num(o.waypoints[k](0)) +
                              " is not after the previous waypoint's t = " + fmt_num(o.waypoints[k - 1](0)));
      }
    }
    for (const auto& w : o.waypoints) {
      if (!w.allFinite()) throw InvalidArgument(where(*this, f + ".waypoints") + " holds a non-finite number");
    }
    const double d = (o.position(start_time) - start).norm();
    if (d < o.radius + robot.radius) {
      throw InvalidArgument(where(*this, f) + " ('" + o.id + "') covers the start at start_time " +
                            fmt_num(start_time) + " s");
    }
  }
}

namespace {
/// A point or vector field [x, y] of two numbers, or a ParseError naming it.
Eigen::Vector2d read_xy(const json& j, const char* field, const std::string& file, const char* unit) {
  if (!j.contains(field)) throw ParseError(file, 0, field, "missing: expected [x, y] in " + std::string(unit));
  const json& v = j[field];
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    throw ParseError(file, 0, field, "is " + v.dump() + ": expected [x, y] in " + std::string(unit));
  }
  return {v[0].get<double>(), v[1].get<double>()};
}
}  // namespace

Scenario read_scenario(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError("cannot open scenario '" + file.string() + "'");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw ParseError(file.string(), 0, "", std::string("invalid JSON: ") + e.what());
  }
  Scenario s;
  s.source = file.string();
  const std::string f = file.string();
  try {
    const auto& m = j.at("map");
    if (m.contains("yaml")) {
      fs::path y = m["yaml"].get<std::string>();
      if (y.is_relative()) y = file.parent_path() / y;
      s.map = read_ros_map(y);
    } else {
      s.map = parse_inline_grid(m, f);
    }
    if (j.contains("robot")) {
      const auto& r = j["robot"];
      s.robot.radius = r.value("radius", s.robot.radius);
      s.robot.max_speed = r.value("max_speed", s.robot.max_speed);
      s.robot.max_accel = r.value("max_accel", s.robot.max_accel);
    }
    s.start = read_xy(j, "start", f, "m");
    s.goal = read_xy(j, "goal", f, "m");
    s.start_time = j.value("start_time", 0.0);
    if (j.contains("start_velocity")) s.start_velocity = read_xy(j, "start_velocity", f, "m/s");
    s.horizon_s = j.value("horizon_s", s.horizon_s);
    s.safety_m = j.value("safety_distance", s.safety_m);
    s.idle_weight = j.value("idle_weight", s.idle_weight);
    s.c = j.value("c", s.c);
    const std::string obj = j.value("objective", std::string("time"));
    if (obj == "time")
      s.objective = Objective::kTime;
    else if (obj == "energy")
      s.objective = Objective::kEnergy;
    else
      throw ParseError(f, 0, "objective", "'" + obj + "' is neither \"time\" nor \"energy\"");
    if (j.contains("obstacles")) {
      std::size_t i = 0;
      for (const auto& o : j["obstacles"]) {
        MovingObstacle mo;
        mo.id = o.value("id", "obstacle" + std::to_string(i));
        mo.radius = o.at("radius").get<double>();
        for (const auto& w : o.at("waypoints")) {
          if (!w.is_array() || w.size() != 3) {
            throw ParseError(f, 0, "obstacles[" + std::to_string(i) + "].waypoints", "each waypoint must be [t, x, y]");
          }
          mo.waypoints.emplace_back(w[0].get<double>(), w[1].get<double>(), w[2].get<double>());
        }
        s.obstacles.push_back(std::move(mo));
        ++i;
      }
    }
  } catch (const json::exception& e) {
    throw ParseError(f, 0, "", std::string("missing or mistyped field: ") + e.what());
  }
  s.validate();
  return s;
}

void write_scenario(const fs::path& file, const Scenario& s) {
  json rows = json::array();
  for (int r = 0; r < s.map.height; ++r) {
    std::string row(static_cast<std::size_t>(s.map.width), '.');
    const int iy = s.map.height - 1 - r;
    for (int ix = 0; ix < s.map.width; ++ix) {
      if (s.map.occ(ix, iy)) row[static_cast<std::size_t>(ix)] = '#';
    }
    rows.push_back(row);
  }
  json obs = json::array();
  for (const auto& o : s.obstacles) {
    json w = json::array();
    for (const auto& p : o.waypoints) w.push_back({p(0), p(1), p(2)});
    obs.push_back({{"id", o.id}, {"radius", o.radius}, {"waypoints", w}});
  }
  const json j = {
      {"map", {{"resolution", s.map.resolution}, {"origin", {s.map.origin.x(), s.map.origin.y()}}, {"grid", rows}}},
      {"robot", {{"radius", s.robot.radius}, {"max_speed", s.robot.max_speed}, {"max_accel", s.robot.max_accel}}},
      {"start", {s.start.x(), s.start.y()}},
      {"goal", {s.goal.x(), s.goal.y()}},
      {"start_time", s.start_time},
      {"start_velocity", {s.start_velocity.x(), s.start_velocity.y()}},
      {"horizon_s", s.horizon_s},
      {"safety_distance", s.safety_m},
      {"objective", s.objective == Objective::kTime ? "time" : "energy"},
      {"idle_weight", s.idle_weight},
      {"c", s.c},
      {"obstacles", obs}};
  write_file_atomically(file, [&](std::ostream& os) { os << j.dump(1) << '\n'; });
}

Scenario random_scenario(const RandomScenarioSettings& rs) {
  if (rs.size < 16 || rs.obstacles < 0 || !(rs.resolution > 0) || !(rs.horizon_s > 0)) {
    throw InvalidArgument("random scenario: size must be >= 16, obstacles >= 0, resolution and horizon > 0");
  }
  std::mt19937_64 rng(rs.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Scenario s;
  s.source = "random scenario (seed " + std::to_string(rs.seed) + ")";
  s.map.width = s.map.height = rs.size;
  s.map.resolution = rs.resolution;
  s.map.occupied.assign(static_cast<std::size_t>(rs.size) * static_cast<std::size_t>(rs.size), 0);
  const double side = rs.size * rs.resolution;
  s.start = Eigen::Vector2d(0.06, 0.06) * side;
  s.goal = Eigen::Vector2d(0.94, 0.94) * side;
  s.horizon_s = rs.horizon_s;
  // Static rectangles, kept away from start and goal.
  const double target = rs.static_fill * rs.size * rs.size;
  double filled = 0;
  for (int tries = 0; filled < target && tries < 10000; ++tries) {
    const int w = 3 + static_cast<int>(u01(rng) * rs.size / 12.0), h = 3 + static_cast<int>(u01(rng) * rs.size / 12.0);
    const int x0 = static_cast<int>(u01(rng) * (rs.size - w)), y0 = static_cast<int>(u01(rng) * (rs.size - h));
    const Eigen::Vector2d c = s.map.center(x0 + w / 2, y0 + h / 2);
    if ((c - s.start).norm() < 0.12 * side || (c - s.goal).norm() < 0.12 * side) continue;
    for (int iy = y0; iy < y0 + h; ++iy) {
      for (int ix = x0; ix < x0 + w; ++ix) {
        auto& cell = s.map.occupied[static_cast<std::size_t>(iy) * static_cast<std::size_t>(rs.size) +
                                    static_cast<std::size_t>(ix)];
        if (!cell) filled += 1;
        cell = 1;
      }
    }
  }
  // Moving obstacles: random walks through the map at 0.2..0.8 m/s, waypoints every few metres.
  for (int i = 0; i < rs.obstacles; ++i) {
    MovingObstacle o;
    o.id = std::to_string(i);
    o.id.insert(0, 1, 'o');
    o.radius = 0.2 + 0.2 * u01(rng);
    Eigen::Vector2d p;
    do {
      p = Eigen::Vector2d(u01(rng), u01(rng)) * side;
    } while ((p - s.start).norm() < 2.0);
    double t = 0;
    o.waypoints.emplace_back(t, p.x(), p.y());
    const double speed = 0.2 + 0.6 * u01(rng);
    while (t < rs.horizon_s) {
      const Eigen::Vector2d q = Eigen::Vector2d(u01(rng), u01(rng)) * side;
      t += std::max(0.5, (q - p).norm() / speed);
      p = q;
      o.waypoints.emplace_back(t, p.x(), p.y());
    }
    s.obstacles.push_back(std::move(o));
  }
  return s;
}

}  // namespace nav4d::planning
