/// @file
/// @brief Geodesy against closed forms and round trips; the track files against their formats.
#include <gtest/gtest.h>

#include <gmock/gmock.h>

#include <Eigen/Dense>
#include <bit>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "nav4d/core/error.hpp"
#include "nav4d/geo/geodesy.hpp"
#include "nav4d/geo/geoid.hpp"
#include "nav4d/geo/track_files.hpp"
#include "support/temp_dir.hpp"

namespace nav4d {
namespace {

TEST(Geodesy, EquatorAndPolesInClosedForm) {
  const Eigen::Vector3d e = geo::ecef_from_geodetic({0.0, 0.0, 0.0});
  EXPECT_NEAR(e.x(), 6378137.0, 1e-6);  // WGS84 semi-major axis
  EXPECT_NEAR(e.y(), 0.0, 1e-6);
  const Eigen::Vector3d n = geo::ecef_from_geodetic({90.0, 0.0, 0.0});
  EXPECT_NEAR(n.z(), 6356752.314245, 1e-5);  // semi-minor axis
  const Eigen::Vector3d w = geo::ecef_from_geodetic({0.0, 90.0, 100.0});
  EXPECT_NEAR(w.y(), 6378237.0, 1e-6);
}

TEST(Geodesy, RoundTripsBelowAMillimetre) {
  for (const Geodetic& g : {Geodetic{37.721, -122.4723, 31.6}, Geodetic{-33.9, 151.2, 58.0}, Geodetic{89.9, 10.0, 5.0},
                            Geodetic{-89.99, -179.9, -50.0}, Geodetic{0.0, 180.0, 8000.0}}) {
    const Geodetic back = geo::geodetic_from_ecef(geo::ecef_from_geodetic(g));
    EXPECT_LT((geo::ecef_from_geodetic(back) - geo::ecef_from_geodetic(g)).norm(), 1e-3);
    EXPECT_NEAR(back.h_m, g.h_m, 1e-3);
    const geo::LocalFrame enu(g);
    EXPECT_LT(enu.enu_from_geodetic(g).norm(), 1e-6);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(1000.0, -2000.0, 30.0), Eigen::Vector3d(-5e4, 3e4, -100.0)}) {
      EXPECT_LT((enu.enu_from_geodetic(enu.geodetic_from_enu(p)) - p).norm(), 1e-3);
      EXPECT_LT((enu.enu_from_ecef(enu.ecef_from_enu(p)) - p).norm(), 1e-6);
    }
    // R_ecef_enu is a rotation whose third column is the ellipsoid's normal (up).
    const Eigen::Matrix3d r = enu.r_ecef_enu();
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  }
}

TEST(Geodesy, UpIsTheHeightDirection) {
  const geo::LocalFrame enu({48.15, 11.57, 520.0});
  const Eigen::Vector3d p = enu.enu_from_geodetic({48.15, 11.57, 620.0});
  EXPECT_NEAR(p.z(), 100.0, 1e-6);
  EXPECT_NEAR(p.head<2>().norm(), 0.0, 1e-6);
  // One arc-second of latitude northwards is about 30.9 m there.
  const Eigen::Vector3d q = enu.enu_from_geodetic({48.15 + 1.0 / 3600.0, 11.57, 520.0});
  EXPECT_NEAR(q.y(), 30.89, 0.05);
  EXPECT_NEAR(q.x(), 0.0, 1e-3);
}

TEST(Geodesy, NormalGravityAndEarthRate) {
  EXPECT_NEAR(geo::normal_gravity({0.0, 0.0, 0.0}), 9.7803253359, 1e-6);   // WGS84 at the equator
  EXPECT_NEAR(geo::normal_gravity({90.0, 0.0, 0.0}), 9.8321849378, 1e-6);  // and at the pole
  EXPECT_LT(geo::normal_gravity({45.0, 0.0, 1000.0}), geo::normal_gravity({45.0, 0.0, 0.0}));
  const Eigen::Vector3d w = geo::LocalFrame({30.0, 0.0, 0.0}).earth_rate_enu();
  EXPECT_NEAR(w.norm(), geo::kEarthRateRadps, 1e-12);
  EXPECT_NEAR(w.z(), geo::kEarthRateRadps * 0.5, 1e-12);
  EXPECT_EQ(w.x(), 0.0);
}

