/// @file
/// @brief The indoor trace reader, PDR, the magnetic map and the particle filter, on synthetic
/// walks with a known field (tests/support/indoor_fixture.hpp) and on the shared mall floors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "nav4d/core/error.hpp"
#include "nav4d/indoor/evaluation.hpp"
#include "nav4d/indoor/localiser.hpp"
#include "nav4d/indoor/magnetic_map.hpp"
#include "nav4d/io/indoor_io.hpp"
#include "nav4d/io/recording_io.hpp"
#include "support/data_dir.hpp"
#include "support/indoor_fixture.hpp"
#include "support/temp_dir.hpp"

namespace nav4d {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;

/// A loop around a block and back: corners in floor metres.
std::vector<Vector2d> loop(double x0, double y0, double w, double h) {
  return {{x0, y0}, {x0 + w, y0}, {x0 + w, y0 + h}, {x0, y0 + h}, {x0, y0}};
}

TEST(IndoorTrace, ReadsTheRecordsItUsesAndCountsTheOthers) {
  const fs::path dir = test::fresh_dir();
  test::write_synthetic_walk(dir / "walk.txt", loop(5, 5, 10, 6));
  ASSERT_TRUE(io::is_indoor_trace(dir / "walk.txt"));
  const io::IndoorTrace t = io::read_indoor_trace(dir / "walk.txt");
  EXPECT_EQ(t.floor_id, "synthetic-floor");
  EXPECT_EQ(t.rec.format, imu::RecordingFormat::kIndoor);
  const std::size_t n = t.rec.imu.size();
  EXPECT_NEAR(static_cast<double>(n), 32.0 / 1.2 / 0.02, 3.0);
  EXPECT_EQ(t.rec.mag.size(), n);
  EXPECT_EQ(t.rotation_vector.size(), n);
  EXPECT_EQ(t.gyro_interpolated, 0U);
  EXPECT_EQ(t.rec.imu[1].t_ns - t.rec.imu[0].t_ns, 20'000'000);  // ms stamps in ns
  ASSERT_EQ(t.waypoints.size(), 5U);
  EXPECT_NEAR(t.waypoints.front().p.x(), 5.0, 1e-6);
  EXPECT_EQ(t.skipped.at("TYPE_WIFI"), t.skipped.at("TYPE_BLUE"));
  EXPECT_GT(t.skipped.at("TYPE_WIFI"), 0U);
  // The same file through the reader every subcommand uses.
  EXPECT_EQ(io::read_recording(dir / "walk.txt").imu.size(), n);
}

TEST(IndoorTrace, BadInputNamesFileLineAndField) {
  const fs::path dir = test::fresh_dir();
  test::write_text(dir / "bad.txt", "#\tstartTime:1\n1000\tTYPE_ACCELEROMETER\t0.1\tnan\t9.8\t3\n");
  try {
    (void)io::read_indoor_trace(dir / "bad.txt");
    FAIL() << "a NaN was accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2U);
    EXPECT_NE(std::string(e.what()).find("TYPE_ACCELEROMETER value 2"), std::string::npos) << e.what();
  }
  test::write_text(dir / "short.txt", "#\tstartTime:1\n1000\tTYPE_WAYPOINT\t1.0\n");
  EXPECT_THROW((void)io::read_indoor_trace(dir / "short.txt"), ParseError);
  test::write_text(dir / "nomag.txt",
                   "#\tstartTime:1\n1000\tTYPE_ACCELEROMETER\t0\t0\t9.8\t3\n1000\tTYPE_GYROSCOPE\t0\t0\t0\t3\n");
  try {
    (void)io::read_indoor_trace(dir / "nomag.txt");
    FAIL() << "a trace without magnetometer was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("TYPE_MAGNETIC_FIELD"), std::string::npos) << e.what();
  }
  test::write_text(dir / "floor" / "floor_info.json", "{\"map_info\": {\"height\": 10}}");
  try {
    (void)io::read_floor_info(dir / "floor");
    FAIL() << "a floor without width was accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.field(), "map_info.width");
  }
}

TEST(Pdr, StepLengthIsWeinbergsModel) {
  EXPECT_DOUBLE_EQ(indoor::step_length(16.0, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(indoor::step_length(0.0, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(indoor::step_length(-1.0, 0.5), 0.0);  // no negative swing
}

TEST(Pdr, CountsTheStepsAndFollowsTheWalk) {
  const fs::path dir = test::fresh_dir();
  test::SyntheticWalkOptions o;
  o.disturbance = 0.0;  // an undisturbed field: the magnetometer heading is right
  const double duration = test::write_synthetic_walk(dir / "walk.txt", loop(5, 5, 20, 10), o);
  const indoor::PreparedWalk w = indoor::prepare_walk(io::read_indoor_trace(dir / "walk.txt"), {});
  EXPECT_NEAR(static_cast<double>(w.steps.size()), duration * o.step_hz, 0.05 * duration * o.step_hz);
  // Gravity-aligned components of the known field at the start.
  const Eigen::Vector3d b = test::synthetic_field({5, 5}, 0.0);
  EXPECT_NEAR(w.field_ut.front().x(), b.norm(), 1.0);
  EXPECT_NEAR(w.field_ut.front().z(), b.z(), 1.5);
  // Calibrated on its own waypoints, PDR closes the loop within a few percent of its length.
  const indoor::PdrCalibration c = indoor::calibrate_pdr({&w});
  EXPECT_NEAR(c.path_m, 60.0, 1.0);
  EXPECT_NEAR(c.heading_offset_rad, 0.0, 3.0 * M_PI / 180);
  const auto track = indoor::dead_reckon(w, {5, 5}, c.heading_offset_rad, c.weinberg_k);
  EXPECT_LT((track.back() - Vector2d(5, 5)).norm(), 0.05 * 60.0);
  const indoor::IndoorStart start{{5, 5}, w.trace.waypoints.front().t_ns, "first waypoint"};
  EXPECT_LT(indoor::waypoint_errors(w, track, start).mean_m, 1.5);
}

/// Mapping walks: a lawn-mower pattern over the floor's left part, both directions.
std::vector<indoor::PreparedWalk> mapping_walks(const fs::path& dir, double disturbance) {
  std::vector<indoor::PreparedWalk> walks;
  for (int k = 0; k < 6; ++k) {
    test::SyntheticWalkOptions o;
    o.seed = 10 + static_cast<std::uint64_t>(k);
    o.disturbance = disturbance;
    const double y = 4.0 + 6.0 * k;
    std::vector<Vector2d> c = {{4, y}, {16, y}, {28, y}, {40, y}};
    if (k % 2 == 1) std::reverse(c.begin(), c.end());
    const fs::path f = dir / ("map" + std::to_string(k) + ".txt");
    test::write_synthetic_walk(f, c, o);
    walks.push_back(indoor::prepare_walk(io::read_indoor_trace(f), {}));
  }
  for (int k = 0; k < 4; ++k) {
    test::SyntheticWalkOptions o;
    o.seed = 30 + static_cast<std::uint64_t>(k);
    o.disturbance = disturbance;
    const double x = 4.0 + 12.0 * k;
    const fs::path f = dir / ("cross" + std::to_string(k) + ".txt");
    test::write_synthetic_walk(f, {{x, 4}, {x, 19}, {x, 34}}, o);
    walks.push_back(indoor::prepare_walk(io::read_indoor_trace(f), {}));
  }
  return walks;
}

TEST(MagneticMap, HoldsTheFieldWhereTheWalksWentAndRoundTrips) {
  const fs::path dir = test::fresh_dir();
  test::write_synthetic_floor(dir / "floor");
  const auto walks = mapping_walks(dir, 0.0);
  std::vector<const indoor::PreparedWalk*> ptrs;
  for (const auto& w : walks) ptrs.push_back(&w);
  const indoor::MagneticMap map = indoor::build_magnetic_map(ptrs, io::read_floor_info(dir / "floor"));
  EXPECT_EQ(map.floor_id, "synthetic-floor");
  EXPECT_EQ(map.walks, walks.size());
  for (const Vector2d& p : {Vector2d(10, 4), Vector2d(22, 16), Vector2d(16, 25), Vector2d(34, 34)}) {
    const auto q = map.at(p);
    ASSERT_TRUE(q.has_data) << p.transpose();
    const Eigen::Vector3d b = test::synthetic_field(p, 0.0);
    EXPECT_NEAR(q.mean.x(), b.norm(), 2.0) << p.transpose();
    EXPECT_NEAR(q.mean.z(), b.z(), 2.5) << p.transpose();
  }
  EXPECT_FALSE(map.at({55, 38}).has_data);  // nobody walked there
  EXPECT_FALSE(map.at({-5, 3}).has_data);

  const fs::path file = dir / "map.json";
  map.save(file);
  const indoor::MagneticMap back = indoor::MagneticMap::load(file);
  EXPECT_EQ(back.nx, map.nx);
  EXPECT_EQ(back.floor_id, map.floor_id);
  EXPECT_NEAR(back.weinberg_k, map.weinberg_k, 1e-12);
  EXPECT_NEAR(back.at({22, 16}).mean.x(), map.at({22, 16}).mean.x(), 2e-3);

  // A damaged or foreign file is refused with the field named.
  test::write_text(dir / "other.json", "{\"format\": \"something else\"}");
  try {
    (void)indoor::MagneticMap::load(dir / "other.json");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.field(), "format");
  }
  std::string text;
  {
    std::ifstream in(file);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto pos = text.find("\"cells\":[[");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 10, "\"cells\":[[100000,");
  test::write_text(dir / "bad_cell.json", text);
  EXPECT_THROW((void)indoor::MagneticMap::load(dir / "bad_cell.json"), ParseError);
}

TEST(Localise, TheMapCorrectsADisturbedHeadingThatPdrFollows) {
  const fs::path dir = test::fresh_dir();
  test::write_synthetic_floor(dir / "floor");
  const double disturbance = 12.0;  // the horizontal field turns by up to ~30 deg from place to place
  const auto walks = mapping_walks(dir, disturbance);
  std::vector<const indoor::PreparedWalk*> ptrs;
  for (const auto& w : walks) ptrs.push_back(&w);
  const indoor::MagneticMap map = indoor::build_magnetic_map(ptrs, io::read_floor_info(dir / "floor"));
  test::SyntheticWalkOptions o;
  o.seed = 99;
  o.disturbance = disturbance;
  test::write_synthetic_walk(dir / "test.txt", {{4, 10}, {28, 10}, {28, 28}, {10, 28}, {10, 16}}, o);
  const indoor::PreparedWalk w = indoor::prepare_walk(io::read_indoor_trace(dir / "test.txt"), {});
  const indoor::IndoorStart start{w.trace.waypoints.front().p, w.trace.waypoints.front().t_ns, "first waypoint"};
  const auto pdr = indoor::dead_reckon(w, start.p, map.heading_offset_rad, map.weinberg_k);
  const indoor::IndoorTrack t = indoor::localise(w, map, nullptr, start);
  const double e_pdr = indoor::waypoint_errors(w, pdr, start).mean_m;
  const double e_map = indoor::waypoint_errors(w, t.at_steps, start).mean_m;
  EXPECT_GT(e_pdr, 1.0) << "the fixture should disturb the magnetometer heading";
  EXPECT_LT(e_map, e_pdr);
  EXPECT_EQ(t.at_steps.size(), w.steps.size());
  EXPECT_GT(t.steps_with_data, w.steps.size() / 2);
  // Deterministic per seed.
  const indoor::IndoorTrack again = indoor::localise(w, map, nullptr, start);
  EXPECT_EQ(again.at_steps.back(), t.at_steps.back());
}

TEST(IndoorRun, ChecksTheMapIsOfTheWalksFloor) {
  const fs::path dir = test::fresh_dir();
  test::write_synthetic_floor(dir / "floor");
  const auto walks = mapping_walks(dir, 0.0);
  std::vector<const indoor::PreparedWalk*> ptrs;
  for (const auto& w : walks) ptrs.push_back(&w);
  indoor::build_magnetic_map(ptrs, io::read_floor_info(dir / "floor")).save(dir / "map.json");
  test::SyntheticWalkOptions o;
  o.floor_id = "another-floor";
  o.disturbance = 0.0;
  test::write_synthetic_walk(dir / "other.txt", {{4, 10}, {28, 10}}, o);
  imu::PositionerSettings ps;
  ps.c = 299792458.0;
  indoor::IndoorRunOptions ro;
  ro.floor_dir = dir / "floor";
  ro.magmap = dir / "map.json";
  try {
    (void)indoor::run_indoor(io::read_indoor_trace(dir / "other.txt"), ps, ro);
    FAIL() << "a map of another floor was used";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("another-floor"), std::string::npos) << e.what();
  }
  // Without a map: PDR alone, from the first waypoint, at every IMU sample.
  ro.magmap.reset();
  const indoor::IndoorRun r = indoor::run_indoor(io::read_indoor_trace(dir / "other.txt"), ps, ro);
  EXPECT_EQ(r.method, "pdr");
  EXPECT_EQ(r.start.source, "first waypoint");
  EXPECT_EQ(r.poses.size(), io::read_indoor_trace(dir / "other.txt").rec.imu.size());
  ASSERT_TRUE(r.errors);
  EXPECT_LT(r.errors->mean_m, 1.5);
}

// The shared mall floors (docs/benchmarks.md has the whole table): leave one out over the walks.
TEST(RealIndoor, MallFloorLeaveOneOut) {
  const fs::path site1 = test::dataset("indoor-magnetic-site1-f2/data/site1/F2");
  NAV4D_REQUIRE_DATASET(site1);
  const indoor::LeaveOneOut r = indoor::leave_one_out(site1);
  ASSERT_GE(r.rows.size(), 10U);
  // Measured 3.63 m against PDR's 5.52 m (34 % lower) on the 12 walks of 50 s or more.
  EXPECT_LT(r.map_mean_m, 4.2);
  EXPECT_GT(r.reduction_percent(), 25.0);
  const fs::path site2 = test::dataset("indoor-magnetic-xyz10-site2-f4/data/site2/F4");
  NAV4D_REQUIRE_DATASET(site2);
  indoor::LeaveOneOutSettings s;
  s.min_duration_s = 0;
  const indoor::LeaveOneOut r2 = indoor::leave_one_out(site2, s);
  // Measured 3.04 m against PDR's 4.17 m on all 22 walks.
  EXPECT_LT(r2.map_mean_m, r2.pdr_mean_m);
}

}  // namespace
}  // namespace nav4d
