/// @file
/// @brief The run folder's contract: summary.json written from the typed summary reads back into
/// the same summary, and the layout names each file once.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "nav4d/core/error.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/runfolder/layout.hpp"
#include "nav4d/runfolder/stereo_folder.hpp"
#include "nav4d/runfolder/trajectory_folder.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

nlohmann::json read_file(const fs::path& f) {
  std::ifstream in(f);
  return nlohmann::json::parse(in);
}

TEST(RunSummary, SummaryJsonReadsBackIntoTheSameSummary) {
  jobs::RunOptions o;
  o.default_walk.duration_s = 12.0;
  o.out_dir = fresh_dir();
  o.report = false;
  const jobs::RunResult r = jobs::run(o);
  const nlohmann::json written = read_file(r.summary_json);
  EXPECT_EQ(r.summary_json, o.out_dir / runfolder::run_files::kSummary);
  EXPECT_EQ(written, runfolder::to_json(r.summary));
  const runfolder::RunSummary back = runfolder::run_summary_from_json(written, r.summary_json.string());
  EXPECT_EQ(runfolder::to_json(back), written);  // every field, accuracy and perception included
  ASSERT_TRUE(back.accuracy && back.accuracy->se3);
  EXPECT_EQ(back.accuracy->se3->ate_m.rmse, r.summary.accuracy->se3->ate_m.rmse);
  EXPECT_EQ(back.settings.c_mps, 1.0);
  EXPECT_TRUE(back.perception.has_value());
}

TEST(RunSummary, AVioSectionAndDriftFiguresRoundTrip) {
  runfolder::RunSummary s;
  s.recording.source = "x";
  s.vio = runfolder::VioInfo{};
  s.vio->frames = 7;
  s.vio->span_s = {0.5, 9.5};
  s.accuracy = runfolder::AccuracyInfo{};
  s.accuracy->rpe_percent_by_distance = {{1.0, {}}, {2.0, {}}, {10.0, {}}};
  s.accuracy->rpe_percent_by_distance[2].second.median = 0.25;
  s.accuracy->error = "too few poses";
  const auto j = runfolder::to_json(s);
  const auto back = runfolder::run_summary_from_json(j, "summary.json");
  EXPECT_EQ(runfolder::to_json(back), j);
  ASSERT_EQ(back.accuracy->rpe_percent_by_distance.size(), 3u);
  EXPECT_EQ(back.accuracy->rpe_percent_by_distance[2].first, 10.0);  // in length order, not key order
  EXPECT_EQ(back.accuracy->rpe_percent_by_distance[2].second.median, 0.25);
  EXPECT_EQ(back.vio->span_s.second, 9.5);
}

TEST(RunSummary, AFieldOfTheWrongTypeNamesTheFileAndField) {
  nlohmann::json j = runfolder::to_json(runfolder::RunSummary{});
  j["settings"]["c_mps"] = "fast";
  try {
    (void)runfolder::run_summary_from_json(j, "run/summary.json");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr("run/summary.json"));
    EXPECT_THAT(e.what(), HasSubstr("settings.c_mps"));
  }
  EXPECT_THROW((void)runfolder::run_summary_from_json(nlohmann::json::array(), "s.json"), ParseError);
  // An older or hand-made file without sections reads with defaults.
  const auto partial = runfolder::run_summary_from_json({{"samples", 3}}, "s.json");
  EXPECT_EQ(partial.samples, 3u);
  EXPECT_FALSE(partial.accuracy.has_value());
}

