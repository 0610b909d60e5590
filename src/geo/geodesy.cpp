/// @file
/// @brief WGS84 conversions through GeographicLib.
#include "nav4d/geo/geodesy.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/NormalGravity.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/parse.hpp"

namespace nav4d::geo {

void require_valid(const Geodetic& g, std::string_view what) {
  const auto bad = [&](const std::string& field, double v, const std::string& range) {
    throw InvalidArgument(std::string(what) + ": " + field + " = " + fmt_num(v) + " must be " + range);
  };
  if (!(std::abs(g.lat_deg) <= 90.0)) bad("latitude", g.lat_deg, "in [-90, 90] deg");
  if (!(std::abs(g.lon_deg) <= 180.0)) bad("longitude", g.lon_deg, "in [-180, 180] deg");
  if (!(g.h_m >= -11000.0 && g.h_m <= 100000.0)) bad("height", g.h_m, "in [-11000, 100000] m (ellipsoidal)");
}

Eigen::Vector3d ecef_from_geodetic(const Geodetic& g) {
  Eigen::Vector3d p;
  GeographicLib::Geocentric::WGS84().Forward(g.lat_deg, g.lon_deg, g.h_m, p.x(), p.y(), p.z());
  return p;
}

Geodetic geodetic_from_ecef(const Eigen::Vector3d& ecef) {
  if (!ecef.allFinite()) throw InvalidArgument("ECEF point is not finite");
  Geodetic g;
  GeographicLib::Geocentric::WGS84().Reverse(ecef.x(), ecef.y(), ecef.z(), g.lat_deg, g.lon_deg, g.h_m);
  return g;
}

Geodetic parse_geodetic(std::string_view text) {
  const std::string t(text);
  std::vector<double> v;
  try {
    v = parse_number_list(text, 3, "geodetic point");
  } catch (const InvalidArgument&) {
    throw InvalidArgument("geodetic point '" + t +
                          "' must be LAT,LON,H (degrees, degrees, metres above the WGS84 ellipsoid), e.g. "
                          "37.721,-122.4723,31.6");
  }
  const Geodetic g{v[0], v[1], v[2]};
  require_valid(g, "geodetic point '" + t + "'");
  return g;
}

double normal_gravity(const Geodetic& g) {
  double gy = 0, gz = 0;  // northward and upward components (the return value is the potential)
  (void)GeographicLib::NormalGravity::WGS84().Gravity(g.lat_deg, g.h_m, gy, gz);
  return std::hypot(gy, gz);
}

LocalFrame::LocalFrame(const Geodetic& datum) : datum_(datum) {
  require_valid(datum, "datum");
  origin_ecef_ = ecef_from_geodetic(datum);
  const double lat = datum.lat_deg * M_PI / 180.0;
  const double lon = datum.lon_deg * M_PI / 180.0;
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  // Columns: east, north, up in ECEF.
  r_ecef_enu_ << -so, -sl * co, cl * co,  //
      co, -sl * so, cl * so,              //
      0.0, cl, sl;
}

Eigen::Vector3d LocalFrame::enu_from_ecef(const Eigen::Vector3d& ecef) const {
  return r_ecef_enu_.transpose() * (ecef - origin_ecef_);
}

Eigen::Vector3d LocalFrame::ecef_from_enu(const Eigen::Vector3d& enu) const { return origin_ecef_ + r_ecef_enu_ * enu; }

Eigen::Vector3d LocalFrame::enu_from_geodetic(const Geodetic& g) const { return enu_from_ecef(ecef_from_geodetic(g)); }

Geodetic LocalFrame::geodetic_from_enu(const Eigen::Vector3d& enu) const {
  return geodetic_from_ecef(ecef_from_enu(enu));
}

Eigen::Vector3d LocalFrame::earth_rate_enu() const {
  const double lat = datum_.lat_deg * M_PI / 180.0;
  return {0.0, kEarthRateRadps * std::cos(lat), kEarthRateRadps * std::sin(lat)};
}

}  // namespace nav4d::geo
