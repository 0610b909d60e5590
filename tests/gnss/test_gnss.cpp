/// @file
/// @brief GNSS readers (CSV, NMEA, comma2k19 arrays made here) and the GNSS/INS fusion on the
/// simulated drive, whose latency, lever arm and outages are known.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "nav4d/core/error.hpp"
#include "nav4d/eval/trajectory_metrics.hpp"
#include "nav4d/geo/geodesy.hpp"
#include "nav4d/gnss/gnss_inertial.hpp"
#include "nav4d/io/gnss_io.hpp"
#include "nav4d/io/recording_io.hpp"
#include "nav4d/sim/drive_simulator.hpp"
#include "support/temp_dir.hpp"

namespace nav4d {
namespace {

// ---------------------------------------------------------------------------------------------
// Readers

TEST(GnssCsv, ReadsFixesWithOptionalColumns) {
  const auto dir = test::fresh_dir();
  test::write_text(dir / "f.csv",
                   "t_s,lat_deg,lon_deg,h_m,sigma_h_m,sigma_v_m,speed_mps,course_deg\n"
                   "10.0,37.7210,-122.4723,31.6,0.8,1.5,12.0,90\n"
                   "10.1,37.7211,-122.4722,31.7,0.8,1.5,12.1,91\n");
  const io::GnssLog log = io::read_gnss(dir / "f.csv");
  ASSERT_EQ(log.fixes.size(), 2u);
  EXPECT_EQ(log.format, "csv");
  EXPECT_EQ(log.fixes[1].t_ns, 10'100'000'000);
  EXPECT_DOUBLE_EQ(log.fixes[0].sigma_h_m, 0.8);
  EXPECT_NEAR(log.fixes[0].course_rad, M_PI / 2, 1e-12);
  // Short names, no sigmas.
  test::write_text(dir / "g.csv", "t,lat,lon,h\n1,10,20,30\n2,10.0001,20,30\n");
  EXPECT_EQ(io::read_gnss_csv(dir / "g.csv").fixes[0].sigma_h_m, 0.0);
}

TEST(GnssCsv, BadFixesNameLineAndField) {
  const auto dir = test::fresh_dir();
  const std::string head = "t_s,lat_deg,lon_deg,h_m,sigma_h_m\n1.0,37.7,-122.4,30,1\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"2.0,nan,-122.4,30,1\n", "lat_deg"},    {"2.0,0,0,30,1\n", "lat_deg"},
      {"2.0,91,-122.4,30,1\n", "lat_deg"},     {"2.0,37.7,-190,30,1\n", "lon_deg"},
      {"2.0,37.7,-122.4,30,0\n", "sigma_h_m"}, {"2.0,37.7,-122.4,30,-1\n", "sigma_h_m"},
      {"0.5,37.7,-122.4,30,1\n", "t_s"},       {"2.0,37.7,-122.4,1e7,1\n", "h_m"}};
  for (const auto& [row, field] : cases) {
    test::write_text(dir / "f.csv", head + row);
    try {
      (void)io::read_gnss_csv(dir / "f.csv");
      ADD_FAILURE() << "accepted " << row;
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), 3u) << row;
      EXPECT_EQ(e.field(), field) << row << ": " << e.what();
    }
  }
  test::write_text(dir / "f.csv", "t_s,lat_deg,lon,height,bogus\n");
  EXPECT_THROW((void)io::read_gnss_csv(dir / "f.csv"), ParseError);
  test::write_text(dir / "f.csv", "t_s,lat_deg,lon_deg\n1,2,3\n");
  EXPECT_THROW((void)io::read_gnss_csv(dir / "f.csv"), ParseError);  // no h_m
}

/// "$BODY*HH" with the right checksum.
std::string nmea(const std::string& body) {
  unsigned sum = 0;
  for (char ch : body) sum ^= static_cast<unsigned char>(ch);
  char hex[3];
  std::snprintf(hex, sizeof hex, "%02X", sum);
  return "$" + body + "*" + hex + "\n";
}

