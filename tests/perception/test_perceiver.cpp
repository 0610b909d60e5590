/// @file
/// @brief Perception over time against exact truth: rendered sequences with known camera motion
/// (static scene: nothing moves; moving spheres: masks, velocities), the Lorentz relative
/// velocity, the bounded 4D cloud, pose interpolation and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "nav4d/core/error.hpp"
#include "nav4d/perception/perceiver.hpp"
#include "nav4d/sim/stereo_scene.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::test {
namespace {

namespace fs = std::filesystem;
using namespace nav4d::perception;

sim::StereoRigModel rig() {
  sim::StereoRigModel r;
  r.width = 320;
  r.height = 240;
  r.f = 260;
  r.cx = 159.5;
  r.cy = 119.5;
  r.baseline_m = 0.2;
  r.supersample = 1;
  return r;
}

struct Sequence {
  std::vector<FrameResult> frames;
  std::vector<sim::RenderedPair> truth;
  std::vector<Eigen::Isometry3d> poses;
};

/// Camera walking along +x at 0.4 m/s looking along +x, 5 Hz.
Sequence run(const sim::StereoScene& scene, PerceptionSettings ps, int n = 6, double robot_speed = 0.4) {
  const auto r = rig();
  stereo::SgmSettings ms;
  ms.num_disparities = 64;
  Perceiver p(stereo::StereoCalib{r.f, r.cx, r.cy, 0.0, r.baseline_m, 0}, ms, ps);
  Sequence s;
  for (int k = 0; k < n; ++k) {
    const double t = 0.2 * k;
    const Eigen::Isometry3d pose = sim::look_at({-1.0 + robot_speed * t, 0.0, 1.5}, {10.0 + robot_speed * t, 0.0, 1.4});
    s.truth.push_back(sim::render_stereo(scene, r, pose, t, static_cast<std::uint64_t>(k + 1)));
    s.poses.push_back(pose);
    s.frames.push_back(p.push(static_cast<std::int64_t>(std::llround(t * 1e9)), s.truth.back().left,
                              s.truth.back().right, pose, Eigen::Vector3d(robot_speed, 0, 0)));
  }
  return s;
}

sim::StereoScene room() {
  sim::StereoScene s;
  s.room_min = {-6, -6, 0};
  s.room_max = {9, 6, 3};
  s.boxes.push_back({{3.0, 1.5, 0.0}, {3.8, 2.3, 1.0}, Eigen::Vector3d::Zero(), 31});
  return s;
}

TEST(Perceiver, StaticSceneUnderKnownEgoMotionHasNoMovingPixels) {
  const auto s = run(room(), PerceptionSettings{});
  for (std::size_t k = 1; k < s.frames.size(); ++k) {
    EXPECT_LT(s.frames[k].moving_share, 0.01) << "frame " << k;
    EXPECT_LT(s.frames[k].median_abs_residual_m, 0.1) << "frame " << k;
    EXPECT_TRUE(s.frames[k].regions.empty()) << "frame " << k;
  }
}

TEST(Perceiver, TurningCameraInAStaticRoomHasNoMovingRegion) {
  // Turning on the spot at 1 rad/s, 5 Hz: the image moves by about 50 px per frame. The flow
  // starts from the rotation's image motion (PerceptionSettings::flow_rotation_prior).
  const auto r = rig();
  stereo::SgmSettings ms;
  ms.num_disparities = 64;
  const auto moving_shares = [&](bool prior) {
    PerceptionSettings ps;
    ps.flow_rotation_prior = prior;
    Perceiver p(stereo::StereoCalib{r.f, r.cx, r.cy, 0.0, r.baseline_m, 0}, ms, ps);
    std::vector<double> shares;
    std::size_t regions = 0;
    for (int k = 0; k < 5; ++k) {
      const double t = 0.2 * k, a = -0.5 + 1.0 * t;
      const Eigen::Vector3d eye(-1.0, 0.0, 1.5);
      const Eigen::Isometry3d pose =
          sim::look_at(eye, eye + Eigen::Vector3d(10.0 * std::cos(a), 10.0 * std::sin(a), -0.1));
      const auto pair = sim::render_stereo(room(), r, pose, t, static_cast<std::uint64_t>(k + 1));
      const auto f = p.push(static_cast<std::int64_t>(std::llround(t * 1e9)), pair.left, pair.right, pose,
                            Eigen::Vector3d::Zero());
      if (k > 0) shares.push_back(f.moving_share);
      regions += f.regions.size();
    }
    return std::make_pair(*std::max_element(shares.begin(), shares.end()), regions);
  };
  const auto [with_prior, regions] = moving_shares(true);
  EXPECT_LT(with_prior, 0.01);
  EXPECT_EQ(regions, 0u);
  const auto [without, regions_without] = moving_shares(false);
  RecordProperty("worst_moving_share_without_prior", std::to_string(without));
  RecordProperty("regions_without_prior", std::to_string(regions_without));
}

TEST(Perceiver, MovingSphereMaskVelocityAndLorentzRelativeVelocity) {
  sim::StereoScene sc = room();
  sc.spheres.push_back({{4.0, -1.6, 1.2}, 0.5, {0.0, 0.7, 0.0}, 41});  // id 2
  const auto s = run(sc, PerceptionSettings{});
  const Eigen::Vector3d v_true(0.0, 0.7, 0.0);
  int checked = 0;
  std::vector<double> ious, errs;
  for (std::size_t k = 1; k < s.frames.size(); ++k) {
    const auto& f = s.frames[k];
    std::size_t inter = 0, uni = 0;
    for (int v = 0; v < f.moving.rows; ++v) {
      for (int u = 0; u < f.moving.cols; ++u) {
        if (!std::isfinite(f.unexplained_flow.at<cv::Vec3f>(v, u)[0])) continue;
        const bool truly = s.truth[k].object_id.at<std::uint16_t>(v, u) == 2;
        const bool est = f.moving.at<std::uint8_t>(v, u) != 0;
        inter += truly && est;
        uni += truly || est;
      }
    }
    ASSERT_GT(uni, 0u);
    ious.push_back(static_cast<double>(inter) / static_cast<double>(uni));
    EXPECT_GT(ious.back(), 0.6) << "frame " << k;
    ASSERT_EQ(f.regions.size(), 1u) << "frame " << k;
    const Region& r = f.regions[0];
    errs.push_back((r.velocity_w - v_true).norm());
    EXPECT_LT(errs.back(), 0.3) << "frame " << k;
    // The object's extent: its visible surface, not the background it uncovers (radius 0.5 m).
    EXPECT_GT(r.radius_m, 0.25) << "frame " << k;
    EXPECT_LT(r.radius_m, 0.75) << "frame " << k;
    EXPECT_GT(r.object_pixels, r.pixels / 2) << "frame " << k;
    EXPECT_TRUE((r.relative_plain - (r.velocity_w - Eigen::Vector3d(0.4, 0, 0))).norm() < 1e-12);
    // At c = 1 m/s the Lorentz relative velocity is below c and differs from the plain difference.
    EXPECT_LT(r.relative_lorentz.norm(), 1.0);
    EXPECT_GT((r.relative_lorentz - r.relative_plain).norm(), 0.01);
    ++checked;
  }
  EXPECT_EQ(checked, 5);
  std::sort(ious.begin(), ious.end());
  std::sort(errs.begin(), errs.end());
  EXPECT_GE(ious[ious.size() / 2], 0.8);  // the goal, median over the frames
  EXPECT_LT(errs[errs.size() / 2], 0.1);  // m/s
  // At the SI c both agree.
  PerceptionSettings si;
  si.c = 299792458.0;
  const auto s2 = run(sc, si, 3);
  ASSERT_FALSE(s2.frames[2].regions.empty());
  const Region& r = s2.frames[2].regions[0];
  EXPECT_LT((r.relative_lorentz - r.relative_plain).norm(), 1e-9);
}

TEST(Perceiver, SuperluminalRegionIsFlaggedNotSilent) {
  sim::StereoScene sc = room();
  sc.spheres.push_back({{4.0, -1.6, 1.2}, 0.5, {0.0, 0.7, 0.0}, 41});
  PerceptionSettings ps;
  ps.c = 0.5;  // the sphere (0.7 m/s) is faster than this c
  const auto s = run(sc, ps, 3, 0.3);
  ASSERT_FALSE(s.frames[2].regions.empty());
  EXPECT_TRUE(s.frames[2].regions[0].superluminal);
  EXPECT_TRUE(s.frames[2].regions[0].relative_lorentz.hasNaN());
}

TEST(Perceiver, FramesOutOfOrderAreRejected) {
  const auto r = rig();
  Perceiver p(stereo::StereoCalib{r.f, r.cx, r.cy, 0.0, r.baseline_m, 0}, stereo::SgmSettings{}, PerceptionSettings{});
  const auto pose = sim::look_at({0, 0, 1.5}, {5, 0, 1.5});
  const auto rp = sim::render_stereo(room(), r, pose);
  (void)p.push(1000, rp.left, rp.right, pose, Eigen::Vector3d::Zero());
  EXPECT_THROW((void)p.push(1000, rp.left, rp.right, pose, Eigen::Vector3d::Zero()), InvalidArgument);
  PerceptionSettings bad;
  bad.voxel_m = 0;
  EXPECT_THROW(Perceiver(stereo::StereoCalib{r.f, r.cx, r.cy, 0.0, r.baseline_m, 0}, stereo::SgmSettings{}, bad),
               InvalidArgument);
  PerceptionSettings stride;
  stride.flow_patch_stride = 9;  // wider than the 8 px patches
  EXPECT_THROW(stride.validate(), InvalidArgument);
  stride.flow_patch_stride = -1;  // the preset's
  EXPECT_NO_THROW(stride.validate());
}

TEST(MatchAhead, FramesMatchedOnItsThreadPerceiveAsTheOneCallDoes) {
  // A moving sphere: the flow, motion maps and regions all take part. The frames matched ahead
  // on MatchAhead's thread give what push(t, left, right, ...) gives, bit for bit.
  sim::StereoScene sc = room();
  sc.spheres.push_back({{4.0, -1.6, 1.2}, 0.5, {0.0, 0.7, 0.0}, 41});
  const auto r = rig();
  const stereo::StereoCalib calib{r.f, r.cx, r.cy, 0.0, r.baseline_m, 0};
  stereo::SgmSettings ms;
  ms.num_disparities = 64;
  const Sequence direct = run(sc, PerceptionSettings{}, 5);
  Perceiver p(calib, ms, PerceptionSettings{});
  std::size_t k = 0;
  MatchAhead ahead(
      p.matcher(),
      [&, i = std::size_t{0}]() mutable -> std::optional<stereo::PairReader::Pair> {
        if (i == direct.truth.size()) return std::nullopt;
        stereo::PairReader::Pair pair;
        pair.t_ns = std::llround(0.2 * static_cast<double>(i) * 1e9);
        pair.rectified = {direct.truth[i].left, direct.truth[i].right, calib};
        ++i;
        return pair;
      },
      2);
  while (auto item = ahead.next()) {
    ASSERT_LT(k, direct.frames.size());
    ASSERT_TRUE(item->unreadable.empty());
    const FrameResult f = p.push(std::move(item->frame), direct.poses[k], Eigen::Vector3d(0.4, 0, 0));
    const FrameResult& want = direct.frames[k];
    EXPECT_EQ(f.t_ns, want.t_ns);
    EXPECT_EQ(cv::norm(f.depth, want.depth, cv::NORM_INF), 0.0) << "frame " << k;
    EXPECT_EQ(cv::countNonZero(f.moving != want.moving), 0) << "frame " << k;
    EXPECT_EQ(f.moving_share, want.moving_share);
    EXPECT_EQ(f.median_abs_residual_m, want.median_abs_residual_m);
    EXPECT_EQ(f.regions.size(), want.regions.size());
    ++k;
  }
  EXPECT_EQ(k, direct.frames.size());
  EXPECT_GT(direct.frames.back().regions.size(), 0u);  // the case has something to compare
}

TEST(MatchAhead, NamesAnUnreadablePairRethrowsAFailureAndStopsWhenLeftEarly) {
  const auto r = rig();
  const stereo::StereoCalib calib{r.f, r.cx, r.cy, 0.0, r.baseline_m, 0};
  const auto rp = sim::render_stereo(room(), r, sim::look_at({0, 0, 1.5}, {5, 0, 1.5}));
  const auto matcher = [&] { return FrameMatcher(calib, stereo::SgmSettings{}, 20.0); };
  {
    // Pair 1 unreadable, pair 2 fails: pair 0 and the unreadable one arrive, then the failure.
    MatchAhead ahead(
        matcher(),
        [&, i = 0]() mutable -> std::optional<stereo::PairReader::Pair> {
          stereo::PairReader::Pair pair;
          pair.t_ns = ++i;
          if (i == 2) pair.unreadable = "cam0/data/2.png";
          if (i == 3) throw IoError("cannot read 'cam0/data/3.png'");
          if (i == 1) pair.rectified = {rp.left, rp.right, calib};
          return pair;
        },
        4);
    const auto first = ahead.next();
    ASSERT_TRUE(first);
    EXPECT_FALSE(first->frame.depth.empty());
    EXPECT_GT(first->frame.valid_share, 0.5);
    const auto second = ahead.next();
    ASSERT_TRUE(second);
    EXPECT_EQ(second->unreadable, "cam0/data/2.png");
    EXPECT_TRUE(second->frame.depth.empty());
    EXPECT_THROW((void)ahead.next(), IoError);
  }
  {
    // An endless source, left after one frame: the destructor stops the thread (no hang).
    MatchAhead ahead(
        matcher(),
        [&, i = 0]() mutable -> std::optional<stereo::PairReader::Pair> {
          stereo::PairReader::Pair pair;
          pair.t_ns = ++i;
          pair.rectified = {rp.left, rp.right, calib};
          return pair;
        },
        2);
    EXPECT_TRUE(ahead.next());
  }
  // A matched frame without its depth is refused by the Perceiver.
  Perceiver p(calib, stereo::SgmSettings{}, PerceptionSettings{});
  MatchedFrame empty;
  empty.t_ns = 5;
  EXPECT_THROW((void)p.push(empty, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero()), InvalidArgument);
}

TEST(Cloud4D, StaticAndMovingApartAndMemoryBounded) {
  PerceptionSettings ps;
  ps.max_voxels = 3;
  Cloud4D c(ps);
  c.add({0.01, 0.01, 0.01}, 0.0, cv::Vec3b(1, 2, 3), false);
  c.add({0.02, 0.02, 0.02}, 1.0, cv::Vec3b(1, 2, 3), false);  // same voxel: merged
  c.add({0.01, 0.01, 0.01}, 0.1, cv::Vec3b(9, 9, 9), true);   // moving: kept apart
  c.add({0.01, 0.01, 0.01}, 2.0, cv::Vec3b(9, 9, 9), true);   // another zeta bin
  c.add({5.0, 5.0, 5.0}, 2.0, cv::Vec3b(9, 9, 9), false);     // over the bound: dropped
  EXPECT_EQ(c.size(), 3u);
  EXPECT_EQ(c.moving_size(), 2u);
  EXPECT_EQ(c.dropped(), 1u);
  const fs::path d = fresh_dir();
  EXPECT_EQ(c.write_ply(d / "m.ply"), 3u);
  std::ifstream in(d / "m.ply", std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  const auto header_end = all.find("end_header\n");
  ASSERT_NE(header_end, std::string::npos);
  EXPECT_NE(all.find("property float zeta"), std::string::npos);
  EXPECT_NE(all.find("property uchar moving"), std::string::npos);
  EXPECT_EQ(all.size() - header_end - 11, 3u * 20u);  // 4 floats + 4 bytes per point
}

TEST(Cloud4D, BatchAddEqualsPointByPoint) {
  // A frame's worth of points (runs in one voxel, jumps between voxels, static and moving), with
  // the bound reached part way: the batch (which prefetches ahead) gives the same cloud.
  PerceptionSettings ps;
  ps.max_voxels = 500;
  std::vector<Cloud4D::Point> pts;
  for (int i = 0; i < 2000; ++i) {
    const double x = 0.013 * i, y = 0.05 * (i % 37), z = 1.0 + 0.2 * std::sin(0.01 * i);
    pts.push_back({Eigen::Vector3d(x, y, z), cv::Vec3b(static_cast<std::uint8_t>(i % 251), 7, 9), i % 11 == 0});
  }
  Cloud4D one(ps), batch(ps);
  for (const auto& p : pts) one.add(p.p_w, 1.5, p.bgr, p.moving);
  batch.add(pts, 1.5);
  EXPECT_EQ(batch.size(), one.size());
  EXPECT_EQ(batch.moving_size(), one.moving_size());
  EXPECT_EQ(batch.dropped(), one.dropped());
  EXPECT_GT(one.dropped(), 0u);
  const fs::path d = fresh_dir();
  one.write_ply(d / "one.ply");
  batch.write_ply(d / "batch.ply");
  // The same points in a table's own order (each table salts its layout by its address).
  const auto points_of = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string all = ss.str();
    const auto body = all.find("end_header\n") + 11;
    std::vector<std::string> rec;
    for (std::size_t o = body; o + 20 <= all.size(); o += 20) rec.push_back(all.substr(o, 20));
    std::sort(rec.begin(), rec.end());
    return rec;
  };
  const auto a = points_of(d / "one.ply");
  EXPECT_EQ(a.size(), one.size());
  EXPECT_EQ(points_of(d / "batch.ply"), a);
}

}  // namespace
}  // namespace nav4d::test
