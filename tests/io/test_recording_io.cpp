/// @file
/// @brief Recording readers: round trips, every bad-input path with file:line, real files.
#include "nav4d/io/recording_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <span>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/sim/walk_simulator.hpp"
#include "support/broad_file.hpp"
#include "support/data_dir.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::io {
namespace {

using test::fresh_dir;
using test::write_text;
using ::testing::HasSubstr;

const char* kImuHeader =
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
    "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";

std::filesystem::path asl_with_imu(const std::string& rows) {
  const auto d = fresh_dir();
  write_text(d / "mav0/imu0/data.csv", std::string(kImuHeader) + rows);
  return d;
}

TEST(AslReader, RoundTripOfSimulatedRecording) {
  sim::WalkSettings w;
  w.duration_s = 10;
  const auto rec = sim::simulate_walk(w);
  const auto d = fresh_dir();
  write_asl(rec, d);
  const auto back = read_asl(d);
  ASSERT_EQ(back.imu.size(), rec.imu.size());
  ASSERT_EQ(back.mag.size(), rec.mag.size());
  ASSERT_EQ(back.truth.size(), rec.truth.size());
  EXPECT_EQ(back.imu[100].t_ns, rec.imu[100].t_ns);
  EXPECT_LT((back.imu[100].accel_mps2 - rec.imu[100].accel_mps2).norm(), 1e-9);
  EXPECT_LT((back.truth[500].p_world - rec.truth[500].p_world).norm(), 1e-8);
  ASSERT_TRUE(back.noise.has_value());
  EXPECT_NEAR(back.noise->accel_random_walk, rec.noise->accel_random_walk, 1e-9);
  // The mav0 folder itself is accepted too.
  EXPECT_EQ(read_asl(d / "mav0").imu.size(), rec.imu.size());
}

TEST(AslSource, ChunksAreTheFolderAndLaterChunksAreChecked) {
  sim::WalkSettings w;
  w.duration_s = 20;
  const auto rec = sim::simulate_walk(w);
  const auto d = fresh_dir();
  write_asl(rec, d);
  const auto whole = read_asl(d);
  for (const std::size_t chunk : {std::size_t{2}, std::size_t{333}, std::size_t{4000}, std::size_t{1} << 16}) {
    AslSource source(d, {}, chunk);
    imu::Recording c;
    std::size_t imu = 0, mag = 0, truth = 0, chunks = 0;
    while (source.next(c)) {
      ++chunks;
      ASSERT_FALSE(c.imu.empty());
      ASSERT_LE(c.imu.size(), chunk);
      for (const auto& s : c.imu) {
        ASSERT_EQ(s.t_ns, whole.imu[imu].t_ns) << "chunk size " << chunk << ", sample " << imu;
        ASSERT_EQ(s.accel_mps2, whole.imu[imu++].accel_mps2);
      }
      for (const auto& m : c.mag) {
        ASSERT_LE(m.t_ns, c.imu.back().t_ns) << "a chunk's magnetometer samples end at its last IMU stamp";
        ASSERT_EQ(m.t_ns, whole.mag[mag++].t_ns);
      }
      for (const auto& g : c.truth) ASSERT_EQ(g.p_world, whole.truth[truth++].p_world);
    }
    EXPECT_EQ(imu, whole.imu.size()) << chunk;
    EXPECT_EQ(mag, whole.mag.size()) << chunk;
    EXPECT_EQ(truth, whole.truth.size()) << chunk;
    EXPECT_EQ(chunks, (whole.imu.size() + chunk - 1) / chunk);
    EXPECT_EQ(source.info().repairs.mag_samples_dropped, whole.repairs.mag_samples_dropped);
    ASSERT_TRUE(source.info().noise.has_value());
  }
  // Later chunks: a gap across a chunk boundary is counted; a value out of range names its sample
  // in the whole recording.
  const auto rows = [](bool bad) {
    std::string text;
    for (int i = 0; i < 100; ++i) {
      const long long t = 1'000'000'000LL + i * 5'000'000LL + (i >= 50 ? 2'000'000'000LL : 0);
      text += std::to_string(t) + ",0.01,0,0,0,0," + (bad && i == 90 ? "1e7" : "9.81") + "\n";
    }
    return text;
  };
  AslSource gaps(asl_with_imu(rows(false)), {}, 50);
  imu::Recording c;
  ASSERT_TRUE(gaps.next(c));
  EXPECT_EQ(gaps.info().repairs.gaps, 0u);
  ASSERT_TRUE(gaps.next(c));
  EXPECT_EQ(gaps.info().repairs.gaps, 1u) << "the 2 s step between the chunks";
  EXPECT_NEAR(gaps.info().repairs.longest_gap_s, 2.005, 1e-9);
  EXPECT_FALSE(gaps.next(c));
  AslSource bad(asl_with_imu(rows(true)), {}, 50);
  ASSERT_TRUE(bad.next(c));
  EXPECT_THAT([&] { (void)bad.next(c); }, ::testing::ThrowsMessage<ParseError>(
                                              ::testing::AllOf(HasSubstr("sample 91"), HasSubstr("accelerometer"))));
}