TEST(Nmea, ReadsGgaWithRmcAndSkipsBadSentences) {
  const auto dir = test::fresh_dir();
  std::string text;
  text += nmea("GPGGA,161448.30,3743.2599,N,12228.3383,W,1,12,0.8,65.2,M,-32.1,M,,");
  text += nmea("GPRMC,161448.30,A,3743.2599,N,12228.3383,W,15.55,2.1,020818,,,A");
  text += nmea("GPGSA,A,3,01,02,03,04,,,,,,,,,1.5,0.8,1.2");
  text += "$GPGGA,161448.40,3743.2600,N,12228.3383,W,1,12,0.8,65.2,M,-32.1,M,,*00\n";  // wrong checksum
  text += nmea("GPGGA,161448.50,,,,,0,00,,,M,,M,,");                                   // no fix
  text += nmea("GPGGA,161448.60,3743.2610,S,12228.3383,E,2,12,1.0,65.0,M,-32.1,M,,");
  text += nmea("GPVTG,3.0,T,,M,30.0,N,55.56,K,A");
  test::write_text(dir / "log.nmea", text);
  const io::GnssLog log = io::read_gnss(dir / "log.nmea", 100.0);
  EXPECT_EQ(log.format, "nmea");
  ASSERT_EQ(log.fixes.size(), 2u);
  EXPECT_EQ(log.skipped, 2u);
  const auto& f = log.fixes[0];
  EXPECT_NEAR(f.position.lat_deg, 37.0 + 43.2599 / 60.0, 1e-9);
  EXPECT_NEAR(f.position.lon_deg, -(122.0 + 28.3383 / 60.0), 1e-9);
  EXPECT_NEAR(f.position.h_m, 65.2 - 32.1, 1e-9);  // altitude + geoid separation: ellipsoidal
  EXPECT_NEAR(f.sigma_h_m, 1.6, 1e-12);            // 2 m x HDOP
  EXPECT_NEAR(f.speed_mps, 15.55 * 0.514444, 1e-9);
  EXPECT_NEAR(f.course_rad, 2.1 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(static_cast<double>(f.t_ns) * 1e-9, 16 * 3600 + 14 * 60 + 48.3 + 100.0, 1e-6);
  EXPECT_LT(log.fixes[1].position.lat_deg, 0.0);
  EXPECT_NEAR(log.fixes[1].speed_mps, 55.56 / 3.6, 1e-9);
  test::write_text(dir / "bad.nmea", "$GPGGA,1*00\n");
  EXPECT_THROW((void)io::read_nmea(dir / "bad.nmea"), ParseError);
}

/// A NumPy v1.0 .npy file of float64.
void write_npy(const std::filesystem::path& p, const std::vector<double>& data, std::size_t rows, std::size_t cols,
               bool fortran) {
  std::string header = "{'descr': '<f8', 'fortran_order': " + std::string(fortran ? "True" : "False") + ", 'shape': (" +
                       std::to_string(rows) + (cols ? ", " + std::to_string(cols) : ",") + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::filesystem::create_directories(p.parent_path());
  std::ofstream o(p, std::ios::binary);
  o.write("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  o.put(static_cast<char>(len & 0xff)).put(static_cast<char>(len >> 8));
  o << header;
  o.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size() * 8));
}

