/// @file
/// @brief Geodesy on WGS84 (GeographicLib): ECEF <-> geodetic <-> a local East-North-Up frame
/// anchored at a datum, and normal gravity. The 4D world frame of a run with a geodetic datum is
/// that ENU frame; zeta stays c t.
#pragma once

#include <Eigen/Core>
#include <string_view>

#include "nav4d/core/geodetic.hpp"

namespace nav4d::geo {

/// Earth's rotation rate (WGS84), rad/s.
inline constexpr double kEarthRateRadps = 7.292115e-5;

/// Throws InvalidArgument unless latitude is in [-90, 90], longitude in [-180, 180] and the height
/// in [-11 km, 100 km] (all finite); `what` names the value in the message.
void require_valid(const Geodetic& g, std::string_view what);

/// WGS84 geodetic -> ECEF (m).
[[nodiscard]] Eigen::Vector3d ecef_from_geodetic(const Geodetic& g);
/// ECEF (m) -> WGS84 geodetic. Throws InvalidArgument for a non-finite point.
[[nodiscard]] Geodetic geodetic_from_ecef(const Eigen::Vector3d& ecef);

/// Parses "LAT,LON,H" (degrees, degrees, metres above the ellipsoid), as --origin takes it.
/// Throws InvalidArgument naming the text and what was expected.
[[nodiscard]] Geodetic parse_geodetic(std::string_view text);

/// Normal gravity of the WGS84 ellipsoid at a point (magnitude, m/s^2; gravitation plus the
/// centrifugal part, as an accelerometer at rest measures it).
[[nodiscard]] double normal_gravity(const Geodetic& g);

/// A local ENU frame: origin at the datum, x east, y north, z up along the ellipsoid's normal.
class LocalFrame {
 public:
  explicit LocalFrame(const Geodetic& datum);
  [[nodiscard]] const Geodetic& datum() const { return datum_; }
  /// R_ecef_enu: ENU vectors to ECEF vectors.
  [[nodiscard]] const Eigen::Matrix3d& r_ecef_enu() const { return r_ecef_enu_; }
  [[nodiscard]] Eigen::Vector3d enu_from_ecef(const Eigen::Vector3d& ecef) const;
  [[nodiscard]] Eigen::Vector3d ecef_from_enu(const Eigen::Vector3d& enu) const;
  [[nodiscard]] Eigen::Vector3d enu_from_geodetic(const Geodetic& g) const;
  [[nodiscard]] Geodetic geodetic_from_enu(const Eigen::Vector3d& enu) const;
  /// Earth's rotation in the ENU frame, rad/s: (0, W cos lat, W sin lat).
  [[nodiscard]] Eigen::Vector3d earth_rate_enu() const;

 private:
  Geodetic datum_;
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d r_ecef_enu_;
};

}  // namespace nav4d::geo