/// A CSV log with magnetometer columns: 1 kHz, the magnetometer held for 4 rows at a time, an
/// exact duplicate row at 333, a 2 s gap before row 700.
std::string csv_log_text(int bad_row = -1) {
  std::string text =
      "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),"
      "Accelerometer Y (g),Accelerometer Z (g),Magnetometer X (uT),Magnetometer Y (uT),"
      "Magnetometer Z (uT)\n";
  for (int i = 0; i < 1000; ++i) {
    const double t = 0.001 * i + (i >= 700 ? 2.0 : 0.0);
    const std::string row = fmt_num(t, 12) + "," + std::to_string(0.1 * (i % 7)) + ",0,0,0.01,0," +
                            (i == bad_row ? "20000" : "1") + "," + std::to_string(20 + (i / 4) % 9) + ",5,-40\n";
    text += row;
    if (i == 333) text += row;
  }
  return text;
}

TEST(CsvLogSource, ChunksAreTheLogAndLaterChunksAreChecked) {
  const auto d = fresh_dir();
  write_text(d / "log.csv", csv_log_text());
  const auto whole = read_csv_log(d / "log.csv");
  ASSERT_EQ(whole.imu.size(), 1000u);
  EXPECT_EQ(whole.repairs.exact_duplicates_dropped, 1u);
  EXPECT_EQ(whole.repairs.gaps, 1u);
  for (const std::size_t chunk : {std::size_t{2}, std::size_t{7}, std::size_t{300}, std::size_t{1} << 16}) {
    CsvLogSource source(d / "log.csv", {}, chunk);
    imu::Recording c;
    std::size_t imu = 0, mag = 0, chunks = 0;
    while (source.next(c)) {
      ++chunks;
      ASSERT_FALSE(c.imu.empty());
      ASSERT_LE(c.imu.size(), chunk);
      for (const auto& s : c.imu) {
        ASSERT_EQ(s.t_ns, whole.imu[imu].t_ns) << "chunk size " << chunk << ", sample " << imu;
        ASSERT_EQ(s.gyro_radps, whole.imu[imu++].gyro_radps);
      }
      for (const auto& m : c.mag) {
        ASSERT_EQ(m.t_ns, whole.mag[mag].t_ns) << "chunk size " << chunk << ", magnetometer sample " << mag;
        ASSERT_EQ(m.field_ut, whole.mag[mag++].field_ut);
      }
    }
    EXPECT_EQ(imu, whole.imu.size()) << chunk;
    EXPECT_EQ(mag, whole.mag.size()) << chunk;
    EXPECT_EQ(chunks, (whole.imu.size() + chunk - 1) / chunk);
    EXPECT_EQ(source.info().repairs.exact_duplicates_dropped, 1u) << chunk;
    EXPECT_EQ(source.info().repairs.gaps, 1u) << chunk;
    EXPECT_NEAR(source.info().repairs.longest_gap_s, 2.001, 1e-6) << chunk;
    EXPECT_DOUBLE_EQ(source.progress(), 1.0);
  }
  // A value out of range in a later chunk names its sample in the whole log; the header is
  // checked before any chunk.
  write_text(d / "bad.csv", csv_log_text(900));
  CsvLogSource bad(d / "bad.csv", {}, 300);
  imu::Recording c;
  ASSERT_TRUE(bad.next(c));
  EXPECT_THAT(
      [&] {
        while (bad.next(c)) {
        }
      },
      ::testing::ThrowsMessage<ParseError>(::testing::AllOf(HasSubstr("sample 901"), HasSubstr("accelerometer"))));
  write_text(d / "nohead.csv", "a,b,c\n1,2,3\n");
  EXPECT_THAT([&] { CsvLogSource s(d / "nohead.csv"); },
              ::testing::ThrowsMessage<ParseError>(HasSubstr("Gyroscope X")));
}

