/// @file
/// @brief Leave-one-out evaluation of the magnetic map.
#include "nav4d/indoor/evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numbers>

#include "nav4d/core/error.hpp"

namespace nav4d::indoor {
namespace fs = std::filesystem;

LeaveOneOut leave_one_out(const fs::path& floor_dir, const LeaveOneOutSettings& settings) {
  settings.localise.validate();
  settings.map.validate();
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  const io::FloorInfo floor = io::read_floor_info(floor_dir);
  std::optional<FloorMask> mask;
  if (!floor.image.empty()) mask = floor_mask(floor);
  std::vector<fs::path> files;
  if (fs::is_directory(floor_dir / "path_data_files")) {
    for (const auto& e : fs::directory_iterator(floor_dir / "path_data_files")) {
      if (e.is_regular_file() && e.path().extension() == ".txt") files.push_back(e.path());
    }
  }
  if (files.empty()) throw IoError("floor folder '" + floor_dir.string() + "' has no traces in path_data_files/");
  std::sort(files.begin(), files.end());
  LeaveOneOut r;
  r.floor = floor_dir.string();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<PreparedWalk> walks;
  walks.reserve(files.size());
  for (const auto& f : files) walks.push_back(prepare_walk(io::read_indoor_trace(f), {}));
  const auto t1 = std::chrono::steady_clock::now();
  r.walks_read = walks.size();
  std::vector<const PreparedWalk*> all;
  for (const auto& w : walks) all.push_back(&w);
  (void)build_magnetic_map(all, floor, settings.map);
  r.prepare_ms = ms(t0, t1);
  r.map_ms = ms(t1, std::chrono::steady_clock::now());
  double loc_ms = 0, loc_s = 0;
  for (std::size_t i = 0; i < walks.size(); ++i) {
    const PreparedWalk& w = walks[i];
    const auto& wp = w.trace.waypoints;
    if (wp.size() < 2) continue;
    const double dur = static_cast<double>(wp.back().t_ns - wp.front().t_ns) * 1e-9;
    if (dur < settings.min_duration_s || dur >= settings.max_duration_s) continue;
    std::vector<const PreparedWalk*> others;
    for (std::size_t j = 0; j < walks.size(); ++j) {
      if (j != i) others.push_back(&walks[j]);
    }
    const MagneticMap map = build_magnetic_map(others, floor, settings.map);
    const IndoorStart start{wp.front().p, wp.front().t_ns, "first waypoint"};
    const auto ta = std::chrono::steady_clock::now();
    const IndoorTrack track = localise(w, map, mask ? &*mask : nullptr, start, settings.localise);
    loc_ms += ms(ta, std::chrono::steady_clock::now());
    loc_s += dur;
    const auto pdr = dead_reckon(w, start.p, map.heading_offset_rad, map.weinberg_k);
    const auto em = waypoint_errors(w, settings.localise.smooth ? track.smoothed : track.at_steps, start);
    const auto ep = waypoint_errors(w, pdr, start);
    LeaveOneOutRow row;
    row.walk = fs::path(w.trace.rec.source).filename().string();
    row.duration_s = dur;
    row.waypoints = wp.size();
    row.map_mean_m = em.mean_m;
    row.map_max_m = em.max_m;
    row.pdr_mean_m = ep.mean_m;
    row.pdr_max_m = ep.max_m;
    row.share_with_data =
        w.steps.empty() ? 0.0 : static_cast<double>(track.steps_with_data) / static_cast<double>(w.steps.size());
    r.rows.push_back(row);
  }
  if (!r.rows.empty()) {
    for (const auto& row : r.rows) {
      r.map_mean_m += row.map_mean_m;
      r.pdr_mean_m += row.pdr_mean_m;
      r.map_worst_m = std::max(r.map_worst_m, row.map_mean_m);
      if (row.map_mean_m > row.pdr_mean_m + 0.5) ++r.worse_than_pdr;
    }
    r.map_mean_m /= static_cast<double>(r.rows.size());
    r.pdr_mean_m /= static_cast<double>(r.rows.size());
  }
  r.localise_ms_per_100s = loc_s > 0 ? 100.0 * loc_ms / loc_s : 0.0;
  return r;
}

std::string to_table(const LeaveOneOut& r) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-30s %6s %4s %9s %9s %9s %9s %6s\n", "walk", "s", "wps", "map m", "map max",
                "pdr m", "pdr max", "data%");
  out += line;
  for (const auto& row : r.rows) {
    std::snprintf(line, sizeof line, "%-30s %6.1f %4zu %9.2f %9.2f %9.2f %9.2f %6.1f\n", row.walk.c_str(),
                  row.duration_s, row.waypoints, row.map_mean_m, row.map_max_m, row.pdr_mean_m, row.pdr_max_m,
                  100.0 * row.share_with_data);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "walks %zu of %zu: mean waypoint error with the map %.2f m (worst walk %.2f m), PDR alone %.2f m: "
                "%.0f %% lower; %zu walks worse than PDR by more than 0.5 m\n",
                r.rows.size(), r.walks_read, r.map_mean_m, r.map_worst_m, r.pdr_mean_m, r.reduction_percent(),
                r.worse_than_pdr);
  out += line;
  return out;
}

}  // namespace nav4d::indoor
