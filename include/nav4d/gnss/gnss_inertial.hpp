/// @file
/// @brief GPS as the world reference (docs/gnss.md): the IMU positioner with GNSS fixes (position,
/// and velocity from speed and course) and a vehicle's forward speed (CAN, with the non-holonomic
/// constraint) as aiding measurements, in the local ENU frame of a geodetic datum, with Earth
/// rotation, normal gravity, an antenna lever arm, chi-square gating, outages, and each fix applied
/// at its measurement epoch rather than its arrival (the paper's predictive correction of delayed
/// information). The batch call behind `nav4d run` when a recording has GNSS fixes.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/core/enum_names.hpp"
#include "nav4d/core/geodetic.hpp"
#include "nav4d/geo/track_files.hpp"
#include "nav4d/imu/imu_types.hpp"
#include "nav4d/imu/positioner4d.hpp"

namespace nav4d::gnss {

/// A window without fixes (for tests and benchmarks): seconds after the first IMU sample.
struct Outage {
  double start_s = 0.0;
  double duration_s = 0.0;
};
/// Parses "START:DURATION" (seconds); throws InvalidArgument naming the text otherwise.
[[nodiscard]] Outage parse_outage(const std::string& text);

/// Where the fix latency (arrival - measurement) came from.
enum class LatencySource { kLog, kSetting, kEstimated };
inline constexpr EnumNames<LatencySource, 3> kLatencySourceNames{
    {{LatencySource::kLog, "log"}, {LatencySource::kSetting, "setting"}, {LatencySource::kEstimated, "estimated"}}};

/// How the fix latency is found when no value is set.
enum class LatencyMode {
  kLog,       ///< the log's own epochs where every fix has one, else estimated
  kEstimate,  ///< estimated from the innovations, the log's epochs only noted (default; docs/gnss.md)
};
inline constexpr EnumNames<LatencyMode, 2> kLatencyModeNames{
    {{LatencyMode::kLog, "log"}, {LatencyMode::kEstimate, "estimate"}}};

struct GnssSettings {
  /// Fix latency, s: the measurement epoch is the arrival minus this. nullopt: `latency_mode`.
  std::optional<double> latency_s;
  LatencyMode latency_mode = LatencyMode::kEstimate;
  Eigen::Vector3d lever_arm_m = Eigen::Vector3d::Zero();  ///< the antenna in the body frame
  /// The datum of the ENU world frame; nullopt: the recording's datum, else the first fix.
  std::optional<Geodetic> origin;
  double default_sigma_h_m = 1.0;     ///< per horizontal axis, for fixes that carry no sigma
  double default_sigma_v_m = 2.0;     ///< vertical, same
  double velocity_sigma_mps = 0.3;    ///< horizontal velocity from speed and course, per axis
  double min_course_speed_mps = 2.0;  ///< below this the course is noise: no velocity update
  double gate_chi2 = 16.3;            ///< position innovation gate (3 dof, 99.9 %)
  bool use_velocity = true;
  bool use_speed = true;  ///< the recording's vehicle speed (CAN) when it has one
  /// The body is a ground vehicle: its lateral and vertical velocity are zero (with the speed
  /// updates, or alone at speed_rate_hz). nullopt: when the recording has a vehicle speed.
  std::optional<bool> nhc;
  double speed_sigma_mps = 0.1;  ///< forward speed
  double nhc_sigma_mps = 0.2;    ///< lateral and vertical velocity of the vehicle (non-holonomic)
  double speed_rate_hz = 10.0;   ///< speed updates per second (the CAN stream is thinned)
  bool earth_rotation = true;    ///< Earth rate and Coriolis in the propagation
  /// Keep the positioner's zero-velocity and zero-rate updates. Off by default: a smooth cruise
  /// looks like rest to the IMU's detector, and a zero-rate update on a gentle curve takes the
  /// turn rate for gyro bias; the fixes and the vehicle speed hold a stop.
  bool zupt = false;
  std::vector<Outage> outages;        ///< fixes in these windows are dropped
  double latency_search_max_s = 0.6;  ///< the estimated latency lies in [0, this]
  void validate() const;
};

struct GnssStats {
  std::size_t fixes = 0;          ///< in the recording
  std::size_t used = 0;           ///< applied to the filter
  std::size_t rejected_gate = 0;  ///< gated out
  std::size_t in_outage = 0;      ///< dropped by an outage window
  std::size_t outside_span = 0;   ///< before the start or after the last IMU sample
  std::size_t gaps = 0;           ///< intervals between used fixes longer than 1 s
  double longest_gap_s = 0.0;
  std::size_t velocity_updates = 0;
  std::size_t speed_updates = 0;
  double speed_scale = 1.0;  ///< CAN speed * scale = ground speed (median ratio to GNSS)
  Eigen::Vector3d travel_axis_body = Eigen::Vector3d::UnitX();  ///< the vehicle's forward axis in the body frame
  double latency_s = 0.0;                                       ///< of the positions
  double velocity_latency_s = 0.0;  ///< of the velocities (speed and course), where it differs
  LatencySource latency_source = LatencySource::kSetting;
  std::string latency_note;  ///< how it was found (spread over the fixes, the search's range)
  Geodetic datum;
  Eigen::Vector3d lever_arm_m = Eigen::Vector3d::Zero();
  double gravity_mps2 = 0.0;  ///< normal gravity at the datum
  std::string initialisation;
  double start_t_s = 0.0;  ///< the run starts at this time after the first IMU sample
};

/// Horizontal position sigma after each GNSS update (the filter's, m), for the geodetic outputs.
struct SigmaSample {
  std::int64_t t_ns = 0;
  double sigma_h_m = 0.0;
};

/// A fix as the run treated it, in the run's ENU frame.
struct FixUse {
  std::int64_t t_ns = 0;  ///< arrival on the recording's clock
  Eigen::Vector3d p_enu = Eigen::Vector3d::Zero();
  bool used = false;  ///< false: gated out, in an outage or outside the span
};

struct GnssResult {
  imu::Trajectory4D trajectory;  ///< ENU at the datum, from the start (the first usable fix)
  GnssStats stats;
  std::vector<SigmaSample> sigma;
  std::vector<FixUse> fixes;  ///< every fix of the recording, in its order
};

/// Runs the positioner over `rec` with its GNSS fixes (rec.gnss, at least two) and its vehicle
/// speed (rec.speed) as references. The state starts at the first fix with a course (moving: yaw
/// from the course, the body's travel axis x; at rest: the positioner's static alignment) and
/// runs to the end of the IMU. Throws InvalidArgument for bad settings, NoResult when no fix lies
/// in the IMU's span.
[[nodiscard]] GnssResult run_gnss_inertial(const imu::Recording& rec, const imu::PositionerSettings& positioner,
                                           const GnssSettings& settings, bool smooth = false,
                                           const imu::ProgressFn& progress = {});

/// The trajectory (poses in `frame`, ENU at `datum` when frame is ENU) as geodetic track points,
/// each with the horizontal sigma of the latest GNSS update at or before it.
[[nodiscard]] std::vector<geo::TrackPoint> geodetic_track(const std::vector<imu::Pose4D>& poses, WorldFrame frame,
                                                          const Geodetic& datum, const std::vector<SigmaSample>& sigma);

/// gnss_fixes.csv of a run folder: t_s,east_m,north_m,up_m,used (positions in `frame`, rotated
/// from ENU), atomically; and read back (ParseError with file:line on a bad row).
void write_fixes_csv(const std::filesystem::path& file, const std::vector<FixUse>& fixes, WorldFrame frame);
[[nodiscard]] std::vector<FixUse> read_fixes_csv(const std::filesystem::path& file);

}  // namespace nav4d::gnss