TEST(AslReader, ErrorsNameFileLineAndField) {
  EXPECT_THAT([] { (void)read_asl(asl_with_imu("1000,0,0,0,0,0,9.8\n2000,0,0,0,0,9.8\n")); },
              ::testing::ThrowsMessage<ParseError>(
                  ::testing::AllOf(HasSubstr("imu0/data.csv:3"), HasSubstr("expected 7"), HasSubstr("got 6"))));
  EXPECT_THAT([] { (void)read_asl(asl_with_imu("1000,0,0,0,0,0,9.8\n2000,0,abc,0,0,0,9.8\n")); },
              ::testing::ThrowsMessage<ParseError>(
                  ::testing::AllOf(HasSubstr(":3"), HasSubstr("w_RS_S_y"), HasSubstr("'abc'"))));
  EXPECT_THAT([] { (void)read_asl(asl_with_imu("1000,0,0,0,0,0,9.8\n2000,0,nan,0,0,0,9.8\n")); },
              ::testing::ThrowsMessage<ParseError>(HasSubstr("not a finite number")));
  EXPECT_THAT(
      [] { (void)read_asl(asl_with_imu("1000,0,0,0,0,0,9.8\n900,0,0,0,0,0,9.8\n")); },
      ::testing::ThrowsMessage<ParseError>(::testing::AllOf(HasSubstr(":3"), HasSubstr("not after the previous"))));
  EXPECT_THAT([] { (void)read_asl(asl_with_imu("1000,0,0,0,0,0,9.8\n1000,0,0,0,0,0,9.7\n")); },
              ::testing::ThrowsMessage<ParseError>(HasSubstr("must increase strictly")));
  EXPECT_THAT([] { (void)read_asl(asl_with_imu("")); },
              ::testing::ThrowsMessage<ParseError>(HasSubstr("at least 2 IMU samples")));
  EXPECT_THAT([] { (void)read_asl(fresh_dir()); },
              ::testing::ThrowsMessage<IoError>(HasSubstr("not an ASL/EuRoC recording")));
}

TEST(AslReader, ExactDuplicateRowsAreDroppedAndCounted) {
  const auto rec =
      read_asl(asl_with_imu("1000,0,0,0,0,0,9.8\n1000,0,0,0,0,0,9.8\n2000,0,0,0,0,0,9.8\n3000,0,0,0,0,0,9.8\n"));
  EXPECT_EQ(rec.imu.size(), 3u);
  EXPECT_EQ(rec.repairs.exact_duplicates_dropped, 1u);
  ReadOptions strict;
  strict.drop_exact_duplicates = false;
  EXPECT_THROW((void)read_asl(asl_with_imu("1000,0,0,0,0,0,9.8\n1000,0,0,0,0,0,9.8\n"), strict), ParseError);
}

TEST(AslReader, GapsAreCounted) {
  const auto rec =
      read_asl(asl_with_imu("1000,0,0,0,0,0,9.8\n2000,0,0,0,0,0,9.8\n3000,0,0,0,0,0,9.8\n4000,0,0,0,0,0,9.8\n"
                            "20000,0,0,0,0,0,9.8\n21000,0,0,0,0,0,9.8\n"));
  EXPECT_EQ(rec.repairs.gaps, 1u);
  EXPECT_NEAR(rec.repairs.longest_gap_s, 16e-6, 1e-12);
}

TEST(AslReader, MagnetometerStreamHasItsOwnStamps) {
  const auto d = asl_with_imu("1000,0,0,0,0,0,9.8\n2000,0,0,0,0,0,9.8\n3000,0,0,0,0,0,9.8\n");
  write_text(d / "mav0/mag0/data.csv",
             "#timestamp [ns],m_x [uT],m_y [uT],m_z [uT]\n1500,1,2,3\n2500,1,2,4\n9000,1,1,1\n");
  const auto rec = read_asl(d);
  EXPECT_EQ(rec.mag.size(), 2u);
  EXPECT_EQ(rec.repairs.mag_samples_dropped, 1u);  // after the last IMU sample
  write_text(d / "mav0/mag0/data.csv", "#timestamp [ns],m_x [uT],m_y [uT],m_z [uT]\n1500,1,2\n");
  EXPECT_THAT([&] { (void)read_asl(d); }, ::testing::ThrowsMessage<ParseError>(HasSubstr("mag0/data.csv:2")));
}

