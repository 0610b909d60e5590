/// @file
/// @brief An indoor walk positioned as `nav4d run` does it, and `nav4d magmap build` (with the
/// map's picture).
#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/image/png.hpp"
#include "nav4d/indoor/localiser.hpp"

namespace nav4d::indoor {
namespace fs = std::filesystem;
namespace {

/// The field magnitude over the floor image: cells with data coloured (blue low, red high); a
/// run's track and waypoints over it where given.
void write_map_picture(const MagneticMap& map, const io::FloorInfo& floor, const fs::path& file,
                       const std::vector<Eigen::Vector2d>& track = {},
                       const std::vector<Eigen::Vector2d>& waypoints = {}) {
  const int width = 1000;
  const int height = std::max(1, static_cast<int>(std::lround(width * map.height_m / map.width_m)));
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  if (!floor.image.empty()) {
    const cv::Mat im = image::read_png(floor.image, image::PngPixels::kAsStored, "floor image");
    if (im.depth() == CV_8U && (im.channels() == 3 || im.channels() == 4)) {
      cv::Mat scaled;
      cv::resize(im, scaled, canvas.size(), 0, 0, cv::INTER_AREA);
      for (int r = 0; r < height; ++r) {
        for (int c = 0; c < width; ++c) {
          const std::uint8_t* p = scaled.ptr<std::uint8_t>(r) + c * scaled.channels();
          const double a = scaled.channels() == 4 ? p[3] / 255.0 : 1.0;
          auto* o = canvas.ptr<cv::Vec3b>(r) + c;
          for (int k = 0; k < 3; ++k) {
            (*o)[k] = static_cast<std::uint8_t>(std::lround(255.0 * (1 - a) + a * (0.5 * p[k] + 127.5)));
          }
        }
      }
    }
  }
  // The colour scale: the 2nd to 98th percentile of the cells' magnitude.
  std::vector<float> mags;
  for (std::size_t j = 0; j < map.weight.size(); ++j) {
    if (map.weight[j] >= static_cast<float>(map.min_weight)) mags.push_back(map.mean[j].x());
  }
  if (!mags.empty()) {
    std::sort(mags.begin(), mags.end());
    const double lo = static_cast<double>(mags[mags.size() / 50]);
    const double hi = std::max(static_cast<double>(mags[mags.size() * 49 / 50]), lo + 1e-3);
    cv::Mat grey(1, 256, CV_8UC1), lut;
    for (int i = 0; i < 256; ++i) grey.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
    cv::applyColorMap(grey, lut, cv::COLORMAP_JET);
    const double px = width / map.width_m;
    for (int iy = 0; iy < map.ny; ++iy) {
      for (int ix = 0; ix < map.nx; ++ix) {
        const auto j = static_cast<std::size_t>(iy) * static_cast<std::size_t>(map.nx) + static_cast<std::size_t>(ix);
        if (map.weight[j] < static_cast<float>(map.min_weight)) continue;
        const double u = std::clamp((static_cast<double>(map.mean[j].x()) - lo) / (hi - lo), 0.0, 1.0);
        const cv::Vec3b col = lut.at<cv::Vec3b>(0, static_cast<int>(std::lround(u * 255)));
        const cv::Point a(static_cast<int>(ix * map.cell_m * px),
                          static_cast<int>(height - (iy + 1) * map.cell_m * px));
        const cv::Point b(static_cast<int>((ix + 1) * map.cell_m * px),
                          static_cast<int>(height - iy * map.cell_m * px));
        cv::rectangle(canvas, a, b, cv::Scalar(col[0], col[1], col[2]), cv::FILLED);
      }
    }
    const std::string legend = "field magnitude " + std::to_string(static_cast<int>(std::lround(lo))) + " (blue) to " +
                               std::to_string(static_cast<int>(std::lround(hi))) + " uT (red); " +
                               std::to_string(map.walks) + " walks";
    cv::putText(canvas, legend, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  const double scale = width / map.width_m;
  const auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x() * scale)),
                     static_cast<int>(std::lround(height - p.y() * scale)));
  };
  if (track.size() >= 2) {
    std::vector<cv::Point> line;
    const std::size_t step = track.size() / 20000 + 1;  // a day-long walk stays a picture
    for (std::size_t i = 0; i < track.size(); i += step) line.push_back(px(track[i]));
    line.push_back(px(track.back()));
    cv::polylines(canvas, line, false, cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
    cv::circle(canvas, px(track.front()), 6, cv::Scalar(0, 160, 0), cv::FILLED, cv::LINE_AA);
  }
  for (const auto& w : waypoints) cv::circle(canvas, px(w), 5, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  image::write_png(file, canvas, image::PngFilter::kNone);
}

/// Trace files: each path a file, or a folder whose *.txt (or path_data_files/*.txt) are traces.
std::vector<fs::path> trace_files(const std::vector<fs::path>& paths) {
  std::vector<fs::path> out;
  for (const auto& p : paths) {
    if (!fs::exists(p)) throw IoError("walk '" + p.string() + "' does not exist");
    if (!fs::is_directory(p)) {
      out.push_back(p);
      continue;
    }
    const fs::path dir = fs::is_directory(p / "path_data_files") ? p / "path_data_files" : p;
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file() && e.path().extension() == ".txt") found.push_back(e.path());
    }
    if (found.empty()) throw IoError("folder '" + dir.string() + "' holds no trace (*.txt)");
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

}  // namespace

IndoorRun run_indoor(io::IndoorTrace trace, const imu::PositionerSettings& settings, const IndoorRunOptions& options) {
  options.localise.validate();
  IndoorRun r;
  r.skipped_records = trace.skipped;
  r.waypoints = trace.waypoints.size();
  std::optional<io::FloorInfo> floor;
  if (options.floor_dir) floor = io::read_floor_info(*options.floor_dir);
  std::optional<MagneticMap> map;
  if (options.magmap) {
    map = MagneticMap::load(*options.magmap);
    if (!map->floor_id.empty() && !trace.floor_id.empty() && map->floor_id != trace.floor_id) {
      throw InvalidArgument("magnetic map '" + options.magmap->string() + "' is of floor " + map->floor_id +
                            ", the walk '" + trace.rec.source + "' of floor " + trace.floor_id);
    }
    if (floor && (std::abs(floor->width_m - map->width_m) > 0.01 || std::abs(floor->height_m - map->height_m) > 0.01)) {
      throw InvalidArgument("magnetic map '" + options.magmap->string() + "' covers " + std::to_string(map->width_m) +
                            " x " + std::to_string(map->height_m) + " m, the floor '" + options.floor_dir->string() +
                            "' " + std::to_string(floor->width_m) + " x " + std::to_string(floor->height_m) + " m");
    }
  }
  const PreparedWalk walk = prepare_walk(std::move(trace), settings, options.steps);
  const auto& wp = walk.trace.waypoints;
  for (const auto& w : wp) r.waypoint_xy.push_back(w.p);
  if (!wp.empty()) {
    r.start = {wp.front().p, wp.front().t_ns, "first waypoint"};
  } else {
    r.start = {Eigen::Vector2d::Zero(), walk.trace.rec.imu.front().t_ns, "floor origin (the walk has no waypoints)"};
    r.notes.push_back("the walk has no waypoints: it starts at the floor's origin and is not scored");
  }
  if (floor) {
    for (const auto& p : wp) {
      if (p.p.x() < 0 || p.p.y() < 0 || p.p.x() > floor->width_m || p.p.y() > floor->height_m) {
        r.notes.push_back("a waypoint lies outside the floor: (" + std::to_string(p.p.x()) + ", " +
                          std::to_string(p.p.y()) + ")");
        break;
      }
    }
  }
  if (map) {
    r.weinberg_k = map->weinberg_k;
    r.heading_offset_rad = map->heading_offset_rad;
    r.calibration = "magnetic map (waypoints of its " + std::to_string(map->walks) + " walks)";
  } else {
    r.calibration = "defaults (Weinberg k " + std::to_string(kDefaultWeinbergK) +
                    ", heading offset 0: the AHRS's magnetic north taken as the floor's y axis)";
  }
  std::optional<FloorMask> mask;
  if (floor && !floor->image.empty()) mask = floor_mask(*floor);
  const std::vector<Eigen::Vector2d> pdr = dead_reckon(walk, r.start.p, r.heading_offset_rad, r.weinberg_k);
  std::vector<Eigen::Vector2d> track = pdr;
  r.steps = walk.steps.size();
  if (map) {
    r.method = "magnetic map";
    const IndoorTrack t = localise(walk, *map, mask ? &*mask : nullptr, r.start, options.localise);
    track = t.at_steps;
    r.steps_with_data = t.steps_with_data;
    r.off_floor_steps = t.off_floor_steps;
    r.resamples = t.resamples;
    if (r.steps > 0 && t.steps_with_data < r.steps) {
      r.notes.push_back(std::to_string(r.steps - t.steps_with_data) + " of " + std::to_string(r.steps) +
                        " steps lay where the map has no data: there the motion is PDR alone");
    }
  } else {
    r.method = "pdr";
  }
  if (wp.size() >= 2) {
    r.errors = waypoint_errors(walk, track, r.start);
    if (map) r.pdr_errors = waypoint_errors(walk, pdr, r.start);
  }
  r.poses = indoor_trajectory(walk, track, r.start, r.heading_offset_rad, settings);
  r.attitude_stats = walk.attitude_stats;
  r.map = std::move(map);
  r.floor = std::move(floor);
  return r;
}

void write_run_map_picture(const IndoorRun& run, const std::vector<imu::Pose4D>& poses, const fs::path& file) {
  if (!run.map) throw InvalidArgument("the run has no magnetic map to draw");
  std::vector<Eigen::Vector2d> track;
  track.reserve(poses.size());
  for (const auto& p : poses) track.emplace_back(p.p.x(), p.p.y());
  write_map_picture(*run.map, run.floor.value_or(io::FloorInfo{}), file, track, run.waypoint_xy);
}

MagmapBuildResult build_magmap(const std::vector<fs::path>& walks, const fs::path& floor_dir, const fs::path& out,
                               const imu::PositionerSettings& settings, const MapSettings& map_settings) {
  map_settings.validate();
  if (out.extension() == ".png") {
    throw InvalidArgument("--out '" + out.string() +
                          "': the map is JSON and its picture takes the .png name beside it");
  }
  const auto t0 = std::chrono::steady_clock::now();
  const io::FloorInfo floor = io::read_floor_info(floor_dir);
  const std::vector<fs::path> files = trace_files(walks);
  std::vector<PreparedWalk> prepared;
  prepared.reserve(files.size());
  MagmapBuildResult r;
  for (const auto& f : files) {
    prepared.push_back(prepare_walk(io::read_indoor_trace(f), settings));
    if (prepared.back().trace.waypoints.size() < 2) ++r.walks_without_waypoints;
  }
  r.walks_read = prepared.size();
  std::vector<const PreparedWalk*> ptrs;
  for (const auto& w : prepared) ptrs.push_back(&w);
  r.map = build_magnetic_map(ptrs, floor, map_settings);
  r.file = out;
  if (out.has_parent_path()) ensure_directory(out.parent_path());
  r.map.save(out);
  r.picture = fs::path(out).replace_extension(".png");
  write_map_picture(r.map, floor, r.picture);
  r.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace nav4d::indoor
