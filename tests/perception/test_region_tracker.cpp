/// @file
/// @brief The region tracker (private to the perception module): two regions associated over
/// frames by their predictions from the last waypoint and velocity, the gate, new tracks and the
/// tracks' waypoints, velocities and radii.
#include <gtest/gtest.h>

#include <vector>

#include "perception/region_tracker.hpp"

namespace nav4d::test {
namespace {

using perception::Region;
using perception::detail::RegionTracker;

Region region_at(const Eigen::Vector3d& c, const Eigen::Vector3d& v, double radius) {
  Region r;
  r.centroid_w = c;
  r.velocity_w = v;
  r.radius_m = radius;
  return r;
}

TEST(RegionTracker, TwoRegionsKeepTheirTracksOverFramesAndOrder) {
  RegionTracker tracker(0.75);
  // Two objects 1 m apart moving at 2 m/s towards each other's side along x (they cross);
  // frames 0.25 s apart: each moves 0.5 m per frame.
  const Eigen::Vector3d va(2.0, 0.0, 0.0), vb(-2.0, 0.0, 0.0);
  Eigen::Vector3d a(0.0, 0.0, 1.0), b(1.0, 0.5, 1.0);
  std::vector<Region> f0{region_at(a, va, 0.2), region_at(b, vb, 0.3)};
  tracker.associate(f0, 0.0);
  ASSERT_EQ(f0[0].track, 0);
  ASSERT_EQ(f0[1].track, 1);
  for (int k = 1; k <= 3; ++k) {
    a += 0.25 * va;
    b += 0.25 * vb;
    // The regions of a frame come in any order: listed b first on odd frames.
    std::vector<Region> f = k % 2 ? std::vector<Region>{region_at(b, vb, 0.25), region_at(a, va, 0.1)}
                                  : std::vector<Region>{region_at(a, va, 0.1), region_at(b, vb, 0.25)};
    tracker.associate(f, 0.25 * k);
    const Region& ra = k % 2 ? f[1] : f[0];
    const Region& rb = k % 2 ? f[0] : f[1];
    EXPECT_EQ(ra.track, 0) << "frame " << k;
    EXPECT_EQ(rb.track, 1) << "frame " << k;
  }
  const auto& tracks = tracker.tracks();
  ASSERT_EQ(tracks.size(), 2U);
  EXPECT_EQ(tracks[0].id, 0);
  EXPECT_EQ(tracks[1].id, 1);
  ASSERT_EQ(tracks[0].waypoints.size(), 4U);
  EXPECT_DOUBLE_EQ(tracks[0].waypoints.back()(0), 0.75);
  EXPECT_TRUE(tracks[0].waypoints.back().tail<3>().isApprox(a));
  EXPECT_TRUE(tracks[1].waypoints.back().tail<3>().isApprox(b));
  EXPECT_TRUE(tracks[0].last_velocity.isApprox(va));
  EXPECT_TRUE(tracks[1].last_velocity.isApprox(vb));
  // The velocity between the first and last waypoints is the regions' velocity.
  const Eigen::Vector4d span = tracks[1].waypoints.back() - tracks[1].waypoints.front();
  EXPECT_TRUE((span.tail<3>() / span(0)).isApprox(vb));
  // The largest radius of the track's regions.
  EXPECT_DOUBLE_EQ(tracks[0].radius_m, 0.2);
  EXPECT_DOUBLE_EQ(tracks[1].radius_m, 0.3);
}

TEST(RegionTracker, ThePredictionNotTheLastWaypointIsGated) {
  RegionTracker tracker(0.75);
  std::vector<Region> f0{region_at(Eigen::Vector3d::Zero(), Eigen::Vector3d(4.0, 0.0, 0.0), 0.1)};
  tracker.associate(f0, 0.0);
  // 1 m on after 0.25 s: beyond the gate from the waypoint, on the prediction.
  std::vector<Region> f1{region_at(Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d(4.0, 0.0, 0.0), 0.1)};
  tracker.associate(f1, 0.25);
  EXPECT_EQ(f1[0].track, 0);
  // A region at rest where the track was: 1 m from the prediction, a new track.
  std::vector<Region> f2{region_at(Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d::Zero(), 0.1)};
  tracker.associate(f2, 0.5);
  EXPECT_EQ(f2[0].track, 1);
  EXPECT_EQ(tracker.tracks().size(), 2U);
}

TEST(RegionTracker, OneTrackTakesOneRegionPerFrame) {
  RegionTracker tracker(0.75);
  std::vector<Region> f0{region_at(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.1)};
  tracker.associate(f0, 0.0);
  // Two regions near the one track: the first listed joins it, the second starts a track.
  std::vector<Region> f1{region_at(Eigen::Vector3d(0.1, 0.0, 0.0), Eigen::Vector3d::Zero(), 0.1),
                         region_at(Eigen::Vector3d(-0.1, 0.0, 0.0), Eigen::Vector3d::Zero(), 0.1)};
  tracker.associate(f1, 0.1);
  EXPECT_EQ(f1[0].track, 0);
  EXPECT_EQ(f1[1].track, 1);
  EXPECT_EQ(tracker.tracks()[0].waypoints.size(), 2U);
  EXPECT_EQ(tracker.tracks()[1].waypoints.size(), 1U);
}

}  // namespace
}  // namespace nav4d::test
