/// @file
/// @brief Scenario files, ROS maps and random scenarios.
#include "nav4d/planning/scenario.hpp"
#include "nav4d/core/json_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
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

namespace {
/// What an obstacle must be on its own; errors name `file` and the obstacle's field `f` there.
void check_obstacle(const MovingObstacle& o, const std::string& file, const std::string& f) {
  const auto field = [&](const std::string& sub) { return file + ": field '" + f + sub + "'"; };
  if (!(o.radius >= 0)) throw InvalidArgument(field(".radius") + " = " + fmt_num(o.radius) + " must be >= 0");
  if (o.waypoints.empty()) throw InvalidArgument(field(".waypoints") + " is empty");
  for (const auto& w : o.waypoints) {
    if (!w.allFinite()) throw InvalidArgument(field(".waypoints") + " holds a non-finite number");
  }
  for (std::size_t k = 1; k < o.waypoints.size(); ++k) {
    if (!(o.waypoints[k](0) > o.waypoints[k - 1](0))) {
      throw InvalidArgument(field(".waypoints[" + std::to_string(k) + "]") + ": t = " + fmt_num(o.waypoints[k](0)) +
                            " is not after the previous waypoint's t = " + fmt_num(o.waypoints[k - 1](0)));
    }
  }
}
}  // namespace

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
  std::map<std::string, std::size_t> ids;  // id -> index of the obstacle that has it
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const auto& o = obstacles[i];
    const std::string f = "obstacles[" + std::to_string(i) + "]";
    check_obstacle(o, source.empty() ? std::string("scenario") : source, f);
    const double d = (o.position(start_time) - start).norm();
    if (d < o.radius + robot.radius) {
      throw InvalidArgument(where(*this, f) + " ('" + o.id + "') covers the start at start_time " +
                            fmt_num(start_time) + " s");
    }
    if (o.id.empty()) continue;  // unnamed (built in code): plan.json names it by its index
    const auto [first, fresh] = ids.emplace(o.id, i);
    if (!fresh) {
      throw InvalidArgument(where(*this, f) + ": id '" + o.id + "' is already the id of obstacles[" +
                            std::to_string(first->second) +
                            "] (ids name the obstacles in plan.json: give each its own)");
    }
  }
}

namespace {
/// Runs a check of values read from a file: its InvalidArgument becomes a DataError (the value
/// came from a file, not from a caller); SuperluminalError (v >= c) stays its own kind.
template <typename Check>
void as_data(Check&& check) {
  try {
    check();
  } catch (const SuperluminalError&) {
    throw;
  } catch (const InvalidArgument& e) {
    throw DataError(e.what());
  }
}
}  // namespace

void validate_read(const Scenario& s) {
  as_data([&] { s.validate(); });
}

namespace {

/// One JSON object of a scenario file, read field by field: every error names the file, the
/// field's path (`obstacles[2].radius`), the value found and what was expected; a field the
/// format does not know is an error (a misspelt key would otherwise leave its default in force).
class Fields {
 public:
  Fields(const json& j, std::string file, std::string path, std::initializer_list<const char*> known,
         bool strict = true)
      : j_(j), file_(std::move(file)), path_(std::move(path)) {
    if (!j.is_object()) fail("", "is " + shown(j) + ": expected an object {...}");
    if (!strict) return;
    for (const auto& item : j.items()) {
      const std::string& key = item.key();  // (a named variable: clang 14 cannot capture a binding)
      if (key == "comment") continue;
      if (std::none_of(known.begin(), known.end(), [&](const char* k) { return key == k; })) {
        std::string list;
        for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
        fail(key, "unknown field (known here: " + list + ", comment)");
      }
    }
  }
  [[nodiscard]] bool has(const char* key) const { return j_.contains(key); }
  [[nodiscard]] std::string path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw ParseError(file_, 0, key.empty() ? path_ : path(key), message);
  }
  /// The raw value of a required field.
  [[nodiscard]] const json& at(const char* key, const char* expected) const {
    if (!j_.contains(key)) fail(key, std::string("missing: expected ") + expected);
    return j_.at(key);
  }
  [[nodiscard]] double number(const char* key, const char* unit) const {
    const json& v = at(key, (std::string("a number in ") + unit).c_str());
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      fail(key, "is " + shown(v) + ": expected a number in " + unit);
    }
    return v.get<double>();
  }
  [[nodiscard]] double number(const char* key, double fallback, const char* unit) const {
    return has(key) ? number(key, unit) : fallback;
  }
  [[nodiscard]] std::string text(const char* key, const std::string& fallback) const {
    if (!has(key)) return fallback;
    const json& v = j_.at(key);
    if (!v.is_string()) fail(key, "is " + shown(v) + ": expected a string");
    return v.get<std::string>();
  }
  /// A point or vector [x, y] of two numbers.
  [[nodiscard]] Eigen::Vector2d xy(const char* key, const char* unit) const {
    const std::string expected = std::string("[x, y] in ") + unit;
    const json& v = at(key, expected.c_str());
    if (!v.is_array() || v.size() != 2 || !finite_number(v[0]) || !finite_number(v[1])) {
      fail(key, "is " + shown(v) + ": expected " + expected);
    }
    return {v[0].get<double>(), v[1].get<double>()};
  }
  /// An array (of anything: the caller reads its entries).
  [[nodiscard]] const json& array(const char* key, const char* of) const {
    const json& v = at(key, (std::string("an array of ") + of).c_str());
    if (!v.is_array()) fail(key, "is " + shown(v) + ": expected an array of " + of);
    return v;
  }
  static bool finite_number(const json& v) { return v.is_number() && std::isfinite(v.get<double>()); }
  /// A value as the error shows it: its JSON text, shortened.
  static std::string shown(const json& v) {
    std::string t = v.dump();
    if (t.size() > 60) t = t.substr(0, 57) + "...";
    return t;
  }

 private:
  const json& j_;
  std::string file_;
  std::string path_;
};

