/// @file
/// @brief IMU data model: samples, noise model, recordings with optional ground truth.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nav4d/core/enum_names.hpp"
#include "nav4d/core/frames.hpp"
#include "nav4d/core/geodetic.hpp"

namespace nav4d::imu {

/// One IMU sample in the body (sensor) frame. t_ns: nanoseconds on the recording's clock.
struct ImuSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();  ///< angular rate, rad/s
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  ///< specific force, m/s^2
};

/// One magnetometer sample in the body frame, microtesla. May run at its own rate.
struct MagSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d field_ut = Eigen::Vector3d::Zero();
};

/// One GNSS position fix (WGS84), with the receiver's speed and course where it gives them.
struct GnssFix {
  std::int64_t t_ns = 0;  ///< when the fix reached the log, on the recording's (IMU) clock
  /// When the receiver measured it, on the same clock, where the log tells (a UTC stamp of the fix
  /// next to the log's own clock); otherwise the latency setting decides.
  std::optional<std::int64_t> epoch_t_ns;
  Geodetic position;
  double sigma_h_m = 0.0;  ///< horizontal 1-sigma per axis, m (0: unknown, the settings decide)
  double sigma_v_m = 0.0;  ///< vertical 1-sigma, m (0: unknown)
  double speed_mps = std::numeric_limits<double>::quiet_NaN();   ///< ground speed (NaN: none)
  double course_rad = std::numeric_limits<double>::quiet_NaN();  ///< course over ground from north, clockwise
};

/// A vehicle's forward speed (wheel odometry, CAN), m/s.
struct SpeedSample {
  std::int64_t t_ns = 0;
  double speed_mps = 0.0;
};

/// Continuous-time noise model (Kalibr / EuRoC sensor.yaml convention).
struct ImuNoise {
  double gyro_noise_density = 1.6968e-4;  ///< rad/s/sqrt(Hz) (EuRoC ADIS16448 default)
  double gyro_random_walk = 1.9393e-5;    ///< rad/s^2/sqrt(Hz)
  double accel_noise_density = 2.0e-3;    ///< m/s^2/sqrt(Hz)
  double accel_random_walk = 3.0e-3;      ///< m/s^3/sqrt(Hz)
  double mag_noise_ut = 0.5;              ///< white noise per sample, uT
  /// Throws InvalidArgument naming the first field that is not finite and > 0.
  void validate() const;
};

/// A reference state (ground truth), world frame of the recording.
struct TruthSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  std::optional<Eigen::Vector3d> v_world;  ///< when the source has it
  std::optional<Eigen::Vector3d> gyro_bias;
  std::optional<Eigen::Vector3d> accel_bias;
  bool orientation_valid = true;  ///< false where the reference lost tracking
  bool position_valid = true;
  bool scored = true;  ///< protocol mask (BROAD "movement")
};

/// Counts of samples a reader repaired or dropped, reported in summary.json.
struct RepairCounts {
  std::size_t exact_duplicates_dropped = 0;
  std::size_t gaps = 0;  ///< steps longer than 5x the median step
  double longest_gap_s = 0.0;
  std::size_t mag_samples_dropped = 0;  ///< before the first or after the last IMU sample
  std::size_t junk_rows_skipped = 0;    ///< rows without any sample value (spreadsheet trailers)
  std::size_t gnss_fixes_skipped = 0;   ///< GNSS records without a usable fix (bad checksum, no fix)
};

/// The kind of source a recording came from.
enum class RecordingFormat { kAsl, kCsv, kBroad, kSimulated, kComma2k19, kIndoor };
inline constexpr EnumNames<RecordingFormat, 6> kRecordingFormatNames{{{RecordingFormat::kAsl, "asl"},
                                                                      {RecordingFormat::kCsv, "csv"},
                                                                      {RecordingFormat::kBroad, "broad"},
                                                                      {RecordingFormat::kSimulated, "simulated"},
                                                                      {RecordingFormat::kComma2k19, "comma2k19"},
                                                                      {RecordingFormat::kIndoor, "indoor"}}};
/// "asl", "csv", "broad", "simulated", "comma2k19", "indoor" (summary.json's recording.format).
[[nodiscard]] std::string_view to_string(RecordingFormat format);

/// A whole recording: IMU (sorted, strictly increasing stamps), optional magnetometer and truth.
struct Recording {
  std::string source;  ///< path or "simulated (seed N)"
  RecordingFormat format = RecordingFormat::kCsv;
  std::vector<ImuSample> imu;
  std::vector<MagSample> mag;
  std::vector<TruthSample> truth;
  std::vector<GnssFix> gnss;       ///< position fixes, in log order (sorted by t_ns)
  std::vector<SpeedSample> speed;  ///< forward speed of a vehicle (CAN), sorted
  /// The geodetic datum of an ENU world frame, when the recording is geo-referenced (GNSS): the
  /// truth is then in ENU at this datum.
  std::optional<Geodetic> datum;
  /// The world frame of `truth` when it is a geographic one (simulated and BROAD references are
  /// ENU), set by each reader; nullopt: a fixed frame of the reference system (EuRoC's Vicon or
  /// Leica frame, a trajectory file's), compared as it is (the alignment absorbs it).
  std::optional<WorldFrame> truth_frame;
  std::optional<ImuNoise> noise;  ///< from sensor.yaml where present
  /// Rotation of the IMU in the body frame (T_BS of sensor.yaml), identity if absent.
  Eigen::Isometry3d t_body_sensor = Eigen::Isometry3d::Identity();
  RepairCounts repairs;
  /// What a reader found suspicious but usable (a clipped gyro axis, a constant magnetometer that
  /// was dropped), one sentence each; summary.json's "warnings".
  std::vector<std::string> warnings;
  /// Median sample rate of the IMU stream, Hz (0 if fewer than 2 samples).
  [[nodiscard]] double imu_rate_hz() const;
};

}  // namespace nav4d::imu