TEST(CsvLogReader, UnitsFromHeader) {
  const auto d = fresh_dir();
  write_text(d / "log.csv",
             "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),"
             "Accelerometer Y (g),Accelerometer Z (g),Magnetometer X (uT),Magnetometer Y (uT),Magnetometer Z (uT)\n"
             "0,180,0,0,0,0,1,10,20,30\n0.01,0,0,0,0,0,1,10,20,30\n0.02,0,0,0,0,0,1,11,20,30\n");
  const auto rec = read_csv_log(d / "log.csv");
  ASSERT_EQ(rec.imu.size(), 3u);
  EXPECT_NEAR(rec.imu[0].gyro_radps.x(), M_PI, 1e-12);
  EXPECT_NEAR(rec.imu[0].accel_mps2.z(), 9.80665, 1e-12);
  EXPECT_EQ(rec.imu[1].t_ns, 10'000'000);
  EXPECT_EQ(rec.mag.size(), 2u);  // the held (repeated) value is not a new measurement
}

TEST(CsvLogReader, GaussAndRateForLogsWithoutTime) {
  const auto d = fresh_dir();
  write_text(d / "g.csv",
             "Packet number,Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),"
             "Accelerometer Y (g),Accelerometer Z (g),Magnetometer X (G),Magnetometer Y (G),Magnetometer Z (G)\n"
             "3,0,0,0,0,0,1,0.1,0.2,0.3\n5,0,0,0,0,0,1,0.1,0.2,0.4\n");
  EXPECT_THAT([&] { (void)read_csv_log(d / "g.csv"); }, ::testing::ThrowsMessage<ParseError>(HasSubstr("--rate")));
  ReadOptions o;
  o.rate_hz = 256.0;
  const auto rec = read_csv_log(d / "g.csv", o);
  EXPECT_EQ(rec.imu[1].t_ns, 3'906'250);
  EXPECT_NEAR(rec.mag[0].field_ut.y(), 20.0, 1e-12);
}

/// A CSV log of n samples at 100 Hz at rest (z up), with the given accelerometer unit, gyro x
/// value per sample and a magnetometer.
std::string rest_log(std::size_t n, const char* accel_unit, double g_value,
                     const std::function<double(std::size_t)>& gyro_x, bool constant_mag) {
  std::string t = "Time (s),Gyroscope X (rad/s),Gyroscope Y (rad/s),Gyroscope Z (rad/s),Accelerometer X (" +
                  std::string(accel_unit) + "),Accelerometer Y (" + accel_unit + "),Accelerometer Z (" + accel_unit +
                  "),Magnetometer X (uT),Magnetometer Y (uT),Magnetometer Z (uT)\n";
  for (std::size_t i = 0; i < n; ++i) {
    const double mx = constant_mag ? 20.0 : 20.0 + 0.01 * static_cast<double>(i % 7);
    t += fmt_num(0.01 * static_cast<double>(i)) + "," + fmt_num(gyro_x(i)) + ",0,0,0," +
         fmt_num(1e-3 * static_cast<double>(i % 3)) + "," + fmt_num(g_value) + "," + fmt_num(mx) + ",0,-40\n";
  }
  return t;
}

TEST(SensorChecks, AnAccelerometerInGDeclaredAsMetresPerSecondSquaredIsAnError) {
  const auto d = fresh_dir();
  write_text(d / "g.csv", rest_log(
                              300, "m/s^2", 1.0, [](std::size_t) { return 0.0; }, false));
  try {
    (void)read_csv_log(d / "g.csv");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr("g.csv"));
    EXPECT_THAT(e.what(), HasSubstr("accelerometer"));
    EXPECT_THAT(e.what(), HasSubstr("look like g"));
  }
  // The same values declared in g are read as 9.81 m/s^2, without a warning.
  write_text(d / "ok.csv", rest_log(
                               300, "g", 1.0, [](std::size_t) { return 0.0; }, false));
  EXPECT_TRUE(read_csv_log(d / "ok.csv").warnings.empty());
}

TEST(SensorChecks, AConstantMagnetometerIsDroppedWithAWarning) {
  const auto d = fresh_dir();
  write_text(d / "m.csv", rest_log(
                              300, "g", 1.0, [](std::size_t) { return 0.0; }, true));
  const auto rec = read_csv_log(d / "m.csv");
  EXPECT_TRUE(rec.mag.empty());
  ASSERT_EQ(rec.warnings.size(), 1u);
  EXPECT_THAT(rec.warnings[0], HasSubstr("magnetometer"));
  EXPECT_THAT(rec.warnings[0], HasSubstr("not used"));
}

