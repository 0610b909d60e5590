/// @file
/// @brief A run's track in the formats geographic tools read: trajectory_geodetic.csv, GeoJSON
/// (RFC 7946), KML 2.2 and GPX 1.1. Heights are ellipsoidal (WGS84), or in KML and GPX above the
/// geoid of a grid the user gives (what maps call altitude), as the files say. Every file is
/// written atomically.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/core/geodetic.hpp"
#include "nav4d/geo/geoid.hpp"

namespace nav4d::geo {

/// One point of a track.
struct TrackPoint {
  double t_s = 0.0;  ///< seconds on the recording's clock
  Geodetic g;
  Eigen::Vector3d ecef = Eigen::Vector3d::Zero();  ///< m
  double sigma_h_m = 0.0;                          ///< horizontal 1-sigma, m (0: unknown)
};

/// trajectory_geodetic.csv: t_s, lat_deg, lon_deg, h_ellipsoid_m, ecef_x_m, ecef_y_m, ecef_z_m,
/// sigma_h_m (one row per point, full precision).
void write_geodetic_csv(const std::filesystem::path& file, const std::vector<TrackPoint>& track);

/// Options of the track files meant for maps.
struct TrackFileOptions {
  std::string name = "nav4d track";
  double min_interval_s = 0.1;  ///< points closer in time than this are left out (the last is kept)
  /// UTC (seconds since 1970) of the recording clock's zero, when known: GPX and KML then carry
  /// time stamps.
  std::optional<double> utc_at_clock_zero_s;
  /// KML and GPX heights above this geoid (h - N) instead of the ellipsoid; GeoJSON and the CSV
  /// stay ellipsoidal (RFC 7946 defines its heights over the WGS84 ellipsoid).
  std::shared_ptr<const GeoidGrid> geoid;
};

/// track.geojson: a FeatureCollection with one LineString of [lon, lat, h].
void write_geojson(const std::filesystem::path& file, const std::vector<TrackPoint>& track,
                   const TrackFileOptions& options = {});
/// track.kml: a Placemark with a LineString (altitudeMode absolute; heights ellipsoidal, or
/// above options.geoid: KML's "absolute" is above sea level).
void write_kml(const std::filesystem::path& file, const std::vector<TrackPoint>& track,
               const TrackFileOptions& options = {});
/// track.gpx: one trk with one trkseg (ele ellipsoidal or above options.geoid, stated in the desc).
void write_gpx(const std::filesystem::path& file, const std::vector<TrackPoint>& track,
               const TrackFileOptions& options = {});

}  // namespace nav4d::geo
