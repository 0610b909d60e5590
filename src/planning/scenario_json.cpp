/// @file
/// @brief Scenario and obstacles files (JSON): reading them field by field (inline grids,
/// obstacles lists) and writing them.
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/json_file.hpp"
#include "nav4d/planning/scenario.hpp"
#include "scenario_checks.hpp"

namespace nav4d::planning {
namespace fs = std::filesystem;
using detail::as_data;
using detail::check_obstacle;
using nlohmann::json;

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

namespace {
/// An "obstacles" array as read_obstacles and read_scenario read it.
json obstacles_json(const std::vector<MovingObstacle>& obstacles) {
  json obs = json::array();
  for (const auto& o : obstacles) {
    json w = json::array();
    for (const auto& p : o.waypoints) w.push_back({p(0), p(1), p(2)});
    obs.push_back({{"id", o.id}, {"radius", o.radius}, {"waypoints", w}});
  }
  return obs;
}
}  // namespace

void write_obstacles(const fs::path& file, const std::vector<MovingObstacle>& obstacles, double c,
                     const std::string& comment) {
  const json j = {{"comment", comment}, {"c", c}, {"obstacles", obstacles_json(obstacles)}};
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
      {"obstacles", obstacles_json(s.obstacles)}};
  write_json(file, j, 1);
}

}  // namespace nav4d::planning