TEST(SensorChecks, AClippedGyroAxisIsAWarning) {
  const auto d = fresh_dir();
  // A fast turn about x whose peak the 250 deg/s range clipped (4.363 rad/s flat top).
  write_text(d / "c.csv", rest_log(
                              300, "g", 1.0,
                              [](std::size_t i) {
                                const double w = 8.0 * std::sin(static_cast<double>(i) * 0.02);
                                return std::clamp(w, -4.363, 4.363);
                              },
                              false));
  const auto rec = read_csv_log(d / "c.csv");
  ASSERT_FALSE(rec.warnings.empty());
  EXPECT_THAT(rec.warnings[0], HasSubstr("gyroscope axis x"));
  EXPECT_THAT(rec.warnings[0], HasSubstr("4.363"));
  // The same turn within range: no warning.
  write_text(d / "u.csv",
             rest_log(
                 300, "g", 1.0, [](std::size_t i) { return 3.0 * std::sin(static_cast<double>(i) * 0.02); }, false));
  EXPECT_TRUE(read_csv_log(d / "u.csv").warnings.empty());
}

TEST(CsvLogReader, BadHeadersAndRows) {
  const auto d = fresh_dir();
  write_text(d / "u.csv", "Time (s),Gyroscope X (rpm),Gyroscope Y (deg/s)\n");
  EXPECT_THAT([&] { (void)read_csv_log(d / "u.csv"); }, ::testing::ThrowsMessage<ParseError>(::testing::AllOf(
                                                            HasSubstr("u.csv:1"), HasSubstr("unknown unit 'rpm'"))));
  write_text(d / "m.csv", "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s)\n");
  EXPECT_THAT([&] { (void)read_csv_log(d / "m.csv"); },
              ::testing::ThrowsMessage<ParseError>(HasSubstr("missing column 'Accelerometer X")));
  write_text(d / "e.csv", "");
  EXPECT_THAT([&] { (void)read_csv_log(d / "e.csv"); }, ::testing::ThrowsMessage<ParseError>(HasSubstr("empty")));
  write_text(d / "s.csv",
             "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),"
             "Accelerometer Y (g),Accelerometer Z (g)\n0,0,0,0,0,0,1\n0.01,0,0,0,0\n");
  EXPECT_THAT([&] { (void)read_csv_log(d / "s.csv"); }, ::testing::ThrowsMessage<ParseError>(HasSubstr("s.csv:3")));
  EXPECT_THROW((void)read_recording(d / "missing.csv"), IoError);
}

TEST(RealData, XioFusionLogReads) {
  const auto p = test::dataset("xio-fusion-sensor-data/Examples/Python/sensor_data.csv");
  NAV4D_REQUIRE_DATASET(p);
  const auto rec = read_recording(p);
  EXPECT_EQ(rec.imu.size(), 13514u);
  EXPECT_NEAR(rec.imu_rate_hz(), 100.0, 2.0);
  EXPECT_GT(rec.mag.size(), 2000u);  // held values removed: about 20 Hz
  EXPECT_LT(rec.mag.size(), 3500u);
  EXPECT_NEAR(rec.imu[0].accel_mps2.norm(), 9.78, 0.1);
}

TEST(RealData, BroadTrialReadsWithMaskAndNanRows) {
  const auto p = test::dataset("broad/data_hdf5/30_disturbed_stationary_magnet_C.hdf5");
  NAV4D_REQUIRE_DATASET(p);
  const auto rec = read_recording(p);
  EXPECT_EQ(rec.imu.size(), 50059u);
  EXPECT_EQ(rec.truth.size(), 50059u);
  std::size_t invalid = 0;
  std::size_t scored = 0;
  for (const auto& g : rec.truth) {
    invalid += !g.orientation_valid;
    scored += g.scored;
  }
  EXPECT_EQ(invalid, 1347u);
  EXPECT_NEAR(static_cast<double>(scored) / 50059.0, 0.55, 0.02);
  EXPECT_NEAR(rec.imu_rate_hz(), 285.714, 0.01);
}

