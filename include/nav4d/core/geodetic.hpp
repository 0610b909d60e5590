/// @file
/// @brief A point on the WGS84 ellipsoid (the datum of a local ENU world frame). The conversions
/// live in nav4d::geo; this type is here so that recordings can carry their datum.
#pragma once

namespace nav4d {

/// Geodetic coordinates on WGS84: latitude and longitude in degrees, height above the ellipsoid
/// in metres.
struct Geodetic {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double h_m = 0.0;
};

}  // namespace nav4d