/// A tiny comma2k19 segment: 2 s of IMU at 100 Hz (column-major arrays as in the dataset), fixes at
/// 10 Hz, CAN speed, and a pose.
std::filesystem::path make_segment(const std::filesystem::path& root, bool fortran_imu = true) {
  const auto seg = root / "Example" / "route|2018" / "40";
  const auto log = seg / "processed_log";
  const std::size_t n = 200;
  std::vector<double> t(n), acc(3 * n), gyr(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = 100.0 + 0.01 * static_cast<double>(i);
    const double a[3] = {0.1, 0.0, -9.8}, w[3] = {0.0, 0.0, 0.01};
    for (std::size_t k = 0; k < 3; ++k) {
      (fortran_imu ? acc[k * n + i] : acc[i * 3 + k]) = a[k];
      (fortran_imu ? gyr[k * n + i] : gyr[i * 3 + k]) = w[k];
    }
  }
  write_npy(log / "IMU" / "accelerometer" / "t", t, n, 0, false);
  write_npy(log / "IMU" / "accelerometer" / "value", acc, n, 3, fortran_imu);
  write_npy(log / "IMU" / "gyro" / "t", t, n, 0, false);
  write_npy(log / "IMU" / "gyro" / "value", gyr, n, 3, fortran_imu);
  std::vector<double> tf, fix;
  for (int i = 0; i < 19; ++i) {
    tf.push_back(100.05 + 0.1 * i);
    for (double v : {37.721 + 1e-5 * i, -122.4723, 8.0, 1533226488299.0 + 100.0 * i, 33.0, 2.0}) fix.push_back(v);
  }
  write_npy(log / "GNSS" / "live_gnss_ublox" / "t", tf, tf.size(), 0, false);
  write_npy(log / "GNSS" / "live_gnss_ublox" / "value", fix, tf.size(), 6, false);
  write_npy(log / "CAN" / "speed" / "t", tf, tf.size(), 0, false);
  write_npy(log / "CAN" / "speed" / "value", std::vector<double>(tf.size(), 8.0), tf.size(), 1, false);
  const geo::LocalFrame enu({37.721, -122.4723, 33.0});
  std::vector<double> ft, fg, fp, fv, fq;
  for (int i = 0; i < 20; ++i) {
    ft.push_back(100.0 + 0.05 * i);
    fg.push_back(2012.0);
    fg.push_back(ft.back() + 357697.849502);
    const Eigen::Vector3d p = enu.ecef_from_enu({0.0, 0.4 * i, 0.0});
    fp.insert(fp.end(), {p.x(), p.y(), p.z()});
    const Eigen::Vector3d v = enu.r_ecef_enu() * Eigen::Vector3d(0, 8, 0);
    fv.insert(fv.end(), {v.x(), v.y(), v.z()});
    fq.insert(fq.end(), {1.0, 0.0, 0.0, 0.0});
  }
  write_npy(seg / "global_pose" / "frame_times", ft, ft.size(), 0, false);
  write_npy(seg / "global_pose" / "frame_gps_times", fg, ft.size(), 2, false);
  write_npy(seg / "global_pose" / "frame_positions", fp, ft.size(), 3, false);
  write_npy(seg / "global_pose" / "frame_velocities", fv, ft.size(), 3, false);
  write_npy(seg / "global_pose" / "frame_orientations", fq, ft.size(), 4, false);
  return seg;
}

TEST(Comma2k19, ReadsASegmentWithColumnMajorArrays) {
  const auto dir = test::fresh_dir();
  make_segment(dir);
  const imu::Recording rec = io::read_recording(dir);  // the segment is found below the folder
  EXPECT_EQ(rec.format, imu::RecordingFormat::kComma2k19);
  ASSERT_EQ(rec.imu.size(), 200u);
  EXPECT_DOUBLE_EQ(rec.imu[5].accel_mps2.x(), 0.1);  // column-major honoured
  EXPECT_DOUBLE_EQ(rec.imu[5].accel_mps2.z(), -9.8);
  EXPECT_DOUBLE_EQ(rec.imu[5].gyro_radps.z(), 0.01);
  ASSERT_EQ(rec.gnss.size(), 19u);
  ASSERT_TRUE(rec.gnss[0].epoch_t_ns.has_value());
  EXPECT_EQ(rec.speed.size(), 19u);
  ASSERT_TRUE(rec.datum.has_value());
  EXPECT_DOUBLE_EQ(rec.datum->lat_deg, 37.721);
  ASSERT_EQ(rec.truth.size(), 20u);
  EXPECT_NEAR(rec.truth[10].p_world.y(), 4.0, 1e-6);  // ENU at the first fix (same place)
  EXPECT_NEAR(rec.truth[10].v_world->y(), 8.0, 1e-6);
}