TEST(Geodesy, ParsesAndRejectsDatums) {
  const Geodetic g = geo::parse_geodetic("37.721,-122.4723,31.6");
  EXPECT_DOUBLE_EQ(g.lat_deg, 37.721);
  EXPECT_DOUBLE_EQ(g.lon_deg, -122.4723);
  EXPECT_DOUBLE_EQ(g.h_m, 31.6);
  for (const char* bad : {"", "37.7", "37.7,-122.4", "91,0,0", "0,181,0", "a,b,c", "1,2,3,4", "nan,0,0", "0,0,1e9"}) {
    EXPECT_THROW((void)geo::parse_geodetic(bad), InvalidArgument) << bad;
  }
  EXPECT_THROW(geo::LocalFrame({95.0, 0.0, 0.0}), InvalidArgument);
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(TrackFiles, WritesEveryFormat) {
  const auto dir = test::fresh_dir();
  const geo::LocalFrame enu({37.721, -122.4723, 31.6});
  std::vector<geo::TrackPoint> track;
  for (int i = 0; i <= 100; ++i) {
    geo::TrackPoint p;
    p.t_s = 0.05 * i;
    p.ecef = enu.ecef_from_enu({static_cast<double>(i), 2.0 * i, 0.0});
    p.g = geo::geodetic_from_ecef(p.ecef);
    p.sigma_h_m = 0.5;
    track.push_back(p);
  }
  geo::write_geodetic_csv(dir / "g.csv", track);
  geo::TrackFileOptions o;
  o.utc_at_clock_zero_s = 1533226488.3;
  geo::write_geojson(dir / "t.geojson", track, o);
  geo::write_kml(dir / "t.kml", track, o);
  geo::write_gpx(dir / "t.gpx", track, o);
  const std::string csv = slurp(dir / "g.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 102);  // header + 101 rows
  EXPECT_NE(csv.find("t_s,lat_deg,lon_deg,h_ellipsoid_m,ecef_x_m"), std::string::npos);
  // Thinned to 0.1 s: 51 points, the last one kept.
  const std::string gpx = slurp(dir / "t.gpx");
  std::size_t n = 0;
  for (std::size_t at = gpx.find("<trkpt"); at != std::string::npos; at = gpx.find("<trkpt", at + 1)) ++n;
  EXPECT_EQ(n, 51u);
  EXPECT_NE(gpx.find("<time>2018-08-02T16:14:48.300Z</time>"), std::string::npos);
  EXPECT_NE(slurp(dir / "t.geojson").find("\"LineString\""), std::string::npos);
  EXPECT_NE(slurp(dir / "t.kml").find("<coordinates>"), std::string::npos);
}

/// gpsbabel (Debian) reads the GPX and KML back: an independent check of both formats.
TEST(TrackFiles, GpsbabelReadsGpxAndKml) {
  if (std::system("command -v gpsbabel > /dev/null 2>&1") != 0) GTEST_SKIP() << "gpsbabel is not installed";
  const auto dir = test::fresh_dir();
  const geo::LocalFrame enu({37.721, -122.4723, 31.6});
  std::vector<geo::TrackPoint> track;
  for (int i = 0; i < 20; ++i) {
    geo::TrackPoint p;
    p.t_s = 0.5 * i;
    p.ecef = enu.ecef_from_enu({10.0 * i, 0.0, 0.0});
    p.g = geo::geodetic_from_ecef(p.ecef);
    track.push_back(p);
  }
  geo::TrackFileOptions o;
  o.utc_at_clock_zero_s = 1.5e9;
  geo::write_gpx(dir / "t.gpx", track, o);
  geo::write_kml(dir / "t.kml", track, o);
  for (const auto& [fmt, file] : {std::pair{"gpx", "t.gpx"}, std::pair{"kml", "t.kml"}}) {
    const auto out = dir / (std::string(fmt) + ".csv");
    const std::string cmd = "gpsbabel -t -i " + std::string(fmt) + " -f '" + (dir / file).string() +
                            "' -x transform,wpt=trk -o unicsv -F '" + out.string() + "' 2> '" + (dir / "err").string() +
                            "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << slurp(dir / "err");
    const std::string csv = slurp(out);
    EXPECT_GE(std::count(csv.begin(), csv.end(), '\n'), 20) << fmt << ":\n" << csv;
    EXPECT_NE(csv.find("37.721"), std::string::npos) << csv;
  }
}

}  // namespace
}  // namespace nav4d

namespace nav4d {
namespace {

/// A GTX grid file: the header big-endian, then the values row by row from the south-west.
void write_gtx(const std::filesystem::path& file, double lat0, double lon0, double dlat, double dlon, int rows,
               int cols, const std::function<float(int, int)>& value, std::size_t drop_bytes = 0) {
  std::string bytes;
  const auto put = [&](std::uint64_t v, int n) {
    for (int k = n - 1; k >= 0; --k) bytes += static_cast<char>((v >> (8 * k)) & 0xFFU);
  };
  for (const double d : {lat0, lon0, dlat, dlon}) put(std::bit_cast<std::uint64_t>(d), 8);
  put(static_cast<std::uint32_t>(rows), 4);
  put(static_cast<std::uint32_t>(cols), 4);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) put(std::bit_cast<std::uint32_t>(value(r, c)), 4);
  }
  bytes.resize(bytes.size() - drop_bytes);
  std::ofstream(file, std::ios::binary) << bytes;
}