TEST(RunFolder, EachFileIsNamedOnceAndJoinsAFolder) {
  EXPECT_EQ(fs::path("out") / runfolder::run_files::kTrajectory4d, fs::path("out") / "trajectory4d.csv");
  EXPECT_EQ(fs::path("run") / runfolder::run_files::kPlan / runfolder::plan_files::kPlanJson,
            fs::path("run/plan/plan.json"));
  const std::vector<runfolder::RunFile> top = {
      runfolder::run_files::kTrajectoryTum, runfolder::run_files::kTrajectory4d,
      runfolder::run_files::kSummary,       runfolder::run_files::kGroundTruthTum,
      runfolder::run_files::kLandmarks,     runfolder::run_files::kReport,
      runfolder::run_files::kPictures,      runfolder::run_files::kStereo,
      runfolder::run_files::kPerception,    runfolder::run_files::kPlan};
  for (std::size_t i = 0; i < top.size(); ++i) {
    EXPECT_FALSE(top[i].caption.empty()) << top[i].name;
    for (std::size_t k = i + 1; k < top.size(); ++k) EXPECT_NE(top[i].name, top[k].name);
  }
}

// The head (the run's first head_ns) is whole once a later pose has come, in whatever chunks
// the poses arrive, and it holds exactly the poses within its span.
TEST(TrajectoryFolder, TheHeadIsCompleteOnceAPoseBeyondItsSpanHasCome) {
  runfolder::TrajectoryFolderOptions o;
  o.head_ns = 1'000'000'000;  // 1 s
  runfolder::TrajectoryFolder folder(fresh_dir(), o);
  const auto poses_at = [](std::int64_t first_ns, int n) {
    std::vector<imu::Pose4D> poses(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) poses[static_cast<std::size_t>(i)].t_ns = first_ns + 100'000'000LL * i;
    return poses;
  };
  const std::int64_t t0 = 5'000'000'000;
  folder.add_poses(poses_at(t0, 6));  // 0 .. 0.5 s
  EXPECT_FALSE(folder.head_complete());
  folder.add_poses(poses_at(t0 + 600'000'000, 5));  // 0.6 .. 1.0 s: the span's last pose, not beyond it
  EXPECT_FALSE(folder.head_complete());
  EXPECT_EQ(folder.head_poses().size(), 11u);
  folder.add_poses(poses_at(t0 + 1'100'000'000, 3));
  EXPECT_TRUE(folder.head_complete());
  EXPECT_EQ(folder.head_poses().size(), 11u);
  EXPECT_EQ(folder.head_poses().back().t_ns, t0 + 1'000'000'000);

  runfolder::TrajectoryFolder no_head(fresh_dir(), runfolder::TrajectoryFolderOptions{});
  no_head.add_poses(poses_at(t0, 30));
  EXPECT_FALSE(no_head.head_complete());  // no head asked for: never complete
  EXPECT_TRUE(no_head.head_poses().empty());
}

// Issue 24, item 10: a calibration whose doffs leaves d + doffs <= 0 gives no depth; the summary
// says how much depth there is and warns, rather than reporting the disparity's share alone.
TEST(StereoFolder, ADoffsThatLeavesNoDepthIsWarnedAbout) {
  const auto d = fresh_dir();
  stereo::StereoPair pair;
  pair.left = cv::Mat(20, 30, CV_8U, cv::Scalar(100));
  pair.right = pair.left.clone();
  stereo::DisparityResult res;
  res.disparity = cv::Mat(20, 30, CV_32F, cv::Scalar(12.0f));
  res.valid_share = 1.0;
  stereo::SgmSettings st;
  pair.calib = stereo::StereoCalib{100.0, 15.0, 10.0, 0.0, 0.1, 0};
  const auto good = runfolder::write_stereo_outputs(d / "good", pair, res, st, false);
  EXPECT_DOUBLE_EQ(good["depth_valid_share"].get<double>(), 1.0);
  EXPECT_FALSE(good.contains("warnings"));
  pair.calib->doffs = -50.0;
  const auto bad = runfolder::write_stereo_outputs(d / "bad", pair, res, st, false);
  EXPECT_DOUBLE_EQ(bad["depth_valid_share"].get<double>(), 0.0);
  ASSERT_TRUE(bad.contains("warnings"));
  EXPECT_THAT(bad["warnings"][0].get<std::string>(), HasSubstr("doffs = -50 px"));
}

}  // namespace
}  // namespace nav4d::test