TEST(Comma2k19, BadArraysNameTheFile) {
  const auto dir = test::fresh_dir();
  const auto seg = make_segment(dir);
  write_npy(seg / "processed_log" / "IMU" / "gyro" / "value", std::vector<double>(300, 0.0), 100, 3, true);
  try {
    (void)io::read_comma2k19(seg);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("gyro"), std::string::npos) << e.what();
  }
  // A float32 array: the dtype is named.
  {
    std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (200, 3), }";
    while ((10 + header.size() + 1) % 64 != 0) header += ' ';
    header += '\n';
    std::string bytes("\x93NUMPY\x01\x00", 8);
    bytes += static_cast<char>(header.size());
    bytes += '\0';
    bytes += header;
    bytes += std::string(200 * 3 * 4, '\0');
    std::ofstream(seg / "processed_log" / "IMU" / "gyro" / "value", std::ios::binary) << bytes;
  }
  try {
    (void)io::read_comma2k19(seg);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.field(), "descr") << e.what();
  }
  // Shapes that are no sizes: a negative dimension (which std::stoull would wrap to 2^64 - 1),
  // trailing junk, and 2^61 + 1 rows, whose byte count wraps to 8 and would match one value.
  const auto shaped = [](const std::string& shape, std::size_t data_bytes) {
    std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': " + shape + ", }";
    while ((10 + header.size() + 1) % 64 != 0) header += ' ';
    header += '\n';
    std::string bytes("\x93NUMPY\x01\x00", 8);
    bytes += static_cast<char>(header.size());
    bytes += '\0';
    return bytes + header + std::string(data_bytes, '\0');
  };
  for (const auto& [shape, data_bytes] : {std::pair<std::string, std::size_t>{"(-1,)", 8},
                                          {"(3x,)", 24},
                                          {"(2305843009213693953,)", 8},
                                          {"(4294967296, 4294967297)", 8}}) {
    std::ofstream(seg / "processed_log" / "IMU" / "gyro" / "t", std::ios::binary) << shaped(shape, data_bytes);
    try {
      (void)io::read_comma2k19(seg);
      ADD_FAILURE() << shape << " was read";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.field(), "shape") << shape << ": " << e.what();
    }
  }
  EXPECT_THROW((void)io::read_comma2k19(dir / "nothing"), IoError);
}

// ---------------------------------------------------------------------------------------------
// Fusion on the simulated drive

struct DriveScore {
  double h_median = 0, h_p95 = 0, v_median = 0, yaw_median = 0;
  gnss::GnssStats stats;
  eval::LocalFrameErrors errors;
};

DriveScore score_drive(const sim::DriveSettings& d, gnss::GnssSettings g, bool smooth = false) {
  const imu::Recording rec = sim::simulate_drive(d);
  imu::PositionerSettings ps;
  ps.c = 299792458.0;
  ps.use_mag = false;
  const gnss::GnssResult r = gnss::run_gnss_inertial(rec, ps, g, smooth);
  StampedTrajectory ref, est;
  for (std::size_t i = 0; i < rec.truth.size(); i += 10) {
    ref.push_back({rec.truth[i].t_ns, rec.truth[i].p_world, rec.truth[i].q_world_body});
  }
  for (const auto& p : r.trajectory.poses) est.push_back({p.t_ns, p.p, p.q_world_body});
  DriveScore s;
  s.errors = eval::local_frame_errors(ref, est);
  s.h_median = s.errors.horizontal_m.median;
  s.h_p95 = s.errors.horizontal_p95_m;
  s.v_median = s.errors.vertical_m.median;
  s.yaw_median = s.errors.yaw_deg.median;
  s.stats = r.stats;
  return s;
}

TEST(GnssFusion, BeatsTheFixesOnASimulatedDrive) {
  for (std::uint64_t seed : {1u, 2u}) {
    sim::DriveSettings d;
    d.seed = seed;
    gnss::GnssSettings g;
    g.latency_s = d.fix_latency_s;
    g.default_sigma_h_m = d.fix_sigma_h_m;
    g.default_sigma_v_m = d.fix_sigma_v_m;
    const DriveScore s = score_drive(d, g);
    // The fixes' own horizontal error: a Rayleigh median of 1.18 sigma = 0.59 m.
    EXPECT_LT(s.h_median, 0.35) << "seed " << seed;
    EXPECT_LT(s.h_p95, 0.8) << "seed " << seed;
    EXPECT_LT(s.yaw_median, 0.5) << "seed " << seed;
    EXPECT_GT(s.stats.used, 550u);
    EXPECT_GT(s.stats.speed_updates, 500u);
    EXPECT_NEAR(s.stats.speed_scale, 1.0, 0.02);
  }
}