TEST(Geoid, BilinearBetweenGridPointsIsExactForAPlane) {
  const auto d = test::fresh_dir();
  // N = 1 + 2 lat - 0.5 lon on a 1-degree grid from (10 N, 20 E): bilinear interpolation of a
  // plane is the plane.
  const auto plane = [](double lat, double lon) { return 1.0 + 2.0 * lat - 0.5 * lon; };
  write_gtx(d / "g.gtx", 10, 20, 1, 1, 3, 4, [&](int r, int c) { return static_cast<float>(plane(10 + r, 20 + c)); });
  const auto g = geo::GeoidGrid::read_gtx(d / "g.gtx");
  for (const auto& [lat, lon] : {std::pair{10.0, 20.0}, {10.25, 21.5}, {11.9, 22.1}, {12.0, 23.0}}) {
    EXPECT_NEAR(g.undulation_m(lat, lon), plane(lat, lon), 1e-4) << lat << ", " << lon;
  }
  EXPECT_NEAR(g.undulation_m(11.0, 21.0 - 360.0), plane(11, 21), 1e-4);  // longitudes wrap
  EXPECT_THROW((void)g.undulation_m(9.5, 21.0), InvalidArgument);
  EXPECT_THROW((void)g.undulation_m(11.0, 23.5), InvalidArgument);  // east of a grid that does not go round
}

TEST(Geoid, AGlobalGridInterpolatesAcrossTheAntimeridian) {
  const auto d = test::fresh_dir();
  // 4 columns of 90 degrees from -180: column 3 is 90 E, column 0 is 180 W = 180 E.
  write_gtx(d / "w.gtx", -90, -180, 90, 90, 3, 4, [](int, int c) { return c == 3 ? 10.0f : c == 0 ? 20.0f : 0.0f; });
  const auto g = geo::GeoidGrid::read_gtx(d / "w.gtx");
  EXPECT_NEAR(g.undulation_m(0.0, 135.0), 15.0, 1e-5);  // halfway between 90 E and 180
  EXPECT_NEAR(g.undulation_m(0.0, -180.0), 20.0, 1e-5);
  EXPECT_NEAR(g.undulation_m(0.0, 180.0), 20.0, 1e-5);
}

TEST(Geoid, BadGridsAreRefusedNamingTheFileAndField) {
  const auto d = test::fresh_dir();
  const auto ones = [](int, int) { return 1.0f; };
  const auto refused = [](const std::string& field) {
    return ::testing::Throws<ParseError>(::testing::Property(&ParseError::field, field));
  };
  write_gtx(d / "short.gtx", 0, 0, 1, 1, 3, 3, ones, 4);
  EXPECT_THAT([&] { (void)geo::GeoidGrid::read_gtx(d / "short.gtx"); }, refused("size"));
  write_gtx(d / "zero.gtx", 0, 0, 0, 1, 3, 3, ones);
  EXPECT_THAT([&] { (void)geo::GeoidGrid::read_gtx(d / "zero.gtx"); }, refused("spacing"));
  write_gtx(d / "north.gtx", 80, 0, 10, 1, 3, 3, ones);  // rows up to 100 N
  EXPECT_THAT([&] { (void)geo::GeoidGrid::read_gtx(d / "north.gtx"); }, refused("lower-left corner"));
  write_gtx(d / "nan.gtx", 0, 0, 1, 1, 2, 2, [](int r, int) { return r ? std::nanf("") : 1.0f; });
  EXPECT_THAT([&] { (void)geo::GeoidGrid::read_gtx(d / "nan.gtx"); }, refused("value"));
  std::ofstream(d / "tiny.gtx") << "GTX?";
  EXPECT_THAT([&] { (void)geo::GeoidGrid::read_gtx(d / "tiny.gtx"); }, refused("header"));
  EXPECT_THROW((void)geo::GeoidGrid::read_gtx(d / "absent.gtx"), IoError);
  // A cell without a value (VDatum's -88.8888) is refused where it is needed, not elsewhere.
  write_gtx(d / "hole.gtx", 0, 0, 1, 1, 3, 3, [](int r, int c) { return r == 2 && c == 2 ? -88.8888f : 5.0f; });
  const auto g = geo::GeoidGrid::read_gtx(d / "hole.gtx");
  EXPECT_NEAR(g.undulation_m(0.5, 0.5), 5.0, 1e-6);
  EXPECT_THROW((void)g.undulation_m(1.5, 1.5), InvalidArgument);
}

// Debian's proj-data: EGM96 on a 15' grid. Reference values of EGM96: about +17.2 m at (0, 0),
// the Indian Ocean low of about -106 m near (4.7 N, 78.8 E), about -32 m in the San Francisco Bay
// Area (where the comma2k19 drive is).
TEST(Geoid, Egm96OfProjDataHasTheKnownUndulations) {
  const std::filesystem::path file = "/usr/share/proj/egm96_15.gtx";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " not found (Debian package proj-data)";
  const auto g = geo::GeoidGrid::read_gtx(file);
  EXPECT_NEAR(g.undulation_m(0.0, 0.0), 17.2, 0.5);
  EXPECT_LT(g.undulation_m(4.7, 78.8), -100.0);
  EXPECT_NEAR(g.undulation_m(37.4, -122.1), -32.0, 3.0);
  EXPECT_NEAR(g.undulation_m(0.0, 180.0), g.undulation_m(0.0, -180.0), 1e-9);
}

}  // namespace
}  // namespace nav4d
