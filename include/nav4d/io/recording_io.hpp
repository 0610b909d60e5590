/// @file
/// @brief Readers and writers of IMU recordings: ASL/EuRoC folders, single-file CSV logs with
/// units in the header (x-io style), BROAD HDF5 trials. Every reader validates what it reads and
/// throws nav4d::ParseError ("file:line: field 'name': ...") or nav4d::IoError.
#pragma once

#include <filesystem>
#include <optional>

#include "nav4d/imu/imu_types.hpp"

namespace nav4d::io {

struct ReadOptions {
  /// Sample rate for logs without a time column (CSV) , Hz.
  std::optional<double> rate_hz;
  /// Drop rows that repeat the previous row exactly (counted in RepairCounts); if false they
  /// are an error like any other repeated timestamp.
  bool drop_exact_duplicates = true;
};

/// Reads a recording, choosing the reader by what `path` is: a folder (ASL), *.hdf5/*.h5
/// (BROAD), otherwise a CSV log.
[[nodiscard]] imu::Recording read_recording(const std::filesystem::path& path, const ReadOptions& options = {});

/// ASL/EuRoC folder: `path` may be the sequence folder (holding mav0/), mav0 itself, or a folder
/// holding imu0/ directly. Reads imu0/data.csv and sensor.yaml, optional mag0/data.csv and ground
/// truth (state_groundtruth_estimate0/ or gt0/).
[[nodiscard]] imu::Recording read_asl(const std::filesystem::path& path, const ReadOptions& options = {});

/// Single-file CSV log with a header naming columns and units: `Time (s)` (or ms, us, ns),
/// `Gyroscope X (deg/s|rad/s)`, `Accelerometer X (g|m/s^2)`, optional `Magnetometer X (uT|G|nT)`.
/// Without a time column, options.rate_hz is required (t = i / rate).
[[nodiscard]] imu::Recording read_csv_log(const std::filesystem::path& path, const ReadOptions& options = {});

/// BROAD benchmark trial (HDF5): imu_gyr, imu_acc, imu_mag, opt_quat (w first), opt_pos,
/// movement; attribute sampling_rate; t = i / sampling_rate.
[[nodiscard]] imu::Recording read_broad(const std::filesystem::path& path, const ReadOptions& options = {});

/// Writes a recording in the ASL layout under `dir` (dir/mav0/imu0/data.csv, sensor.yaml,
/// mag0/data.csv, state_groundtruth_estimate0/data.csv). Files are written atomically.
void write_asl(const imu::Recording& rec, const std::filesystem::path& dir);

/// Ground truth in EuRoC state_groundtruth format (>= 8 columns: t_ns, p, q_w,x,y,z, ...).
[[nodiscard]] std::vector<imu::TruthSample> read_euroc_groundtruth(const std::filesystem::path& file);

}  // namespace nav4d::io
