/// @file
/// @brief GNSS fix logs: a plain CSV with a header, and NMEA 0183 (GGA, RMC, VTG; GSA counted).
/// Each reader validates every fix (coordinates, sigmas, time order) and names file:line:field.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/imu/imu_types.hpp"

namespace nav4d::io {

/// Fixes read from a file, with what was skipped.
struct GnssLog {
  std::vector<imu::GnssFix> fixes;  ///< sorted by t_ns
  std::size_t skipped = 0;          ///< records without a usable fix (bad checksum, no fix, unknown type)
  std::string format;               ///< "csv", "nmea"
};

/// Checks one fix as a reader produced it; throws ParseError(file, line, field) for NaN or
/// all-zero coordinates, latitude outside [-90, 90], longitude outside [-180, 180], a sigma <= 0 or
/// non-finite (when given), a negative speed.
void validate_fix(const imu::GnssFix& fix, const std::string& file, std::size_t line);

/// CSV with a header naming the columns (any order, case-insensitive): t_s (seconds on the
/// recording's clock), lat_deg, lon_deg, h_m (ellipsoidal), and optionally sigma_h_m, sigma_v_m,
/// speed_mps, course_deg, epoch_s (the measurement time, same clock). Short names (t, lat, lon, h,
/// sigma_h, sigma_v, speed, course) are accepted. Stamps must increase.
[[nodiscard]] GnssLog read_gnss_csv(const std::filesystem::path& file);

/// NMEA 0183: GGA gives position (height = altitude + geoid separation, ellipsoidal), quality and
/// HDOP (sigma_h = hdop_sigma_m * HDOP, sigma_v = 2 sigma_h); RMC and VTG give speed and course,
/// merged into the fix of the same UTC time. A sentence with a wrong checksum, a GGA without a fix
/// (quality 0) and other sentence types are skipped and counted. The recording clock of a fix is
/// its UTC time of day plus `utc_to_clock_s` (t_clock = t_utc + offset; a day roll-over is
/// followed).
[[nodiscard]] GnssLog read_nmea(const std::filesystem::path& file, double utc_to_clock_s = 0.0,
                                double hdop_sigma_m = 2.0);

/// By content: a file whose first non-blank line starts with '$' is NMEA, otherwise CSV.
[[nodiscard]] GnssLog read_gnss(const std::filesystem::path& file, double nmea_utc_to_clock_s = 0.0);

}  // namespace nav4d::io