GridMap parse_inline_grid(const Fields& m) {
  GridMap g;
  const json& rows = m.array("grid", "strings, one per row, the first the top row");
  if (rows.empty()) m.fail("grid", "is empty: expected at least one row");
  g.resolution = m.number("resolution", 0.1, "m per cell");
  if (!(g.resolution > 0)) m.fail("resolution", "is " + fmt_num(g.resolution) + ": expected a number > 0 (m per cell)");
  if (m.has("origin")) g.origin = m.xy("origin", "m (the lower-left corner of the grid)");
  g.height = static_cast<int>(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::string field = "grid[" + std::to_string(r) + "]";
    if (!rows[r].is_string()) m.fail(field, "is " + Fields::shown(rows[r]) + ": expected a string of '.' and '#'");
    const std::string& row = rows[r].get_ref<const std::string&>();
    if (r == 0) {
      g.width = static_cast<int>(row.size());
      if (g.width == 0) m.fail(field, "is empty: expected at least one cell");
      g.occupied.assign(static_cast<std::size_t>(g.width) * rows.size(), 0);
    }
    if (static_cast<int>(row.size()) != g.width) {
      m.fail(field, "has " + std::to_string(row.size()) + " cells, expected " + std::to_string(g.width) +
                        " (as the first row)");
    }
    const int iy = g.height - 1 - static_cast<int>(r);  // first string is the top row, as in an image
    for (int ix = 0; ix < g.width; ++ix) {
      const char c = row[static_cast<std::size_t>(ix)];
      if (c != '.' && c != '#') {
        m.fail(field,
               std::string("cell ") + std::to_string(ix) + " is '" + c + "': expected '.' (free) or '#' (occupied)");
      }
      g.occupied[static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.width) + static_cast<std::size_t>(ix)] =
          c == '#';
    }
  }
  return g;
}

/// The entries of an "obstacles" array.
std::vector<MovingObstacle> parse_obstacles(const json& list, const std::string& file, std::size_t first_id) {
  std::vector<MovingObstacle> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = "obstacles[" + std::to_string(i) + "]";
    const Fields o(list[i], file, path, {"id", "radius", "waypoints"});
    MovingObstacle mo;
    mo.id = o.text("id", "obstacle" + std::to_string(first_id + i));
    mo.radius = o.number("radius", "m");
    const json& ws = o.array("waypoints", "[t, x, y] in s, m, m");
    for (std::size_t k = 0; k < ws.size(); ++k) {
      const json& w = ws[k];
      if (!w.is_array() || w.size() != 3 || !Fields::finite_number(w[0]) || !Fields::finite_number(w[1]) ||
          !Fields::finite_number(w[2])) {
        o.fail("waypoints[" + std::to_string(k) + "]", "is " + Fields::shown(w) + ": expected [t, x, y] in s, m, m");
      }
      mo.waypoints.emplace_back(w[0].get<double>(), w[1].get<double>(), w[2].get<double>());
    }
    out.push_back(std::move(mo));
  }
  return out;
}