TEST(RealData, EurocWindowWithGroundTruthState) {
  const auto p = test::dataset("euroc-v1-02-imu-window/real_data");
  NAV4D_REQUIRE_DATASET(p);
  const auto rec = read_recording(p);
  EXPECT_EQ(rec.imu.size(), 7999u);
  EXPECT_EQ(rec.truth.size(), 3340u);
  EXPECT_TRUE(rec.truth[0].v_world.has_value());
}

TEST(CameraYaml, ATransformThatIsNotRigidIsRefusedNamingTheField) {
  const auto d = fresh_dir();
  const std::string head =
      "%YAML:1.0\nsensor_type: camera\ncamera_model: pinhole\nintrinsics: [458.6, 457.3, 367.2, 248.4]\n"
      "resolution: [752, 480]\ndistortion_model: radial-tangential\ndistortion_coefficients: [-0.28, 0.07, 0.0, "
      "0.0]\nT_BS:\n  cols: 4\n  rows: 4\n  data: [";
  write_text(d / "ok.yaml", head + "0, -1, 0, 0.1, 1, 0, 0, 0.0, 0, 0, 1, 0.0, 0, 0, 0, 1]\n");
  EXPECT_NEAR(read_camera_yaml(d / "ok.yaml").t_body_sensor.translation().x(), 0.1, 1e-12);
  for (const char* data : {"1.1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]",   // scaled
                           "-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]",    // a reflection
                           "1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1]"}) {  // projective row
    write_text(d / "bad.yaml", head + data + "\n");
    try {
      (void)read_camera_yaml(d / "bad.yaml");
      ADD_FAILURE() << data;
    } catch (const ParseError& e) {
      EXPECT_THAT(e.what(), HasSubstr("T_BS.data"));
      EXPECT_THAT(e.what(), HasSubstr("not a rigid transform"));
    }
  }
}

TEST(AslReader, HeaderUnitsAreReadConvertedOrRefused) {
  const auto d = fresh_dir();
  const std::string rows = "1000,0,0,90,0,0,1\n2000,0,0,90,0,0,1\n3000,0,0,90,0,0,1\n";
  write_text(d / "mav0/imu0/data.csv",
             "#timestamp [ns],w_x [deg s^-1],w_y [deg s^-1],w_z [deg s^-1],a_x [g],a_y [g],a_z [g]\n" + rows);
  const auto rec = read_asl(d);
  EXPECT_NEAR(rec.imu[0].gyro_radps.z(), M_PI / 2, 1e-12);
  EXPECT_NEAR(rec.imu[0].accel_mps2.z(), 9.80665, 1e-12);
  write_text(
      d / "mav0/imu0/data.csv",
      "#timestamp [ns],w_x [rad s^-1],w_y [rad s^-1],w_z [rad s^-1],a_x [furlong fortnight^-2],a_y,a_z\n" + rows);
  EXPECT_THAT([&] { (void)read_asl(d); },
              ::testing::ThrowsMessage<ParseError>(::testing::AllOf(
                  HasSubstr("data.csv:1"), HasSubstr("a_x [furlong fortnight^-2]"), HasSubstr("[m s^-2] or [g]"))));
}

TEST(CsvLogReader, ASemicolonOrTabHeaderSaysSo) {
  const auto d = fresh_dir();
  write_text(d / "semi.csv", "Time (s);Gyroscope X (rad/s);Gyroscope Y (rad/s)\n0;0;0\n");
  EXPECT_THAT([&] { (void)read_recording(d / "semi.csv"); },
              ::testing::ThrowsMessage<ParseError>(HasSubstr("separated by semicolons")));
  write_text(d / "tab.csv", "Time (s)\tGyroscope X (rad/s)\n0\t0\n");
  EXPECT_THAT([&] { (void)read_recording(d / "tab.csv"); },
              ::testing::ThrowsMessage<ParseError>(HasSubstr("separated by tabs")));
  // A UTF-8 byte-order mark before the header is ignored.
  write_text(d / "bom.csv",
             "\xEF\xBB\xBFTime (s),Gyroscope X (rad/s),Gyroscope Y (rad/s),Gyroscope Z (rad/s),Accelerometer X "
             "(m/s^2),Accelerometer Y (m/s^2),Accelerometer Z (m/s^2)\n0,0,0,0,0,0,9.8\n0.01,0,0,0,0,0,9.8\n");
  EXPECT_EQ(read_recording(d / "bom.csv").imu.size(), 2U);
}

