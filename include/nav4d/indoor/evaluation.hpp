/// @file
/// @brief Leave-one-out evaluation of the magnetic map on a floor (docs/indoor.md): each walk is
/// localised on the map of the other walks, from its first waypoint, beside PDR alone with the
/// same calibration.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "nav4d/indoor/localiser.hpp"

namespace nav4d::indoor {

struct LeaveOneOutSettings {
  double min_duration_s = 50.0;  ///< walks shorter than this (first to last waypoint) are not scored
  double max_duration_s = 1e9;   ///< nor longer ones (a tuning subset)
  LocaliseSettings localise;
  MapSettings map;
};

struct LeaveOneOutRow {
  std::string walk;  ///< the trace's file name
  double duration_s = 0;
  std::size_t waypoints = 0;
  double map_mean_m = 0, map_max_m = 0, pdr_mean_m = 0, pdr_max_m = 0;
  double share_with_data = 0;  ///< of the walk's steps
};

struct LeaveOneOut {
  std::string floor;
  std::size_t walks_read = 0;
  std::vector<LeaveOneOutRow> rows;
  double map_mean_m = 0, map_worst_m = 0, pdr_mean_m = 0;
  std::size_t worse_than_pdr = 0;     ///< walks whose map error exceeds PDR's by more than 0.5 m
  double prepare_ms = 0, map_ms = 0;  ///< reading and preparing all walks; one map of all walks
  double localise_ms_per_100s = 0;    ///< one thread, settings.localise.particles
  /// 100 (1 - map_mean / pdr_mean): how much lower the map's error is.
  [[nodiscard]] double reduction_percent() const {
    return pdr_mean_m > 0 ? 100.0 * (1.0 - map_mean_m / pdr_mean_m) : 0.0;
  }
};

/// Every trace in floor_dir/path_data_files. Throws IoError if there is none.
[[nodiscard]] LeaveOneOut leave_one_out(const std::filesystem::path& floor_dir,
                                        const LeaveOneOutSettings& settings = {});

/// The table of docs/benchmarks.md: one row per walk and the totals.
[[nodiscard]] std::string to_table(const LeaveOneOut& result);

}  // namespace nav4d::indoor