TEST(GnssFusion, RecoversTheLatencyAndCompensatesIt) {
  // The velocity's delay (fix speed against the vehicle speed) comes within 12 ms on every
  // seed; the position's (the likelihood of the position innovations) within 30 ms here
  // (docs/gnss.md: the 5 ms is not reached).
  for (const std::uint64_t seed : {3u, 6u, 7u}) {
    sim::DriveSettings d;
    d.seed = seed;
    d.fix_latency_s = 0.15;
    gnss::GnssSettings g;
    g.default_sigma_h_m = d.fix_sigma_h_m;
    g.default_sigma_v_m = d.fix_sigma_v_m;
    const DriveScore est = score_drive(d, g);
    EXPECT_EQ(est.stats.latency_source, gnss::LatencySource::kEstimated);
    EXPECT_NEAR(est.stats.velocity_latency_s, 0.15, 0.012) << "seed " << seed;
    EXPECT_NEAR(est.stats.latency_s, 0.15, 0.03) << "seed " << seed;
    // Uncompensated, 0.15 s at 15 m/s shows along the track; compensated, it mostly goes.
    gnss::GnssSettings gn = g;
    gn.latency_s = 0.0;
    const DriveScore ignored = score_drive(d, gn);
    EXPECT_GT(ignored.errors.along_track_m.median, 1.5) << "seed " << seed;
    EXPECT_LT(est.h_median, 0.5) << "seed " << seed;
    // Set to the true value, as good as a drive without latency.
    sim::DriveSettings d0 = d;
    d0.fix_latency_s = 0.0;
    gnss::GnssSettings g0 = g;
    g0.latency_s = 0.0;
    gnss::GnssSettings gt = g;
    gt.latency_s = 0.15;
    EXPECT_LT(score_drive(d, gt).h_median, score_drive(d0, g0).h_median + 0.1) << "seed " << seed;
  }
}

TEST(GnssFusion, AppliesTheLeverArm) {
  sim::DriveSettings d;
  d.seed = 4;
  d.lever_arm_m = {1.5, 0.6, 1.2};
  gnss::GnssSettings g;
  g.latency_s = d.fix_latency_s;
  const DriveScore without = score_drive(d, g);
  g.lever_arm_m = d.lever_arm_m;
  const DriveScore with = score_drive(d, g);
  EXPECT_LT(with.h_median, 0.35);
  EXPECT_GT(without.h_median, with.h_median + 0.5);
}

TEST(GnssFusion, HoldsThroughAnOutage) {
  sim::DriveSettings d;
  d.seed = 5;
  gnss::GnssSettings g;
  g.latency_s = d.fix_latency_s;
  g.outages = {{25.0, 10.0}};
  const DriveScore s = score_drive(d, g);
  EXPECT_GT(s.stats.in_outage, 90u);
  double worst = 0.0;
  for (std::size_t k = 0; k < s.errors.t_s.size(); ++k) {
    if (s.errors.t_s[k] >= 25.0 && s.errors.t_s[k] <= 35.0) worst = std::max(worst, s.errors.horizontal_series_m[k]);
  }
  EXPECT_LT(worst, 3.0);
  EXPECT_GT(worst, 0.0);
}

TEST(GnssFusion, RejectsFixesOffTheImuClock) {
  sim::DriveSettings d;
  d.duration_s = 10.0;
  imu::Recording rec = sim::simulate_drive(d);
  for (auto& f : rec.gnss) f.t_ns += 3'600'000'000'000;  // an hour later
  imu::PositionerSettings ps;
  ps.c = 299792458.0;
  try {
    (void)gnss::run_gnss_inertial(rec, ps, {});
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("do not overlap"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)gnss::parse_outage("20"), InvalidArgument);
  EXPECT_THROW((void)gnss::parse_outage("20:-1"), InvalidArgument);
  EXPECT_DOUBLE_EQ(gnss::parse_outage("20:10").duration_s, 10.0);
}

}  // namespace
}  // namespace nav4d