TEST(CameraYaml, LineNumbersAreTheFilesAfterTheYamlDirective) {
  const auto d = fresh_dir();
  write_text(d / "s.yaml", "%YAML:1.0\nsensor_type: camera\nresolution: [752, 480]\nintrinsics: [1, 2]\n");
  try {
    (void)read_camera_yaml(d / "s.yaml");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 4U);  // intrinsics is on line 4 of the file
  }
}

// The BROAD reader from a file and from the file's bytes in memory (the fuzz harness's way in):
// one recording, only the name it goes by differs.
TEST(BroadIo, ReadsTheSameFromTheFileAndFromItsBytes) {
  const auto d = fresh_dir();
  const auto path = d / "trial.hdf5";
  test::write_broad(path, 16);
  const imu::Recording a = read_recording(path);
  const std::vector<std::byte> bytes = test::file_bytes(path);
  const imu::Recording b = read_broad(std::span(bytes), "memory:trial.hdf5");
  EXPECT_EQ(a.source, path.string());
  EXPECT_EQ(b.source, "memory:trial.hdf5");
  for (const auto* r : {&a, &b}) {
    EXPECT_EQ(r->format, imu::RecordingFormat::kBroad);
    EXPECT_EQ(r->truth_frame, WorldFrame::kEnu);
  }
  ASSERT_EQ(a.imu.size(), 16U);
  ASSERT_EQ(b.imu.size(), a.imu.size());
  ASSERT_EQ(b.mag.size(), a.mag.size());
  ASSERT_EQ(b.truth.size(), a.truth.size());
  for (std::size_t i = 0; i < a.imu.size(); ++i) {
    EXPECT_EQ(b.imu[i].t_ns, a.imu[i].t_ns);
    EXPECT_EQ(b.imu[i].gyro_radps, a.imu[i].gyro_radps);
    EXPECT_EQ(b.imu[i].accel_mps2, a.imu[i].accel_mps2);
    EXPECT_EQ(b.mag[i].field_ut, a.mag[i].field_ut);
    EXPECT_EQ(b.truth[i].t_ns, a.truth[i].t_ns);
    EXPECT_EQ(b.truth[i].orientation_valid, a.truth[i].orientation_valid);
    EXPECT_EQ(b.truth[i].q_world_body.coeffs(), a.truth[i].q_world_body.coeffs());
    EXPECT_EQ(b.truth[i].position_valid, a.truth[i].position_valid);
    EXPECT_EQ(b.truth[i].p_world, a.truth[i].p_world);
    EXPECT_EQ(b.truth[i].scored, a.truth[i].scored);
  }
  // What the file holds: t = i / 285.714 Hz, the NaN reference rows invalid, the mask 4..11.
  EXPECT_EQ(a.imu[1].t_ns, 3500004);
  EXPECT_FALSE(a.truth[5].orientation_valid);
  EXPECT_FALSE(a.truth[6].position_valid);
  EXPECT_TRUE(a.truth[6].orientation_valid);
  EXPECT_EQ(std::count_if(a.truth.begin(), a.truth.end(), [](const auto& g) { return g.scored; }), 8);
  // Again from the same bytes (libhdf5 sees a file of another name each time).
  EXPECT_EQ(read_broad(std::span(bytes), "again").imu.size(), 16U);
}

// BroadSource: chunks of every size give the trial's samples, truth and mask, from the file and
// from its bytes alike.
TEST(BroadSource, ChunksAreTheTrial) {
  const auto d = fresh_dir();
  const auto path = d / "trial.hdf5";
  test::write_broad(path, 40);
  const imu::Recording whole = read_broad(path);
  ASSERT_EQ(whole.imu.size(), 40U);
  const std::vector<std::byte> bytes = test::file_bytes(path);
  for (const std::size_t chunk : {std::size_t{2}, std::size_t{3}, std::size_t{16}, std::size_t{1000}}) {
    for (const bool from_bytes : {false, true}) {
      std::unique_ptr<BroadSource> source =
          from_bytes ? std::make_unique<BroadSource>(std::span(bytes), "m", ReadOptions{}, chunk)
                     : std::make_unique<BroadSource>(path, ReadOptions{}, chunk);
      imu::Recording c;
      std::size_t i = 0, chunks = 0;
      while (source->next(c)) {
        ++chunks;
        ASSERT_LE(c.imu.size(), chunk);
        ASSERT_EQ(c.truth.size(), c.imu.size());
        // The fixture's magnetometer is constant: the head drops it, and with it every later chunk's.
        ASSERT_EQ(c.mag.size(), whole.mag.size()) << "chunk " << chunk;
        for (std::size_t k = 0; k < c.imu.size(); ++k, ++i) {
          ASSERT_EQ(c.imu[k].t_ns, whole.imu[i].t_ns) << "chunk " << chunk << ", sample " << i;
          ASSERT_EQ(c.imu[k].gyro_radps, whole.imu[i].gyro_radps);
          ASSERT_EQ(c.truth[k].orientation_valid, whole.truth[i].orientation_valid);
          ASSERT_EQ(c.truth[k].p_world, whole.truth[i].p_world);
          ASSERT_EQ(c.truth[k].scored, whole.truth[i].scored);
        }
      }
      EXPECT_EQ(i, whole.imu.size()) << chunk;
      EXPECT_EQ(chunks, (whole.imu.size() + chunk - 1) / chunk);
      EXPECT_DOUBLE_EQ(source->progress(), 1.0);
      EXPECT_EQ(source->info().format, imu::RecordingFormat::kBroad);
      EXPECT_EQ(source->info().repairs.mag_samples_dropped, whole.repairs.mag_samples_dropped) << chunk;
    }
  }
}

