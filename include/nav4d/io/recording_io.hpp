/// @file
/// @brief Readers and writers of IMU recordings: ASL/EuRoC folders, single-file CSV logs with
/// units in the header (x-io style), BROAD HDF5 trials. Every reader validates what it reads and
/// throws nav4d::ParseError ("file:line: field 'name': ...") or nav4d::IoError.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/imu/imu_types.hpp"
#include "nav4d/imu/recording_source.hpp"

namespace nav4d::io {

struct ReadOptions {
  /// Sample rate for logs without a time column (CSV) , Hz.
  std::optional<double> rate_hz;
  /// Drop rows that repeat the previous row exactly (counted in RepairCounts); if false they
  /// are an error like any other repeated timestamp.
  bool drop_exact_duplicates = true;
  /// The datum of a geo-referenced recording's ENU world frame (comma2k19); default: its first
  /// GNSS fix.
  std::optional<Geodetic> datum;
};

/// Reads a recording, choosing the reader by what `path` is: a folder holding a comma2k19
/// segment (processed_log/), a folder (ASL), *.hdf5/*.h5 (BROAD), otherwise a CSV log.
[[nodiscard]] imu::Recording read_recording(const std::filesystem::path& path, const ReadOptions& options = {});

/// ASL/EuRoC folder: `path` may be the sequence folder (holding mav0/), mav0 itself, or a folder
/// holding imu0/ directly. Reads imu0/data.csv and sensor.yaml, optional mag0/data.csv and ground
/// truth (state_groundtruth_estimate0/ or gt0/).
[[nodiscard]] imu::Recording read_asl(const std::filesystem::path& path, const ReadOptions& options = {});

/// An ASL/EuRoC folder read chunk by chunk (read_asl's folders and checks): chunk_samples IMU
/// samples per chunk with the magnetometer and truth samples up to the chunk's last stamp, in
/// memory bounded by the chunk however long the files. The first chunk is checked as a whole
/// recording is (units, ranges, a dead or g-scaled accelerometer, clipped axes, a constant
/// magnetometer); later chunks for their values' ranges and gaps. A recording of at most
/// chunk_samples IMU samples is read exactly as read_asl reads it.
class AslSource final : public imu::RecordingSource {
 public:
  explicit AslSource(const std::filesystem::path& path, const ReadOptions& options = {},
                     std::size_t chunk_samples = std::size_t{1} << 16);
  ~AslSource() override;
  AslSource(const AslSource&) = delete;
  AslSource& operator=(const AslSource&) = delete;
  bool next(imu::Recording& chunk) override;
  [[nodiscard]] const imu::Recording& info() const override;
  [[nodiscard]] double progress() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
/// Single-file CSV log with a header naming columns and units: `Time (s)` (or ms, us, ns),
/// `Gyroscope X (deg/s|rad/s)`, `Accelerometer X (g|m/s^2)`, optional `Magnetometer X (uT|G|nT)`.
/// Without a time column, options.rate_hz is required (t = i / rate).
[[nodiscard]] imu::Recording read_csv_log(const std::filesystem::path& path, const ReadOptions& options = {});

/// A CSV log read chunk by chunk (read_csv_log's header, rows and checks), in memory bounded by
/// the chunk however long the file: the header is read and checked at construction, the first
/// chunk is checked as a whole recording is, later chunks for their values' ranges and gaps (as
/// AslSource's). read_csv_log is this source with one chunk.
class CsvLogSource final : public imu::RecordingSource {
 public:
  explicit CsvLogSource(const std::filesystem::path& path, const ReadOptions& options = {},
                        std::size_t chunk_samples = std::size_t{1} << 16);
  ~CsvLogSource() override;
  CsvLogSource(const CsvLogSource&) = delete;
  CsvLogSource& operator=(const CsvLogSource&) = delete;
  bool next(imu::Recording& chunk) override;
  [[nodiscard]] const imu::Recording& info() const override;
  [[nodiscard]] double progress() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Whether read_recording reads `path` as a BROAD trial (*.hdf5, *.h5).
[[nodiscard]] bool is_broad_trial(const std::filesystem::path& path);
/// Whether read_recording reads `path` as a CSV log (a file that is neither BROAD HDF5 nor an
/// indoor trace).
[[nodiscard]] bool is_csv_log(const std::filesystem::path& path);

/// BROAD benchmark trial (HDF5): imu_gyr, imu_acc, imu_mag, opt_quat (w first), opt_pos,
/// movement; attribute sampling_rate; t = i / sampling_rate.
[[nodiscard]] imu::Recording read_broad(const std::filesystem::path& path, const ReadOptions& options = {});
/// The same from the bytes of a BROAD file in memory (libhdf5's file image, nothing written to
/// disk); `name` stands for the file in errors and in Recording::source.
[[nodiscard]] imu::Recording read_broad(std::span<const std::byte> image, const std::string& name,
                                        const ReadOptions& options = {});

/// A BROAD trial read chunk by chunk: every dataset opened and checked (shape, element type,
/// storage against its declared size) at construction, then chunk_samples rows of each per chunk
/// by HDF5 hyperslabs; the first chunk checked as a whole recording is, later ones as AslSource's.
/// read_broad is this source with one chunk.
class BroadSource final : public imu::RecordingSource {
 public:
  explicit BroadSource(const std::filesystem::path& path, const ReadOptions& options = {},
                       std::size_t chunk_samples = std::size_t{1} << 16);
  BroadSource(std::span<const std::byte> image, const std::string& name, const ReadOptions& options = {},
              std::size_t chunk_samples = std::size_t{1} << 16);
  ~BroadSource() override;
  BroadSource(const BroadSource&) = delete;
  BroadSource& operator=(const BroadSource&) = delete;
  bool next(imu::Recording& chunk) override;
  [[nodiscard]] const imu::Recording& info() const override;
  [[nodiscard]] double progress() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A comma2k19 segment (the folder holding processed_log/ and global_pose/, or a folder above
/// it holding exactly one): the phone IMU (axes forward, right, down) and magnetometer (uT), the
/// u-blox fixes with their measurement epochs (the fix's UTC stamp on the log's boot clock,
/// through global_pose/frame_gps_times), the CAN speed, and comma's fused pose (ECEF) as truth in
/// ENU at the datum (options.datum, else the first fix). Arrays are NumPy .npy files without
/// extension; each is checked for shape and finite values.
[[nodiscard]] imu::Recording read_comma2k19(const std::filesystem::path& path, const ReadOptions& options = {});
/// The comma2k19 segment folder at or below `path` (up to four levels), if there is exactly one.
[[nodiscard]] std::optional<std::filesystem::path> find_comma_segment(const std::filesystem::path& path);
/// A recording written in the ASL layout chunk by chunk (write_asl's files and text): the data
/// files grow as chunks come, sensor.yaml (with the first chunk's rate) is written at commit();
/// nothing appears under the files' names before it.
class AslWriter {
 public:
  /// `info`: the recording's source (sensor.yaml's comment) and noise model.
  AslWriter(const std::filesystem::path& dir, const imu::Recording& info);
  ~AslWriter();
  AslWriter(const AslWriter&) = delete;
  AslWriter& operator=(const AslWriter&) = delete;
  void add(const imu::Recording& chunk);
  void commit();

 private:
  std::filesystem::path root_;
  std::string source_;
  imu::ImuNoise noise_;
  double rate_hz_ = 0.0;
  std::optional<AtomicFile> imu_, mag_, truth_;
};
/// Writes a recording in the ASL layout under `dir` (dir/mav0/imu0/data.csv, sensor.yaml,
/// mag0/data.csv, state_groundtruth_estimate0/data.csv). Files are written atomically.
void write_asl(const imu::Recording& rec, const std::filesystem::path& dir);

/// Ground truth in EuRoC state_groundtruth format (>= 8 columns: t_ns, p, q_w,x,y,z, ...).
[[nodiscard]] std::vector<imu::TruthSample> read_euroc_groundtruth(const std::filesystem::path& file);

}  // namespace nav4d::io
