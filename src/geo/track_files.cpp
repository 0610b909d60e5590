/// @file
/// @brief Writers of the geographic track files.
#include "nav4d/geo/track_files.hpp"

#include <cmath>
#include <ctime>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/format.hpp"

namespace nav4d::geo {
namespace {

/// The points at least min_interval_s apart, and the last one.
std::vector<const TrackPoint*> thinned(const std::vector<TrackPoint>& track, double min_interval_s) {
  std::vector<const TrackPoint*> out;
  for (std::size_t i = 0; i < track.size(); ++i) {
    const bool last = i + 1 == track.size();
    if (out.empty() || last || track[i].t_s - out.back()->t_s >= min_interval_s - 1e-6) out.push_back(&track[i]);
  }
  return out;
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    switch (ch) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += ch;
    }
  }
  return o;
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    if (ch == '"' || ch == '\\') o += '\\';
    if (static_cast<unsigned char>(ch) < 0x20) continue;
    o += ch;
  }
  return o;
}

/// ISO 8601 UTC with milliseconds.
std::string iso_utc(double utc_s) {
  const double whole = std::floor(utc_s);
  const auto t = static_cast<std::time_t>(whole);
  std::tm tm{};
  gmtime_r(&t, &tm);
  const int ms = std::min(999, static_cast<int>(std::lround((utc_s - whole) * 1000.0)));
  std::ostringstream o;
  o << std::put_time(&tm, "%Y-%m-%dT%H:%M:%S") << '.' << std::setw(3) << std::setfill('0') << ms << 'Z';
  return o.str();
}

/// What the KML and GPX heights are, and the height of a point in them.
std::string height_kind(const TrackFileOptions& o) {
  return o.geoid ? "above the geoid of " + o.geoid->file().filename().string() : "above the WGS84 ellipsoid";
}

double map_height(const TrackFileOptions& o, const TrackPoint& p) {
  return o.geoid ? p.g.h_m - o.geoid->undulation_m(p.g.lat_deg, p.g.lon_deg) : p.g.h_m;
}

std::string deg(double v) { return fmt_num(v, 9); }
std::string metres(double v) { return fmt_num(v, 3); }

}  // namespace

void write_geodetic_csv(const std::filesystem::path& file, const std::vector<TrackPoint>& track) {
  write_file_atomically(file, [&](std::ostream& o) {
    o << "t_s,lat_deg,lon_deg,h_ellipsoid_m,ecef_x_m,ecef_y_m,ecef_z_m,sigma_h_m\n";
    for (const auto& p : track) {
      o << fmt_num(p.t_s) << ',' << deg(p.g.lat_deg) << ',' << deg(p.g.lon_deg) << ',' << metres(p.g.h_m) << ','
        << metres(p.ecef.x()) << ',' << metres(p.ecef.y()) << ',' << metres(p.ecef.z()) << ',' << metres(p.sigma_h_m)
        << '\n';
    }
  });
}

void write_geojson(const std::filesystem::path& file, const std::vector<TrackPoint>& track,
                   const TrackFileOptions& options) {
  const auto pts = thinned(track, options.min_interval_s);
  write_file_atomically(file, [&](std::ostream& o) {
    o << "{\"type\":\"FeatureCollection\",\"features\":[{\"type\":\"Feature\",\"properties\":{\"name\":\""
      << json_escape(options.name) << "\",\"height\":\"ellipsoidal (WGS84), m\"},\"geometry\":{\"type\":\"LineString\","
      << "\"coordinates\":[";
    for (std::size_t i = 0; i < pts.size(); ++i) {
      o << (i ? "," : "") << '[' << deg(pts[i]->g.lon_deg) << ',' << deg(pts[i]->g.lat_deg) << ','
        << metres(pts[i]->g.h_m) << ']';
    }
    o << "]}}]}\n";
  });
}

void write_kml(const std::filesystem::path& file, const std::vector<TrackPoint>& track,
               const TrackFileOptions& options) {
  const auto pts = thinned(track, options.min_interval_s);
  write_file_atomically(file, [&](std::ostream& o) {
    o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n"
      << "<name>" << xml_escape(options.name) << "</name>\n<Placemark>\n<name>" << xml_escape(options.name)
      << "</name>\n<description>heights " << xml_escape(height_kind(options)) << "</description>\n"
      << "<LineString>\n<altitudeMode>absolute</altitudeMode>\n<coordinates>\n";
    for (const auto* p : pts) {
      o << deg(p->g.lon_deg) << ',' << deg(p->g.lat_deg) << ',' << metres(map_height(options, *p)) << '\n';
    }
    o << "</coordinates>\n</LineString>\n</Placemark>\n</Document>\n</kml>\n";
  });
}

void write_gpx(const std::filesystem::path& file, const std::vector<TrackPoint>& track,
               const TrackFileOptions& options) {
  const auto pts = thinned(track, options.min_interval_s);
  write_file_atomically(file, [&](std::ostream& o) {
    o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<gpx version=\"1.1\" creator=\"nav4d\" xmlns=\"http://www.topografix.com/GPX/1/1\">\n"
      << "<trk>\n<name>" << xml_escape(options.name) << "</name>\n"
      << "<desc>ele: height " << xml_escape(height_kind(options)) << ", m</desc>\n<trkseg>\n";
    for (const auto* p : pts) {
      o << "<trkpt lat=\"" << deg(p->g.lat_deg) << "\" lon=\"" << deg(p->g.lon_deg) << "\"><ele>"
        << metres(map_height(options, *p)) << "</ele>";
      if (options.utc_at_clock_zero_s) o << "<time>" << iso_utc(*options.utc_at_clock_zero_s + p->t_s) << "</time>";
      o << "</trkpt>\n";
    }
    o << "</trkseg>\n</trk>\n</gpx>\n";
  });
}

}  // namespace nav4d::geo