TEST(BroadIo, BytesThatAreNoHdf5FileAreAnIoErrorNamingThem) {
  EXPECT_THAT([] { (void)read_broad(std::span<const std::byte>(), "empty.hdf5"); },
              ::testing::ThrowsMessage<IoError>(HasSubstr("'empty.hdf5'")));
  const std::string text = "not an HDF5 file";
  EXPECT_THAT([&] { (void)read_broad(std::as_bytes(std::span(text)), "text.hdf5"); },
              ::testing::ThrowsMessage<IoError>(HasSubstr("cannot open 'text.hdf5' as HDF5")));
  const auto d = fresh_dir();
  test::write_broad(d / "trial.hdf5", 16);
  std::vector<std::byte> bytes = test::file_bytes(d / "trial.hdf5");
  bytes.resize(bytes.size() / 2);
  EXPECT_THAT([&] { (void)read_broad(std::span(bytes), "half.hdf5"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("half.hdf5")));
}

// Found reading the reader for its fuzz harness: a dataset of rank 3 had its three extents written
// into an array of two (before the rank was checked).
TEST(BroadIo, ADatasetOfRankThreeIsRefusedNamingIt) {
  const auto d = fresh_dir();
  {
    const test::H5Out f(d / "rank3.hdf5");
    test::write_broad_datasets(f.id(), 16, {"imu_gyr"});
    const std::vector<double> v(16 * 3 * 2, 0.0);
    test::h5_dataset(f.id(), "imu_gyr", H5T_IEEE_F64LE, {16, 3, 2}, v.data(), H5T_NATIVE_DOUBLE);
  }
  try {
    (void)read_recording(d / "rank3.hdf5");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.field(), "imu_gyr");
    EXPECT_THAT(e.what(), HasSubstr("got rank 3"));
  }
}

// Likewise: libhdf5 writes every value of the attribute, four doubles into one.
TEST(BroadIo, ASamplingRateOfSeveralValuesIsRefused) {
  const auto d = fresh_dir();
  {
    const test::H5Out f(d / "rates.hdf5");
    test::write_broad_datasets(f.id(), 16, {"sampling_rate"});
    test::h5_attribute(f.id(), "sampling_rate", {285.714, 100.0, 200.0, 300.0});
  }
  try {
    (void)read_recording(d / "rates.hdf5");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.field(), "sampling_rate");
    EXPECT_THAT(e.what(), HasSubstr("expected one number"));
  }
}

// Likewise: a mask of variable-length strings was read as raw bytes (pointers), and the strings
// libhdf5 allocated for it were never freed.
TEST(BroadIo, AMovementMaskOfStringsIsRefused) {
  const auto d = fresh_dir();
  {
    const test::H5Out f(d / "strings.hdf5");
    test::write_broad_datasets(f.id(), 16, {"movement"});
    const hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, H5T_VARIABLE);
    const std::vector<const char*> v(16, "TRUE");
    test::h5_dataset(f.id(), "movement", str, {16}, v.data(), str);
    H5Tclose(str);
  }
  try {
    (void)read_recording(d / "strings.hdf5");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.field(), "movement");
    EXPECT_THAT(e.what(), HasSubstr("expected an integer or enum dataset"));
  }
}

}  // namespace
}  // namespace nav4d::io