/// A scenario from its JSON document; `f` names it in messages, `base_dir` resolves map paths.
Scenario scenario_from_json(const json& j, const std::string& f, const fs::path& base_dir) {
  Scenario s;
  s.source = f;
  const Fields top(j, f, "",
                   {"map", "robot", "start", "goal", "start_time", "start_velocity", "horizon_s", "safety_distance",
                    "objective", "idle_weight", "c", "obstacles"});
  const Fields m(top.at("map", "an object: {\"yaml\": file} or an inline grid"), f, "map",
                 {"yaml", "resolution", "origin", "grid"});
  if (m.has("yaml")) {
    if (m.has("grid")) m.fail("", "has both \"yaml\" and \"grid\": expected one of them");
    fs::path y = m.text("yaml", "");
    if (y.is_relative()) y = base_dir / y;
    s.map = read_ros_map(y);
  } else {
    s.map = parse_inline_grid(m);
  }
  if (top.has("robot")) {
    const Fields r(j.at("robot"), f, "robot", {"radius", "max_speed", "max_accel"});
    s.robot.radius = r.number("radius", s.robot.radius, "m");
    s.robot.max_speed = r.number("max_speed", s.robot.max_speed, "m/s");
    s.robot.max_accel = r.number("max_accel", s.robot.max_accel, "m/s^2");
  }
  s.start = top.xy("start", "m");
  s.goal = top.xy("goal", "m");
  s.start_time = top.number("start_time", 0.0, "s");
  if (top.has("start_velocity")) s.start_velocity = top.xy("start_velocity", "m/s");
  s.horizon_s = top.number("horizon_s", s.horizon_s, "s");
  s.safety_m = top.number("safety_distance", s.safety_m, "m");
  s.idle_weight = top.number("idle_weight", s.idle_weight, "m per s");
  s.c = top.number("c", s.c, "m/s");
  const std::string obj = top.text("objective", "time");
  if (const auto o = value_of(kObjectiveNames, obj))
    s.objective = *o;
  else
    top.fail("objective", "is \"" + obj + "\": expected \"time\" or \"energy\"");
  if (top.has("obstacles")) {
    s.obstacles = parse_obstacles(top.array("obstacles", "obstacles {\"id\", \"radius\", \"waypoints\"}"), f, 0);
  }
  validate_read(s);
  return s;
}

}  // namespace

Scenario read_scenario(const fs::path& file) {
  return scenario_from_json(read_json(file, "scenario"), file.string(), file.parent_path());
}

Scenario parse_scenario(std::string_view json_text, const std::string& source, const fs::path& base_dir) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {  // a syntax error, or a number out of range
    throw ParseError(source, 0, "", std::string("invalid JSON: ") + e.what());
  }
  return scenario_from_json(j, source, base_dir);
}

std::vector<MovingObstacle> read_obstacles(const fs::path& file, std::size_t first_id) {
  const json j = read_json(file, "obstacles file");
  // Any object with an "obstacles" array: perception's obstacles.json, another scenario file.
  const Fields top(j, file.string(), "", {}, /*strict=*/false);
  auto obstacles =
      parse_obstacles(top.array("obstacles", "obstacles {\"id\", \"radius\", \"waypoints\"}"), file.string(), first_id);
  // What each must be on its own, named in this file (the rest after the merge: validate_read).
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    as_data([&] { check_obstacle(obstacles[i], file.string(), "obstacles[" + std::to_string(i) + "]"); });
  }
  return obstacles;
}

void write_obstacles(const fs::path& file, const std::vector<MovingObstacle>& obstacles, double c,
                     const std::string& comment) {
  json obs = json::array();
  for (const auto& o : obstacles) {
    json w = json::array();
    for (const auto& p : o.waypoints) w.push_back({p(0), p(1), p(2)});
    obs.push_back({{"id", o.id}, {"radius", o.radius}, {"waypoints", w}});
  }
  const json j = {{"comment", comment}, {"c", c}, {"obstacles", obs}};
  write_json(file, j);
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
      {"objective", name_of(kObjectiveNames, s.objective)},
      {"idle_weight", s.idle_weight},
      {"c", s.c},
      {"obstacles", obs}};
  write_json(file, j, 1);
}

Scenario random_scenario(const RandomScenarioSettings& rs) {
  if (rs.size < 16 || rs.obstacles < 0 || !(rs.resolution > 0) || !(rs.horizon_s > 0)) {
    throw InvalidArgument("random scenario: size must be >= 16, obstacles >= 0, resolution and horizon > 0");
  }
  // Checked before allocating: the planner's lattice world keeps about 30 bytes per cell.
  if (rs.size > 8192) {
    throw InvalidArgument("random scenario: size = " + std::to_string(rs.size) +
                          " cells per side must be <= 8192 (67 M cells, about 2 GB for the planner)");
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
