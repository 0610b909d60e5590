/// @file
/// @brief Black-box tests of the nav4d command as a user calls it: exit codes, messages, files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_runner.hpp"
#include "support/data_dir.hpp"
#include "support/indoor_fixture.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::test {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

/// Shell-quotes a path.
std::string q(const fs::path& p) {
  std::string out(1, '\'');
  out.append(p.string());
  out.push_back('\'');
  return out;
}

TEST(Cli, HelpAndVersion) {
  const auto help = run_cli("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("run"));
  EXPECT_THAT(help.out, HasSubstr("simulate"));
  EXPECT_THAT(help.out, HasSubstr("eval"));
  const auto version = run_cli("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_THAT(version.out, HasSubstr("nav4d 0."));
  EXPECT_EQ(run_cli("run --help").exit_code, 0);
}

TEST(Cli, UsageErrorsExitWithTwo) {
  const auto r = run_cli("--no-such-flag");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("no-such-flag"));
  EXPECT_EQ(run_cli("run --tau banana").exit_code, 2);
  EXPECT_EQ(run_cli("simulate").exit_code, 2);  // --out is required
  const auto c = run_cli("run --c 0 --quiet --out " + q(fresh_dir()));
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_THAT(c.err, HasSubstr("speed of light c = 0"));
}

// Issue 24, item 8: a value out of range is refused with its name, never replaced by a default.
TEST(Cli, OptionValuesOutOfRangeAreRefusedNotReplaced) {
  const auto d = fresh_dir();
  const std::pair<const char*, const char*> cases[] = {
      {"run --zupt-window nan", "stationary window_s = nan"},
      {"run --zupt-window 0", "stationary window_s = 0"},
      {"run --zupt-threshold -1", "stationary threshold = -1"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = run_cli(std::string(args) + " --quiet --out " + q(d / "out"));
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_THAT(r.err, HasSubstr(message)) << args;
  }
  write_text(d / "log.csv",
             "Time (s),Gyroscope X (rad/s),Gyroscope Y (rad/s),Gyroscope Z (rad/s),Accelerometer X (m/s^2),"
             "Accelerometer Y (m/s^2),Accelerometer Z (m/s^2)\n0,0,0,0,0,0,9.8\n");
  for (const char* rate : {"0", "1e-9"}) {
    const auto r = run_cli("run " + q(d / "log.csv") + " --rate " + rate + " --quiet --out " + q(d / "out"));
    EXPECT_EQ(r.exit_code, 2) << rate;
    EXPECT_THAT(r.err, HasSubstr("must be in [0.001, 1e9]")) << rate;
  }
  write_text(d / "a.tum", "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n3 3 0 0 0 0 0 1\n");
  const auto e = run_cli("eval --delta -1 " + q(d / "a.tum") + " " + q(d / "a.tum"));
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_THAT(e.err, HasSubstr("RPE delta = -1 s must be finite and > 0"));
  const auto m = run_cli("stereo --max-disp 0 --left a.png --right b.png --quiet --out " + q(d / "stereo"));
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_THAT(m.err, HasSubstr("--max-disp = 0 must be > 0"));
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_FALSE(fs::exists(d / "stereo"));
}

// Issue 24, item 7: sizes are checked before allocating (these asked for 40 GB and more).
TEST(Cli, SizesAreCheckedBeforeAllocating) {
  const auto d = fresh_dir();
  const auto w = run_cli("run --duration 1e9 --quiet --out " + q(d / "walk"));
  EXPECT_EQ(w.exit_code, 2);
  EXPECT_THAT(w.err, HasSubstr("the simulator holds at most 5e7"));
  const auto p = run_cli("plan --random 10 --size 100000 --out " + q(d / "plan"));
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_THAT(p.err, HasSubstr("size = 100000 cells per side must be <= 8192"));
  write_text(d / "huge.pfm", std::string("Pf\n100000 100000\n-1\n") + std::string(100, '\0'));
  const auto e = run_cli("stereo-eval " + q(d / "huge.pfm") + " " + q(d / "huge.pfm"));
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_THAT(e.err, HasSubstr("huge.pfm: field 'data': truncated: the header says 100000x100000"));
  EXPECT_FALSE(fs::exists(d / "walk"));
  EXPECT_FALSE(fs::exists(d / "plan"));
}

// Issue 24, item 5: a quantity in two columns is refused, naming both.
TEST(Cli, ACsvLogWithARepeatedColumnIsRefused) {
  const auto d = fresh_dir();
  write_text(d / "log.csv",
             "Time (s),Gyroscope X (rad/s),Gyroscope Y (rad/s),Gyroscope Z (rad/s),Accelerometer X (m/s^2),"
             "Accelerometer Y (m/s^2),Accelerometer Z (m/s^2),Gyroscope Y (deg/s)\n0,0,0,0,0,0,9.8,0\n"
             "0.01,0,0,0,0,0,9.8,0\n");
  const auto r = run_cli("run " + q(d / "log.csv") + " --quiet --out " + q(d / "out"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("log.csv:1: field 'Gyroscope Y (deg/s)': column 8 repeats column 3"));
  EXPECT_FALSE(fs::exists(d / "out" / "trajectory4d.csv"));
}

// Issue 24, items 3 and 9: values no IMU gives and a dead accelerometer are data errors (exit 1)
// naming the file, the sensor and the sample.
TEST(Cli, ImpossibleImuValuesAndADeadAccelerometerAreDataErrors) {
  const auto d = fresh_dir();
  const std::string header =
      "Time (s),Gyroscope X (rad/s),Gyroscope Y (rad/s),Gyroscope Z (rad/s),Accelerometer X (m/s^2),"
      "Accelerometer Y (m/s^2),Accelerometer Z (m/s^2)\n";
  write_text(d / "huge.csv", header + "0,0,0,0,0,0,9.8\n0.01,0,0,0,0,0,1e308\n0.02,0,0,0,0,0,9.8\n");
  const auto r = run_cli("run " + q(d / "huge.csv") + " --quiet --out " + q(d / "out"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("huge.csv: field 'accelerometer': sample 2 (t = 0.01 s after the first)"));
  write_text(d / "dead.csv", header + "0,0,0,0,0,0,0\n0.01,0,0,0,0,0,0\n0.02,0,0,0,0,0,0\n");
  const auto z = run_cli("run " + q(d / "dead.csv") + " --quiet --out " + q(d / "out"));
  EXPECT_EQ(z.exit_code, 1);
  EXPECT_THAT(z.err, HasSubstr("dead.csv: field 'accelerometer': every one of the 3 samples is zero"));
  EXPECT_FALSE(fs::exists(d / "out"));
}

// Issue 24, item 10: a scenario on a Unix clock (start_time 1.7e9 s) keeps every plan.csv time
// distinct (microseconds whatever the origin).
TEST(Cli, PlanOnAUnixClockKeepsItsTimesApart) {
  const auto d = fresh_dir();
  std::string grid = "[";
  for (int r = 0; r < 20; ++r) grid += std::string(r ? "," : "") + "\"" + std::string(40, '.') + "\"";
  write_text(d / "unix.json", R"({"map": {"resolution": 0.5, "grid": )" + grid +
                                  R"(]}, "start": [1, 1], "goal": [18, 8], "start_time": 1.7e9})");
  const auto r = run_cli("plan " + q(d / "unix.json") + " --out " + q(d / "plan"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(read_all(d / "plan/plan.csv"));
  std::string line;
  std::vector<std::string> times;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    times.push_back(line.substr(0, line.find(',')));
  }
  ASSERT_GT(times.size(), 50u);
  EXPECT_EQ(times.front(), "1700000000.000000");
  EXPECT_EQ(std::adjacent_find(times.begin(), times.end()), times.end());
}

// Issue 24: a crowd of obstacles keeps the plan's pictures and report small (the nearest
// viz::kPlanObstaclesDrawn drawn, the rest counted).
TEST(Cli, ACrowdOfObstaclesKeepsThePlanReportSmall) {
  const auto d = fresh_dir();
  std::string grid = "[", obstacles = "[";
  for (int r = 0; r < 20; ++r) grid += std::string(r ? "," : "") + "\"" + std::string(40, '.') + "\"";
  // 5000 small standing obstacles in a row along the top edge, away from the robot's path.
  for (int i = 0; i < 5000; ++i) {
    obstacles += std::string(i ? "," : "") + R"({"radius": 0.01, "waypoints": [[0, )" +
                 std::to_string(0.2 + 0.00096 * i) + R"(, 9.5]]})";
  }
  write_text(d / "crowd.json", R"({"map": {"resolution": 0.5, "grid": )" + grid +
                                   R"(]}, "start": [1, 1], "goal": [18, 8], "obstacles": )" + obstacles + "]}");
  const auto r = run_cli("plan " + q(d / "crowd.json") + " --out " + q(d / "plan"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // All 5000 drawn made a 74 MB report; the nearest kPlanObstaclesDrawn about 2 MB.
  EXPECT_LT(fs::file_size(d / "plan/report.html"), 5'000'000u);
}

// Issue 24, item 9: a scenario's horizon too long for the lattice is a data error (exit 1) naming
// the file and field, with what to change.
TEST(Cli, AHorizonTooLongForTheLatticeNamesTheScenarioField) {
  const auto d = fresh_dir();
  write_text(d / "long.json", R"({"map": {"resolution": 0.5, "grid": ["....", "...."]}, "start": [0.25, 0.25],
                                  "goal": [1.75, 0.75], "horizon_s": 1e12})");
  const auto r = run_cli("plan " + q(d / "long.json") + " --out " + q(d / "plan"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("long.json: field 'horizon_s': = 1e+12 s holds more than 1e8 lattice steps"));
  EXPECT_THAT(r.err, HasSubstr("--steps-per-cell"));
}

TEST(Cli, DefaultRunWritesTheThreeOutputs) {
  const auto d = fresh_dir();
  const auto r = run_cli("run --duration 30 --out " + q(d));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("trajectory.tum"));
  for (const char* f : {"trajectory.tum", "trajectory4d.csv", "summary.json"}) {
    EXPECT_TRUE(fs::exists(d / f)) << f;
  }
  const auto s = nlohmann::json::parse(read_all(d / "summary.json"));
  EXPECT_EQ(s["samples"].get<int>(), 30 * 200 + 1);
  EXPECT_GT(s["distance_m"].get<double>(), 5.0);
  EXPECT_EQ(s["settings"]["c_mps"].get<double>(), 1.0);
  EXPECT_TRUE(s["accuracy"].contains("ate_m"));
  for (const auto& e : fs::directory_iterator(d)) {
    EXPECT_EQ(e.path().string().find(".tmp-nav4d"), std::string::npos);  // nothing half written
  }
  // The built-in default also shows depth of a rendered stereo pair, scored against its truth.
  for (const char* f : {"left.png", "right.png", "disparity.pfm", "depth.png", "depth_preview.png", "cloud.ply"}) {
    EXPECT_TRUE(fs::exists(d / "stereo" / f)) << f;
  }
  EXPECT_LT(s["stereo"]["depth_error"]["median_rel"].get<double>(), 0.02);
}

TEST(Cli, StereoOnAPairThenStereoEval) {
  const auto d = fresh_dir();
  ASSERT_EQ(run_cli("run --duration 10 --out " + q(d / "run")).exit_code, 0);
  const fs::path st = d / "run" / "stereo";
  const auto r = run_cli("stereo --left " + q(st / "left.png") + " --right " + q(st / "right.png") +
                         " --max-disp 48 --out " + q(d / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("valid"));
  EXPECT_TRUE(fs::exists(d / "out" / "disparity.pfm"));
  EXPECT_TRUE(fs::exists(d / "out" / "disparity.png"));
  EXPECT_FALSE(fs::exists(d / "out" / "depth.png"));  // no calibration: disparity only
  const auto s = nlohmann::json::parse(read_all(d / "out" / "summary.json"));
  EXPECT_EQ(s["width"].get<int>(), 640);
  EXPECT_GT(s["valid_share"].get<double>(), 0.9);
  EXPECT_GT(s["compute_ms"].get<double>(), 0.0);
  const auto e = run_cli("stereo-eval " + q(d / "out" / "disparity.pfm") + " " + q(st / "disparity.pfm") + " --json " +
                         q(d / "eval.json"));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("bad-2.0"));
  const auto j = nlohmann::json::parse(read_all(d / "eval.json"));
  EXPECT_LT(j["bad2_percent"].get<double>(), 1.0);  // same matcher, same images
  // The stage times add up to the matcher's time; StereoSGBM's right view leaves no fewer pixels.
  const double stages = s["stage_ms"]["cost"].get<double>() + s["stage_ms"]["aggregate"].get<double>() +
                        s["stage_ms"]["select"].get<double>() + s["stage_ms"]["filter"].get<double>();
  EXPECT_NEAR(stages, s["compute_ms"].get<double>(), 0.05 * s["compute_ms"].get<double>() + 0.5);
  const auto l = run_cli("stereo --left " + q(st / "left.png") + " --right " + q(st / "right.png") +
                         " --max-disp 48 --right-view left --out " + q(d / "out-left"));
  ASSERT_EQ(l.exit_code, 0) << l.err;
  const auto sl = nlohmann::json::parse(read_all(d / "out-left" / "summary.json"));
  EXPECT_GE(sl["valid_share"].get<double>(), s["valid_share"].get<double>());
  EXPECT_TRUE(s["settings"]["reject_range_ends"].get<bool>());
  const auto k = run_cli("stereo --left " + q(st / "left.png") + " --right " + q(st / "right.png") +
                         " --max-disp 48 --keep-range-ends --levels 0 --out " + q(d / "out-keep"));
  ASSERT_EQ(k.exit_code, 0) << k.err;
  const auto sk = nlohmann::json::parse(read_all(d / "out-keep" / "summary.json"));
  EXPECT_FALSE(sk["settings"]["reject_range_ends"].get<bool>());
  EXPECT_EQ(sk["settings"]["levels"].get<int>(), 0);
  EXPECT_EQ(run_cli("stereo --left " + q(st / "left.png") + " --right " + q(st / "right.png") +
                    " --right-view sideways --out " + q(d / "out-bad"))
                .exit_code,
            2);
}

TEST(Cli, StereoBadInputExitsWithAMessageAndWritesNothing) {
  const auto d = fresh_dir();
  auto r = run_cli("stereo --left " + q(d / "nope.png") + " --right " + q(d / "nope.png") + " --out " + q(d / "o"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("nope.png"));
  EXPECT_FALSE(fs::exists(d / "o" / "summary.json"));
  r = run_cli("stereo --left " + q(d / "a.png") + " --out " + q(d / "o"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--right"));
  write_text(d / "broken.png", "\x89PNG not really");
  r = run_cli("stereo --left " + q(d / "broken.png") + " --right " + q(d / "broken.png") + " --out " + q(d / "o"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("cannot decode"));
  r = run_cli("stereo --dataset " + q(d / "no-recording") + " --out " + q(d / "o"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("no-recording' does not exist"));
  fs::create_directories(d / "empty");
  r = run_cli("stereo --dataset " + q(d / "empty") + " --out " + q(d / "o"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("has no stereo cameras"));
  ASSERT_EQ(run_cli("run --duration 10 --out " + q(d / "run")).exit_code, 0);
  const fs::path st = d / "run" / "stereo";
  r = run_cli("stereo --left " + q(st / "left.png") + " --right " + q(st / "right.png") + " --max-disp 5000 --out " +
              q(d / "o"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("num_disparities = 5000 must be in [1, 256]"));
  EXPECT_FALSE(fs::exists(d / "o" / "summary.json"));
}

TEST(Cli, StereoMiddleburyWithCalibrationWritesDepthAndCloud) {
  const fs::path s = dataset("middlebury-2014-trainingQ/MiddEval3/trainingQ/Motorcycle");
  NAV4D_REQUIRE_DATASET(s);
  const auto d = fresh_dir();
  const auto r = run_cli("stereo --left " + q(s / "im0.png") + " --right " + q(s / "im1.png") + " --calib " +
                         q(s / "calib.txt") + " --out " + q(d));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"disparity.pfm", "depth.png", "depth_preview.png", "cloud.ply", "summary.json"}) {
    EXPECT_TRUE(fs::exists(d / f)) << f;
  }
  const std::string ply = read_all(d / "cloud.ply");
  EXPECT_EQ(ply.rfind("ply\nformat binary_little_endian 1.0", 0), 0u);
  const fs::path gt = dataset("middlebury-2014-trainingQ/MiddEval3GT/trainingQ/Motorcycle");
  const auto e = run_cli("stereo-eval " + q(d / "disparity.pfm") + " " + q(gt / "disp0GT.pfm") + " --mask " +
                         q(gt / "mask0nocc.png") + " --json " + q(d / "eval.json"));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_LT(nlohmann::json::parse(read_all(d / "eval.json"))["bad2_percent"].get<double>(), 10.0);
}

TEST(Cli, StereoOnAnAslRecordingRectifiesAndCountsSkippedRows) {
  const fs::path root = dataset("euroc-mh-01-motion/MachineHall01_reduced");
  NAV4D_REQUIRE_DATASET(root);
  const auto d = fresh_dir();
  const auto r = run_cli("stereo --dataset " + q(root) + " --every 40 --no-cloud --quiet --out " + q(d));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = nlohmann::json::parse(read_all(d / "summary.json"));
  EXPECT_EQ(s["frames_matched"].get<int>(), 3);
  EXPECT_EQ(s["pairs_available"].get<int>(), 120);
  EXPECT_GT(s["skipped"]["cam0_missing_images"].get<int>(), 3000);
  EXPECT_NEAR(s["calibration"]["baseline_m"].get<double>(), 0.110, 0.002);
  EXPECT_TRUE(fs::exists(d / "frames" / std::to_string(s["frames"][0]["t_ns"].get<long long>()) / "depth.png"));
}

TEST(Cli, SimulateRunEvalRoundTrip) {
  const auto d = fresh_dir();
  ASSERT_EQ(run_cli("simulate --seed 3 --duration 30 --out " + q(d / "rec")).exit_code, 0);
  EXPECT_TRUE(fs::exists(d / "rec/mav0/imu0/data.csv"));
  EXPECT_TRUE(fs::exists(d / "rec/mav0/mag0/data.csv"));
  // A second simulate into the same (now not empty) folder is refused and leaves it as it was.
  const auto before = read_all(d / "rec/mav0/imu0/data.csv");
  const auto again = run_cli("simulate --seed 4 --duration 5 --out " + q(d / "rec"));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_THAT(again.err, HasSubstr("--force"));
  EXPECT_EQ(read_all(d / "rec/mav0/imu0/data.csv"), before);
  ASSERT_EQ(run_cli("simulate --seed 3 --duration 30 --force --out " + q(d / "rec")).exit_code, 0);
  EXPECT_EQ(read_all(d / "rec/mav0/imu0/data.csv"), before);  // same seed, same bytes
  ASSERT_EQ(run_cli("run " + q(d / "rec") + " --smooth --quiet --out " + q(d / "out")).exit_code, 0);
  const auto e = run_cli("eval " + q(d / "rec/mav0/state_groundtruth_estimate0/data.csv") + " " +
                         q(d / "out/trajectory.tum") + " --align se3 --json " + q(d / "eval.json"));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("ATE trans [m]"));
  const auto j = nlohmann::json::parse(read_all(d / "eval.json"));
  EXPECT_LT(j["ate_m"]["rmse"].get<double>(), 1.0);
  EXPECT_EQ(j["alignment"], "se3");
}

// A 10-minute gap in a recording's IMU stream (every file's rows after 10 s shifted by 600 s):
// not integrated across, said on the terminal and in summary.json; --max-gap inf integrates it and
// runs away.
// A run longer than the score's pose limit and the smoother's window, and an ASL folder longer
// than one read chunk: every row written, the score taken on a time grid and said so, the
// smoothing windowed, the report drawn (from the decimated copy), and `nav4d report` on the folder.
TEST(Cli, LongRunsStreamWithTheScoreOnAGrid) {
  const auto d = fresh_dir();
  const auto r = run_cli("run --duration 700 --c 299792458 --smooth --no-perception --quiet --out " + q(d / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_all(d / "out/summary.json"));
  EXPECT_EQ(j["samples"], 140001);
  EXPECT_DOUBLE_EQ(j["accuracy"]["scored_every_s"].get<double>(), 1.0 / 128.0);  // 1/512 s doubled twice
  EXPECT_GT(j["accuracy"]["matched_poses"].get<int>(), 89000);
  EXPECT_LT(j["accuracy"]["ate_percent_of_distance"].get<double>(), 2.0);
  EXPECT_TRUE(j["smoothed"].get<bool>());
  std::istringstream rows(read_all(d / "out/trajectory4d.csv"));
  std::size_t lines = 0;
  for (std::string line; std::getline(rows, line);) ++lines;
  EXPECT_EQ(lines, 140002u);  // header and every pose
  EXPECT_TRUE(fs::exists(d / "out/report.html"));
  ASSERT_EQ(run_cli("report " + q(d / "out")).exit_code, 0);
  // An ASL folder of 80 001 samples: two read chunks, the same trajectory as the built-in run of
  // the same walk.
  ASSERT_EQ(run_cli("simulate --duration 400 --seed 3 --out " + q(d / "rec")).exit_code, 0);
  ASSERT_EQ(run_cli("run " + q(d / "rec") + " --c 299792458 --no-report --quiet --out " + q(d / "asl")).exit_code, 0);
  ASSERT_EQ(
      run_cli("run --duration 400 --seed 3 --c 299792458 --no-perception --no-report --quiet --out " + q(d / "walk"))
          .exit_code,
      0);
  const auto a = nlohmann::json::parse(read_all(d / "asl/summary.json"));
  const auto w = nlohmann::json::parse(read_all(d / "walk/summary.json"));
  EXPECT_EQ(a["recording"]["imu_samples"], 80001);
  EXPECT_EQ(a["recording"]["mag_samples"], w["recording"]["mag_samples"]);
  EXPECT_NEAR(a["distance_m"].get<double>(), w["distance_m"].get<double>(), 1e-3);
}

TEST(Cli, LongImuGapIsResetAndReported) {
  const auto d = fresh_dir();
  ASSERT_EQ(run_cli("simulate --seed 2 --duration 30 --out " + q(d / "rec")).exit_code, 0);
  for (const char* f : {"imu0", "mag0", "state_groundtruth_estimate0"}) {
    const fs::path file = d / "rec/mav0" / f / "data.csv";
    std::istringstream in(read_all(file));
    std::string line, out;
    long long t0 = -1;
    while (std::getline(in, line)) {
      if (!line.empty() && line[0] != '#') {
        const auto comma = line.find(',');
        long long t = std::stoll(line.substr(0, comma));
        if (t0 < 0) t0 = t;
        if (t - t0 > 10'000'000'000LL) t += 600'000'000'000LL;
        line = std::to_string(t) + line.substr(comma);
      }
      out += line + "\n";
    }
    write_text(file, out);
  }
  const auto r = run_cli("run " + q(d / "rec") + " --c 299792458 --no-report --quiet --out " + q(d / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 gap(s) longer than 1 s"));
  const auto j = nlohmann::json::parse(read_all(d / "out/summary.json"));
  EXPECT_EQ(j["updates"]["gap_resets"], 1);
  EXPECT_LT(j["top_speed_mps"].get<double>(), 3.0);
  const auto across =
      run_cli("run " + q(d / "rec") + " --c 299792458 --max-gap inf --no-report --quiet --out " + q(d / "out2"));
  ASSERT_EQ(across.exit_code, 0) << across.err;
  EXPECT_GT(nlohmann::json::parse(read_all(d / "out2/summary.json"))["top_speed_mps"].get<double>(), 100.0);
}

TEST(Cli, SuperluminalRunStopsWithTheTimeSpeedAndAHint) {
  const auto d = fresh_dir();
  const auto r = run_cli("run --c 0.2 --duration 20 --quiet --out " + q(d));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("reached c = 0.2 m/s"));
  EXPECT_THAT(r.err, HasSubstr("--superluminal clamp"));
  EXPECT_FALSE(fs::exists(d / "trajectory.tum"));
  const auto ok = run_cli("run --c 0.2 --duration 20 --quiet --superluminal clamp --out " + q(d));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST(Cli, MalformedSourceDateEpochStopsTheRunBeforeItWrites) {
  const auto d = fresh_dir();
  const auto ok = run_cli("run --duration 20 --quiet --out " + q(d / "ok"));
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  ASSERT_EQ(setenv("SOURCE_DATE_EPOCH", "yesterday", 1), 0);
  const auto r = run_cli("run --duration 20 --quiet --out " + q(d / "out"));
  const auto rep = run_cli("report " + q(d / "ok"));
  ASSERT_EQ(unsetenv("SOURCE_DATE_EPOCH"), 0);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("SOURCE_DATE_EPOCH = 'yesterday'"));
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_EQ(rep.exit_code, 2);
  EXPECT_THAT(rep.err, HasSubstr("SOURCE_DATE_EPOCH"));
}

TEST(Cli, BadRecordingNamesFileAndLine) {
  const auto d = fresh_dir();
  write_text(d / "rec/mav0/imu0/data.csv",
             "#timestamp [ns],wx,wy,wz,ax,ay,az\n1000,0,0,0,0,0,9.8\n2000,0,0,x,0,0,9.8\n");
  const auto r = run_cli("run " + q(d / "rec") + " --quiet --out " + q(d / "out"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("imu0/data.csv:3"));
  EXPECT_THAT(r.err, HasSubstr("'x'"));
  const auto m = run_cli("run " + q(d / "nothing-here") + " --quiet --out " + q(d / "out"));
  EXPECT_EQ(m.exit_code, 1);
  EXPECT_THAT(m.err, HasSubstr("does not exist"));
  const auto e = run_cli("eval " + q(d / "nope.tum") + " " + q(d / "nope.tum"));
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_THAT(e.err, HasSubstr("cannot open"));
}

TEST(Cli, RunsOnRealCsvLogWithUnitsInHeader) {
  const auto p = dataset("xio-fusion-sensor-data/Examples/Python/sensor_data.csv");
  NAV4D_REQUIRE_DATASET(p);
  const auto d = fresh_dir();
  const auto r = run_cli("run " + q(p) + " --mode ahrs --quiet --out " + q(d));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = nlohmann::json::parse(read_all(d / "summary.json"));
  EXPECT_EQ(s["recording"]["format"], "csv");
  EXPECT_EQ(s["settings"]["mode"], "ahrs");
}

TEST(Cli, RunAtSiSpeedOfLightDrawsTheReportOfANearlyConstantGamma) {
  // At SI c a walk's Gamma spans one unit in the last place of 1: the time series once looped
  // over that range until memory ran out (std::bad_alloc after 60 s and 17 GB).
  const auto d = fresh_dir();
  const auto r = run_cli("run --c 299792458 --duration 20 --no-perception --quiet --out " + q(d));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "report.html"));
  EXPECT_TRUE(fs::exists(d / "pictures" / "timeseries.svg"));
}

TEST(Cli, RunWithCamerasUsesVisualFixedPointsAndScoresAgainstTheOrbSlamGroundTruth) {
  const auto rec = dataset("euroc-mh-01-motion/MachineHall01_reduced");
  const auto gt = dataset("euroc-mh-01-motion/evaluation/Ground_truth/EuRoC_left_cam/MH01_GT.txt");
  NAV4D_REQUIRE_DATASET(rec);
  NAV4D_REQUIRE_DATASET(gt);
  const auto d = fresh_dir();
  auto r = run_cli("run " + q(rec) + " --c 299792458 --no-perception --no-report --out " + q(d) + " --groundtruth " +
                   q(gt) + " --groundtruth-frame cam0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("ATE (SE3)"));
  EXPECT_TRUE(fs::exists(d / "landmarks.ply"));
  // The report draws them in its 3-D view.
  ASSERT_EQ(run_cli("report " + q(d)).exit_code, 0);
  const std::string html = read_all(d / "report.html");
  EXPECT_THAT(html, HasSubstr("3-D trajectory and visual fixed points"));
  EXPECT_THAT(html, HasSubstr("\"l\":[["));
  const auto s = nlohmann::json::parse(read_all(d / "summary.json"));
  EXPECT_GT(s["vio"]["frames_used"].get<int>(), 100);
  EXPECT_LT(s["accuracy"]["ate_m"]["rmse"].get<double>(), 0.03);
  // The heading of visual fixed points is the first camera's: scored after its constant offset.
  const auto& o = s["accuracy"]["orientation_deg"];
  EXPECT_TRUE(o.contains("heading_offset_removed_deg"));
  EXPECT_LT(o["total_rmse"].get<double>(), 1.0);
  EXPECT_LT(o["inclination_rmse"].get<double>(), 1.0);
  // --no-vision: the IMU alone over the whole recording (the former behaviour).
  r = run_cli("run " + q(rec) + " --c 299792458 --no-perception --no-report --no-vision --quiet --out " + q(d / "nv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(nlohmann::json::parse(read_all(d / "nv" / "summary.json")).contains("vio"));
  // cam0 poses need the recording's camera calibration.
  r = run_cli("run --quiet --no-perception --no-report --out " + q(d / "x") + " --groundtruth " + q(gt) +
              " --groundtruth-frame cam0");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("cam0"));
}

TEST(Cli, SimulatedMotionWithCamerasRunsAsAnAslRecordingWithVisionAndPerception) {
  // nav4d simulate --motion writes an ASL recording with stereo cameras (a fixture nav4d makes
  // itself); nav4d run reads it as it reads EuRoC: visual fixed points and perception, whose
  // regions.json is written for every perception run.
  const auto d = fresh_dir();
  auto r = run_cli("simulate --motion handheld --duration 5 --seed 3 --out " + q(d / "rec"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"mav0/cam0/sensor.yaml", "mav0/cam1/data.csv", "mav0/imu0/data.csv"})
    EXPECT_TRUE(fs::exists(d / "rec" / f)) << f;
  r = run_cli("run " + q(d / "rec") + " --c 299792458 --no-report --quiet --out " + q(d / "run"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = nlohmann::json::parse(read_all(d / "run" / "summary.json"));
  EXPECT_EQ(s["recording"]["format"], "asl");
  EXPECT_GT(s["vio"]["frames_used"].get<int>(), 80);
  EXPECT_LT(s["accuracy"]["ate_percent_of_distance"].get<double>(), 2.0);
  EXPECT_GT(s["perception"]["frames"].get<int>(), 80);
  const auto regions = nlohmann::json::parse(read_all(d / "run" / "perception" / "regions.json"));
  EXPECT_TRUE(regions["regions"].is_array());
  EXPECT_EQ(regions["c"].get<double>(), 299792458.0);
  EXPECT_TRUE(fs::exists(d / "run" / "perception" / "obstacles.json"));
  // The camera clock estimated online (the simulated one has none): said on the terminal and in
  // summary.json.
  r = run_cli("run " + q(d / "rec") + " --c 299792458 --no-report --no-perception --estimate-camera-offset --out " +
              q(d / "run2"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("(estimated online, sigma"));
  const auto s2 = nlohmann::json::parse(read_all(d / "run2" / "summary.json"));
  EXPECT_TRUE(s2["vio"]["camera_time_offset_estimated"].get<bool>());
  EXPECT_NEAR(s2["vio"]["camera_time_offset_s"].get<double>(), 0.0, 0.003);
  EXPECT_GT(s2["vio"]["camera_time_offset_sigma_s"].get<double>(), 0.0);
}

TEST(Cli, AStereoRigThatIsNotOneSaysWhatIsWrong) {
  // One camera only, or two of different sizes: exit 1 naming the folder or file, never a
  // silent IMU-only run.
  const auto d = fresh_dir();
  auto r = run_cli("simulate --motion handheld --duration 3 --seed 2 --out " + q(d / "rec"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path yaml = d / "rec" / "mav0" / "cam1" / "sensor.yaml";
  std::string text = read_all(yaml);
  const auto at = text.find("resolution: [");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, text.find(']', at) - at + 1, "resolution: [320, 200]");
  write_text(yaml, text);
  r = run_cli("run " + q(d / "rec") + " --c 299792458 --no-report --quiet --out " + q(d / "a"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("cam1/sensor.yaml': resolution 320x200, but cam0's is 376x240"));
  fs::remove_all(d / "rec" / "mav0" / "cam1");
  r = run_cli("run " + q(d / "rec") + " --c 299792458 --no-report --quiet --out " + q(d / "b"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("has cam0/ but no cam1/"));
  EXPECT_THAT(r.err, HasSubstr("--no-vision --no-perception"));
  EXPECT_FALSE(fs::exists(d / "b" / "summary.json"));
  // As it says: the IMU alone.
  r = run_cli("run " + q(d / "rec") + " --c 299792458 --no-report --quiet --no-vision --no-perception --out " +
              q(d / "c"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(Cli, CameraFramesOutOfOrderMissingOrUncalibratedAreNamedOrCounted) {
  // Issue 22's bad input: frames out of order and a missing calibration are errors naming the
  // file (exit 1, no output folder); a missing image is a skipped, counted frame.
  const auto d = fresh_dir();
  auto r = run_cli("simulate --motion handheld --duration 3 --seed 2 --out " + q(d / "rec"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path cam0 = d / "rec" / "mav0" / "cam0";
  const std::string csv = read_all(cam0 / "data.csv");
  // A missing image: the frame is skipped and counted by the VIO and the perception.
  std::istringstream lines(csv);
  std::string header, first, second;
  std::getline(lines, header);
  std::getline(lines, first);
  std::getline(lines, second);
  fs::remove(cam0 / "data" / second.substr(second.find(',') + 1));
  r = run_cli("run " + q(d / "rec") + " --c 299792458 --no-report --quiet --out " + q(d / "a"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_all(d / "a" / "summary.json"));
  EXPECT_EQ(j["vio"]["frames_missing"].get<int>(), 1);
  EXPECT_EQ(j["perception"]["missing_images"].get<int>(), 1);
  // Two rows swapped: the file, its line and the field.
  std::string swapped = csv;
  swapped.replace(swapped.find(first), first.size() + 1 + second.size(), second + "\n" + first);
  write_text(cam0 / "data.csv", swapped);
  r = run_cli("run " + q(d / "rec") + " --c 299792458 --no-report --quiet --out " + q(d / "b"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("cam0/data.csv:3"));
  EXPECT_THAT(r.err, HasSubstr("timestamps must increase strictly"));
  EXPECT_FALSE(fs::exists(d / "b"));
  write_text(cam0 / "data.csv", csv);
  // No calibration.
  fs::remove(cam0 / "sensor.yaml");
  r = run_cli("run " + q(d / "rec") + " --c 299792458 --no-report --quiet --out " + q(d / "c"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("cam0/sensor.yaml"));
  EXPECT_FALSE(fs::exists(d / "c"));
}

TEST(Cli, PlanRandomThenReplanTheWrittenScenario) {
  const auto d = fresh_dir();
  auto r = run_cli("plan --random 15 --size 64 --seed 4 --out " + q(d / "a"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("plan.csv"));
  for (const char* f : {"scenario.json", "plan.csv", "plan.json"}) EXPECT_TRUE(fs::exists(d / "a" / f)) << f;
  const auto j = nlohmann::json::parse(read_all(d / "a" / "plan.json"));
  EXPECT_TRUE(j["found"].get<bool>());
  EXPECT_GE(j["min_clearance_dynamic_m"].get<double>(), j["safety_distance_m"].get<double>());
  EXPECT_LE(j["max_accel_mps2"].get<double>(), 1.001);
  r = run_cli("plan " + q(d / "a" / "scenario.json") + " --planner astar --out " + q(d / "b"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto k = nlohmann::json::parse(read_all(d / "b" / "plan.json"));
  EXPECT_NEAR(k["lattice_arrival_time_s"].get<double>(), j["lattice_arrival_time_s"].get<double>(), 1e-9);
  EXPECT_GE(k["expansions"].get<double>(), j["expansions"].get<double>());
}

TEST(Cli, PlanNoPathExitsWithThreeAndBadScenarioWithAMessage) {
  const auto d = fresh_dir();
  write_text(d / "walled.json", R"({"map": {"resolution": 0.5, "grid": ["....#....", "....#....", "....#...."]},
    "start": [0.75, 0.75], "goal": [4.25, 0.75], "robot": {"radius": 0.1, "max_speed": 0.5, "max_accel": 1.0},
    "safety_distance": 0.05})");
  auto r = run_cli("plan " + q(d / "walled.json") + " --out " + q(d / "o"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_THAT(r.err, HasSubstr("blocked"));
  const auto j = nlohmann::json::parse(read_all(d / "o" / "plan.json"));
  EXPECT_FALSE(j["found"].get<bool>());
  EXPECT_EQ(j["reason"], "blocked");
  EXPECT_FALSE(fs::exists(d / "o" / "plan.csv"));
  write_text(d / "bad.json", R"({"map": {"resolution": 0.5, "grid": ["....", "...."]}, "start": [0.75, 0.75],
    "goal": [1.75, 0.75], "obstacles": [{"radius": 0.2, "waypoints": [[5, 1, 1], [2, 1.5, 1]]}]})");
  r = run_cli("plan " + q(d / "bad.json") + " --out " + q(d / "p"));
  EXPECT_EQ(r.exit_code, 1);  // bad data in a file; a bad command-line value is a usage error (2)
  EXPECT_THAT(r.err, HasSubstr("obstacles[0].waypoints[1]"));
  EXPECT_FALSE(fs::exists(d / "p"));  // bad input leaves no output folder
  r = run_cli("plan --random 5 --size 32 --resolution -1 --out " + q(d / "p"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("resolution"));
  EXPECT_FALSE(fs::exists(d / "p"));
  write_text(d / "broken.json", "{\"map\": ");
  r = run_cli("plan " + q(d / "broken.json") + " --out " + q(d / "p"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("broken.json"));
}

TEST(Cli, PlanInsideARunFolderJoinsItsReportAndNeverReplacesIt) {
  const auto d = fresh_dir();
  ASSERT_EQ(run_cli("run --duration 10 --quiet --out " + q(d / "run")).exit_code, 0);
  write_text(d / "open.json", R"({"map": {"resolution": 0.5, "grid": ["..........", "..........", "..........",
    "..........", ".........."]}, "start": [0.75, 0.75], "goal": [4.25, 0.75],
    "robot": {"radius": 0.1, "max_speed": 0.5, "max_accel": 1.0},
    "safety_distance": 0.05, "obstacles": [{"id": "cart", "radius": 0.2, "waypoints": [[0, 2.5, 2.25], [20, 2.6, 2.25]]}]})");
  const std::string before = read_all(d / "run" / "report.html");
  EXPECT_THAT(before, Not(HasSubstr("Space-time plan")));
  // The run's folder itself: refused before anything is written.
  auto r = run_cli("plan " + q(d / "open.json") + " --out " + q(d / "run"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr((d / "run" / "plan").string()));
  EXPECT_FALSE(fs::exists(d / "run" / "plan.json"));
  EXPECT_EQ(read_all(d / "run" / "report.html"), before);
  // RUN/plan: the plan's own files, and the run's report shows it.
  r = run_cli("plan " + q(d / "open.json") + " --out " + q(d / "run" / "plan"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("joined the run's report"));
  EXPECT_TRUE(fs::exists(d / "run" / "plan" / "report.html"));
  std::string joined = read_all(d / "run" / "report.html");
  EXPECT_THAT(joined, HasSubstr("Space-time plan"));
  EXPECT_THAT(joined, HasSubstr("plan: travel time"));
  EXPECT_THAT(joined, HasSubstr("Schlingel"));  // still the run's report
  // A plan without a path replaces the earlier one there: the report gives the reason.
  write_text(d / "walled.json", R"({"map": {"resolution": 0.5, "grid": ["....#....", "....#....", "....#...."]},
    "start": [0.75, 0.75], "goal": [4.25, 0.75], "robot": {"radius": 0.1, "max_speed": 0.5, "max_accel": 1.0},
    "safety_distance": 0.05})");
  r = run_cli("plan " + q(d / "walled.json") + " --out " + q(d / "run" / "plan"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  joined = read_all(d / "run" / "report.html");
  EXPECT_THAT(joined, HasSubstr("no path: blocked"));
  EXPECT_THAT(joined, Not(HasSubstr("Space-time plan")));
}

TEST(Cli, PlanTheDocumentedExamplesAmongTheObstaclesTheRunSaw) {
  // README: nav4d run's perception writes the moving regions it saw as obstacles of the plan's
  // format; --obstacles adds them to docs/examples/room.json, the floor of the built-in room.
  const auto d = fresh_dir();
  const fs::path examples = NAV4D_EXAMPLES_DIR;
  auto r = run_cli("plan " + q(examples / "crossing.json") + " --out " + q(d / "crossing"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(run_cli("run --quiet --out " + q(d / "run")).exit_code, 0);
  const fs::path seen = d / "run" / "perception" / "obstacles.json";
  const auto file = nlohmann::json::parse(read_all(seen));
  ASSERT_GE(file["obstacles"].size(), 1u) << "the built-in room's spheres are seen moving";
  r = run_cli("plan " + q(examples / "room.json") + " --obstacles " + q(seen) + " --out " + q(d / "run" / "plan"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_all(d / "run" / "plan" / "plan.json"));
  EXPECT_EQ(j["obstacles"].get<std::size_t>(), file["obstacles"].size());
  EXPECT_EQ(j["obstacle_files"][0], seen.string());
  for (const auto& o : file["obstacles"]) {
    const std::string id = o["id"].get<std::string>();
    ASSERT_TRUE(j["min_clearance_m"].contains(id)) << id;
    EXPECT_GE(j["min_clearance_m"][id].get<double>(), j["safety_distance_m"].get<double>()) << id;
  }
  EXPECT_THAT(read_all(d / "run" / "report.html"), HasSubstr("Space-time plan"));
  // The same file twice gives every id twice; a file that is not there is named.
  r = run_cli("plan " + q(examples / "room.json") + " --obstacles " + q(seen) + " --obstacles " + q(seen) + " --out " +
              q(d / "p"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("is already the id of obstacles[0]"));
  r = run_cli("plan " + q(examples / "room.json") + " --obstacles " + q(d / "nope.json") + " --out " + q(d / "p"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("nope.json"));
  EXPECT_FALSE(fs::exists(d / "p"));
}

/// GPS as the reference on the shared comma2k19 drive, as a user runs it: the geodetic outputs,
/// the GNSS section of summary.json, an outage.
TEST(Cli, GnssRunOnComma2k19WritesTheTrackFiles) {
  const fs::path rec = dataset("comma2k19-example");
  NAV4D_REQUIRE_DATASET(rec);
  const fs::path out = fresh_dir();
  const auto r = run_cli("run " + q(rec) + " --c 299792458 --quiet --no-report --gnss-outage 25:10 --out " + q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"trajectory_geodetic.csv", "track.geojson", "track.kml", "track.gpx", "trajectory.tum"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const auto j = nlohmann::json::parse(read_all(out / "summary.json"));
  const auto& g = j.at("gnss");
  EXPECT_GT(g.at("used").get<int>(), 400);
  EXPECT_GT(g.at("in_outage").get<int>(), 90);
  EXPECT_LT(g.at("horizontal_median_m").get<double>(), 1.0);
  ASSERT_EQ(g.at("outages").size(), 1u);
  EXPECT_LT(g.at("outages")[0][2].get<double>(), 5.0);  // error at the outage's end, m
  EXPECT_EQ(j.at("recording").at("format"), "comma2k19");
  if (std::system("command -v gpsbabel > /dev/null 2>&1") == 0) {
    const std::string cmd = "gpsbabel -t -i gpx -f " + q(out / "track.gpx") + " -o unicsv -F " + q(out / "t.csv");
    EXPECT_EQ(std::system(cmd.c_str()), 0);
  }
}

// --geoid: the map formats' heights above EGM96 (Debian's proj-data), the others ellipsoidal. In
// the San Francisco Bay Area EGM96 lies about 32.4 m below the ellipsoid.
TEST(Cli, GeoidGivesTheMapTracksHeightsAboveIt) {
  const fs::path rec = dataset("comma2k19-example");
  NAV4D_REQUIRE_DATASET(rec);
  const fs::path geoid = "/usr/share/proj/egm96_15.gtx";
  if (!fs::exists(geoid)) GTEST_SKIP() << geoid << " not found (Debian package proj-data)";
  const fs::path out = fresh_dir();
  const auto r =
      run_cli("run " + q(rec) + " --c 299792458 --quiet --no-report --geoid " + q(geoid) + " --out " + q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string gpx = read_all(out / "track.gpx");
  EXPECT_THAT(gpx, HasSubstr("height above the geoid of egm96_15.gtx"));
  EXPECT_THAT(read_all(out / "track.kml"), HasSubstr("heights above the geoid of egm96_15.gtx"));
  // The first point: its ellipsoidal height in trajectory_geodetic.csv, its map height in the GPX.
  std::istringstream csv(read_all(out / "trajectory_geodetic.csv"));
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  std::vector<std::string> cols;
  std::stringstream rs(row);
  for (std::string c; std::getline(rs, c, ',');) cols.push_back(c);
  ASSERT_GE(cols.size(), 4u);
  const std::size_t at = gpx.find("<ele>");
  ASSERT_NE(at, std::string::npos);
  const double ele = std::stod(gpx.substr(at + 5));
  EXPECT_NEAR(ele - std::stod(cols[3]), 32.4, 1.0);
  const auto j = nlohmann::json::parse(read_all(out / "summary.json"));
  EXPECT_THAT(j.at("gnss").at("heights").get<std::string>(), HasSubstr("above the geoid of " + geoid.string()));
  if (std::system("command -v gpsbabel > /dev/null 2>&1") == 0) {
    const std::string cmd = "gpsbabel -t -i gpx -f " + q(out / "track.gpx") + " -o unicsv -F " + q(out / "t.csv");
    EXPECT_EQ(std::system(cmd.c_str()), 0);
  }
}

TEST(Cli, GnssBadInputsSayWhatIsWrong) {
  const fs::path dir = fresh_dir();
  const auto no_fixes = run_cli("run --geoid " + q(dir / "g.gtx") + " --quiet --no-report --out " + q(dir / "g"));
  EXPECT_EQ(no_fixes.exit_code, 2);
  EXPECT_THAT(no_fixes.err, HasSubstr("--geoid gives the heights of the GNSS track files"));
  EXPECT_FALSE(fs::exists(dir / "g"));
  const auto origin = run_cli("run --origin 95,0,0 --quiet --no-report --out " + q(dir / "a"));
  EXPECT_EQ(origin.exit_code, 2);
  EXPECT_THAT(origin.err, HasSubstr("latitude = 95"));
  const fs::path comma = dataset("comma2k19-example");
  if (fs::exists(comma)) {
    std::ofstream(dir / "bad.gtx") << "not a grid";
    const auto bad_grid =
        run_cli("run " + q(comma) + " --geoid " + q(dir / "bad.gtx") + " --quiet --no-report --out " + q(dir / "h"));
    EXPECT_EQ(bad_grid.exit_code, 1);
    EXPECT_THAT(bad_grid.err, HasSubstr("bad.gtx"));
    EXPECT_THAT(bad_grid.err, HasSubstr("40-byte header"));
    EXPECT_FALSE(fs::exists(dir / "h"));
  }
  const auto missing = run_cli("run --gnss " + q(dir / "none.csv") + " --quiet --no-report --out " + q(dir / "b"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("none.csv"));
  write_text(dir / "bad.csv", "t_s,lat_deg,lon_deg,h_m\n1.0,37.7,-122.4,30\n2.0,91.0,-122.4,30\n");
  const auto bad = run_cli("run --gnss " + q(dir / "bad.csv") + " --quiet --no-report --out " + q(dir / "c"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("bad.csv:3"));
  EXPECT_THAT(bad.err, HasSubstr("lat_deg"));
  // Fixes on another clock than the IMU's: no silent jump by the distance to the Earth's centre.
  write_text(dir / "far.csv", "t_s,lat_deg,lon_deg,h_m\n1e6,37.7,-122.4,30\n1000000.1,37.7,-122.4,30\n");
  const auto far = run_cli("run --gnss " + q(dir / "far.csv") + " --quiet --no-report --out " + q(dir / "d"));
  EXPECT_NE(far.exit_code, 0);
  EXPECT_THAT(far.err, HasSubstr("do not overlap"));
  EXPECT_FALSE(fs::exists(dir / "d" / "trajectory.tum"));
  EXPECT_EQ(run_cli("run --gnss-outage 5 --quiet --out " + q(dir / "e")).exit_code, 2);
  EXPECT_EQ(run_cli("run --gnss-lever 1,2 --quiet --out " + q(dir / "f")).exit_code, 2);
}

// An indoor phone walk: the floor's magnetic map built from walks with waypoints, then a walk
// localised on it (docs/indoor.md); PDR alone without the map; a map of another floor refused.
TEST(Cli, MagneticMapBuildAndIndoorRun) {
  const auto d = fresh_dir();
  write_synthetic_floor(d / "floor");
  for (int k = 0; k < 4; ++k) {
    SyntheticWalkOptions o;
    o.seed = static_cast<std::uint64_t>(k + 1);
    const double y = 5.0 + 8.0 * k;
    write_synthetic_walk(d / "floor" / "path_data_files" / ("w" + std::to_string(k) + ".txt"),
                         {{4, y}, {20, y}, {36, y}}, o);
  }
  auto r = run_cli("magmap build " + q(d / "floor" / "path_data_files") + " --floor " + q(d / "floor") + " --out " +
                   q(d / "maps" / "f.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("4 of 4 walks"));
  EXPECT_TRUE(fs::exists(d / "maps" / "f.png"));
  EXPECT_EQ(nlohmann::json::parse(read_all(d / "maps" / "f.json"))["format"], "nav4d-magmap");

  const auto walk = d / "floor" / "path_data_files" / "w1.txt";
  r = run_cli("run " + q(walk) + " --floor " + q(d / "floor") + " --magmap " + q(d / "maps" / "f.json") +
              " --c 299792458 --quiet --no-report --out " + q(d / "run"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto s = nlohmann::json::parse(read_all(d / "run" / "summary.json"));
  EXPECT_EQ(s["recording"]["format"], "indoor");
  EXPECT_EQ(s["indoor"]["method"], "magnetic map");
  EXPECT_EQ(s["indoor"]["start"], "first waypoint");
  EXPECT_LT(s["indoor"]["mean_error_m"].get<double>(), 3.0);
  EXPECT_TRUE(s["indoor"].contains("pdr_mean_error_m"));
  EXPECT_TRUE(fs::exists(d / "run" / "trajectory4d.csv"));
  // With the report: the map's picture with the run's track over it, in the report.
  r = run_cli("run " + q(walk) + " --floor " + q(d / "floor") + " --magmap " + q(d / "maps" / "f.json") +
              " --c 299792458 --quiet --out " + q(d / "rep"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "rep" / "pictures" / "magmap.png"));
  EXPECT_THAT(read_all(d / "rep" / "report.html"), HasSubstr("<h2>Magnetic map</h2>"));

  r = run_cli("run " + q(walk) + " --floor " + q(d / "floor") + " --c 299792458 --quiet --no-report --out " +
              q(d / "pdr"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  s = nlohmann::json::parse(read_all(d / "pdr" / "summary.json"));
  EXPECT_EQ(s["indoor"]["method"], "pdr");

  SyntheticWalkOptions other;
  other.floor_id = "F9";
  write_synthetic_walk(d / "f9.txt", {{4, 5}, {20, 5}}, other);
  r = run_cli("run " + q(d / "f9.txt") + " --magmap " + q(d / "maps" / "f.json") + " --c 299792458 --quiet --out " +
              q(d / "f9"));
  EXPECT_EQ(r.exit_code, 2);  // the wrong map for this walk: an argument error
  EXPECT_THAT(r.err, HasSubstr("of floor synthetic-floor, the walk"));
  EXPECT_FALSE(fs::exists(d / "f9" / "trajectory4d.csv"));

  r = run_cli("run --magmap " + q(d / "maps" / "f.json") + " --quiet --out " + q(d / "none"));
  EXPECT_EQ(r.exit_code, 2);  // a usage error
  EXPECT_THAT(r.err, HasSubstr("--floor and --magmap are for indoor phone walks"));
}

}  // namespace
}  // namespace nav4d::test
