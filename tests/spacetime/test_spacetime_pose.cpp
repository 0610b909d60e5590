/// @file
/// @brief 10-DoF pose (Eq. 3): matrix round trip, group laws, action, SE(3) part.
#include "nav4d/spacetime/spacetime_pose.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "nav4d/core/error.hpp"

namespace nav4d::spacetime {
namespace {

std::vector<SpacetimePose> pose_samples() {
  std::vector<SpacetimePose> out = {SpacetimePose()};
  std::mt19937 rng{1234};
  std::uniform_real_distribution<double> ang(-1.2, 1.2);
  std::uniform_real_distribution<double> tr(-5.0, 5.0);
  for (int i = 0; i < 8; ++i) {
    out.emplace_back(FourVector(tr(rng), tr(rng), tr(rng), tr(rng)),
                     Angles6{ang(rng), ang(rng), ang(rng), ang(rng), ang(rng), ang(rng)});
  }
  out.emplace_back(FourVector(0, 1e-8, 0, 0), Angles6{1e-8, 0, 0, 0, 0, 1e-8});
  return out;
}

TEST(SpacetimePose, MatrixRoundTrip) {
  for (const auto& p : pose_samples()) {
    const SpacetimePose q = SpacetimePose::from_matrix(p.matrix());
    EXPECT_LT((q.matrix() - p.matrix()).norm(), 1e-12);
    const Angles6 a = p.angles();
    const SpacetimePose r(p.translation(), a);
    EXPECT_LT((r.matrix() - p.matrix()).norm(), 1e-12);
  }
}

TEST(SpacetimePose, GroupLaws) {
  const auto samples = pose_samples();
  const FourVector chi(1.0, -2.0, 0.5, 3.0);
  for (const auto& a : samples) {
    EXPECT_LT(((a * a.inverse()).matrix() - Matrix5d::Identity()).norm(), 1e-12);
    EXPECT_LT((a.inverse().inverse().matrix() - a.matrix()).norm(), 1e-12);
    for (const auto& b : samples) {
      EXPECT_LT(((a * b).matrix() - a.matrix() * b.matrix()).norm(), 1e-11);
      EXPECT_LT(((a * b).act(chi) - a.act(b.act(chi))).norm(), 1e-11);
    }
  }
}

TEST(SpacetimePose, ActPreservesEuclideanDistances) {
  const FourVector p(1, 2, 3, 4);
  const FourVector q(-1, 0, 5, 2);
  for (const auto& a : pose_samples()) {
    EXPECT_NEAR((a.act(p) - a.act(q)).norm(), (p - q).norm(), 1e-12);
  }
}

TEST(SpacetimePose, Se3PartIsSpatialRotationAndTranslation) {
  const SpacetimePose p(FourVector(9, 1, 2, 3), Angles6{0.4, -0.3, 0.2, 0.1, 0.05, -0.02});
  const Eigen::Isometry3d iso = p.se3();
  EXPECT_LT((iso.linear() - spatial_rotation(0.4, -0.3, 0.2)).norm(), 1e-12);
  EXPECT_EQ(iso.translation(), Eigen::Vector3d(1, 2, 3));
  // Without temporal angles the 4x4 rotation is diag(1, R3).
  const SpacetimePose s(FourVector(0, 1, 2, 3), Angles6{0.4, -0.3, 0.2, 0, 0, 0});
  EXPECT_LT((s.rotation().bottomRightCorner<3, 3>() - iso.linear()).norm(), 1e-12);
}

TEST(SpacetimePose, RejectsBadMatrices) {
  Matrix5d m = Matrix5d::Identity();
  m(4, 0) = 1.0;
  EXPECT_THAT([&] { (void)SpacetimePose::from_matrix(m); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("last row")));
  Matrix5d lit = homogeneous_translation4(FourVector(1, 2, 3, 4));
  // Eq. (7) literal has det -1 in its 4x4 block: it is not a pose.
  EXPECT_THROW((void)SpacetimePose::from_matrix(lit), InvalidArgument);
  EXPECT_THROW(SpacetimePose(FourVector(std::nan(""), 0, 0, 0), Angles6{}), InvalidArgument);
}

}  // namespace
}  // namespace nav4d::spacetime
