/// @file
/// @brief The visual-inertial module: the stereo measurement model against numeric derivatives
/// and its own inverse, the general filter update against the closed-form direct update, the
/// front end on images with a known shift, and the shared EuRoC MH_01 window against its
/// ground truth (skipped without the data).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "nav4d/core/error.hpp"
#include "nav4d/imu/ins_filter.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/spacetime/so3.hpp"
#include "nav4d/vio/stereo_tracker.hpp"
#include "nav4d/vio/vio.hpp"
#include "nav4d/vio/visual_update.hpp"
#include "support/data_dir.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::test {
namespace {

stereo::StereoCalib rig() {
  stereo::StereoCalib c;
  c.f = 435.0;
  c.cx0 = 367.0;
  c.cy = 250.0;
  c.baseline_m = 0.11;
  return c;
}

imu::NavState some_state() {
  imu::NavState x;
  x.p = Eigen::Vector3d(0.4, -1.2, 0.9);
  x.v = Eigen::Vector3d(0.7, 0.2, -0.3);
  x.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 0.9, -0.4).normalized())) *
        Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
  return x;
}

Eigen::Isometry3d body_cam() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(-0.02, 0.07, 0.01);
  return t;
}

TEST(StereoProjection, JacobiansMatchNumericDerivatives) {
  const imu::NavState x = some_state();
  const double dt = 0.004;
  const Eigen::Isometry3d t_bc = body_cam();
  // A point 4 m in front of the camera.
  const Eigen::Matrix3d r_wc = x.q.toRotationMatrix() * t_bc.linear();
  const Eigen::Vector3d p_wc = x.p - x.v * dt + x.q * t_bc.translation();
  const Eigen::Vector3d pw = p_wc + r_wc * Eigen::Vector3d(0.5, -0.3, 4.0);
  const auto p0 = vio::project_stereo(x, dt, t_bc, rig(), pw);
  ASSERT_TRUE(p0);
  EXPECT_NEAR(p0->depth, 4.0, 1e-9);
  EXPECT_NEAR(p0->z.x() - p0->z.z(), 435.0 * 0.11 / 4.0, 1e-9);  // disparity f b / z
  const double h = 1e-6;
  for (int k = 0; k < imu::kStateDim; ++k) {
    imu::ErrorState dx = imu::ErrorState::Zero();
    dx(k) = h;
    const auto pp = vio::project_stereo(imu::boxplus(x, dx), dt, t_bc, rig(), pw);
    dx(k) = -h;
    const auto pm = vio::project_stereo(imu::boxplus(x, dx), dt, t_bc, rig(), pw);
    const Eigen::Vector3d numeric = (pp->z - pm->z) / (2 * h);
    EXPECT_LT((numeric - p0->h_state.col(k)).norm(), 1e-4 * (1.0 + numeric.norm())) << "state column " << k;
  }
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(k) = h;
    const Eigen::Vector3d numeric =
        (vio::project_stereo(x, dt, t_bc, rig(), pw + d)->z - vio::project_stereo(x, dt, t_bc, rig(), pw - d)->z) /
        (2 * h);
    EXPECT_LT((numeric - p0->h_point.col(k)).norm(), 1e-4 * (1.0 + numeric.norm())) << "point column " << k;
  }
  // Behind the camera: no projection.
  EXPECT_FALSE(vio::project_stereo(x, dt, t_bc, rig(), p_wc - r_wc * Eigen::Vector3d(0, 0, 1)));
}

TEST(StereoProjection, TheFramesTimeMovesTheBodyAlongItsVelocityAndRateAndTheJacobiansHold) {
  const imu::NavState x = some_state();
  const double dt = -0.03;  // the frame 30 ms after the state (an estimated camera offset)
  const Eigen::Vector3d omega(0.4, -0.9, 0.6);
  const Eigen::Isometry3d t_bc = body_cam();
  const Eigen::Vector3d pw = x.p + x.q * (t_bc * Eigen::Vector3d(0.3, 0.2, 3.5));
  const auto p0 = vio::project_stereo(x, dt, t_bc, rig(), pw, omega);
  ASSERT_TRUE(p0);
  // The same as the body moved there explicitly, projected without a time offset.
  imu::NavState moved = x;
  moved.p = x.p - x.v * dt;
  moved.q = (x.q * spacetime::exp_so3(-omega * dt)).normalized();
  const auto p1 = vio::project_stereo(moved, 0.0, t_bc, rig(), pw);
  ASSERT_TRUE(p1);
  EXPECT_LT((p0->z - p1->z).norm(), 1e-9);
  EXPECT_GT((p0->z - vio::project_stereo(x, dt, t_bc, rig(), pw)->z).norm(), 1.0);  // the rate matters
  const double h = 1e-6;
  for (int k = 0; k < imu::kStateDim; ++k) {
    imu::ErrorState dx = imu::ErrorState::Zero();
    dx(k) = h;
    const auto pp = vio::project_stereo(imu::boxplus(x, dx), dt, t_bc, rig(), pw, omega);
    dx(k) = -h;
    const auto pm = vio::project_stereo(imu::boxplus(x, dx), dt, t_bc, rig(), pw, omega);
    const Eigen::Vector3d numeric = (pp->z - pm->z) / (2 * h);
    EXPECT_LT((numeric - p0->h_state.col(k)).norm(), 1e-4 * (1.0 + numeric.norm())) << "state column " << k;
  }
}

TEST(StereoProjection, TriangulationInvertsProjectionAndItsCovarianceMatchesMonteCarlo) {
  const auto c = rig();
  const Eigen::Vector3d pc(-0.8, 0.4, 6.0);
  const double ul = c.f * pc.x() / pc.z() + c.cx0, v = c.f * pc.y() / pc.z() + c.cy,
               ur = c.f * (pc.x() - c.baseline_m) / pc.z() + c.cx0;
  const auto t = vio::triangulate(c, ul, v, ur, 0.5);
  ASSERT_TRUE(t);
  EXPECT_LT((t->p_cam - pc).norm(), 1e-9);
  EXPECT_FALSE(vio::triangulate(c, ul, v, ul + 1.0, 0.5));  // negative disparity
  // First-order covariance against samples of 0.5 px noise (depth sigma about z^2 / (f b) * 0.7).
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.5);
  Eigen::Matrix3d emp = Eigen::Matrix3d::Zero();
  const int samples = 20000;
  for (int i = 0; i < samples; ++i) {
    const auto s = vio::triangulate(c, ul + n(rng), v + n(rng), ur + n(rng), 0.5);
    const Eigen::Vector3d d = s->p_cam - pc;
    emp += d * d.transpose() / samples;
  }
  EXPECT_NEAR(std::sqrt(emp(2, 2)), std::sqrt(t->cov(2, 2)), 0.1 * std::sqrt(t->cov(2, 2)));
  EXPECT_NEAR(std::sqrt(emp(0, 0)), std::sqrt(t->cov(0, 0)), 0.1 * std::sqrt(t->cov(0, 0)));
}

TEST(InsFilterUpdate, GeneralUpdateEqualsTheDirectZeroVelocityUpdate) {
  imu::InsSettings s;
  imu::InsFilter a(s), b(s);
  imu::NavState x = some_state();
  a.initialize(x);
  b.initialize(x);
  // Correlated covariance, as after some propagation.
  imu::StateCov p = imu::StateCov::Identity() * 0.01;
  for (int i = 0; i < imu::kStateDim; ++i) {
    for (int j = 0; j < imu::kStateDim; ++j) p(i, j) += 0.002 * std::cos(i + 2.0 * j) * std::cos(j + 2.0 * i);
  }
  p = p * p.transpose();
  a.set_covariance(p);
  b.set_covariance(p);
  ASSERT_TRUE(a.update_zero_velocity(true));
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(3, imu::kStateDim);
  h.block<3, 3>(0, 3).setIdentity();
  const double r = s.zupt_sigma_mps * s.zupt_sigma_mps;
  ASSERT_TRUE(b.update(-x.v, h, Eigen::Matrix3d::Identity() * r));
  EXPECT_LT((a.state().v - b.state().v).norm(), 1e-12);
  EXPECT_LT((a.state().p - b.state().p).norm(), 1e-12);
  EXPECT_LT((a.covariance() - b.covariance()).cwiseAbs().maxCoeff(), 1e-12);
  // The information form gives the same posterior.
  imu::InsFilter c(s);
  c.initialize(x);
  c.set_covariance(p);
  const Eigen::MatrixXd r_inv = Eigen::Matrix3d::Identity() / r;
  ASSERT_TRUE(c.update_information(h.transpose() * r_inv * h, h.transpose() * r_inv * (-x.v)));
  EXPECT_LT((a.state().v - c.state().v).norm(), 1e-9);
  EXPECT_LT((a.state().q.coeffs() - c.state().q.coeffs()).norm(), 1e-9);
  EXPECT_LT((a.covariance() - c.covariance()).cwiseAbs().maxCoeff(), 1e-9);
  // A gate rejects a wild innovation; mismatched sizes are an error naming them.
  EXPECT_FALSE(b.update(Eigen::Vector3d(1e3, 0, 0), h, Eigen::Matrix3d::Identity() * r, 16.0));
  EXPECT_THROW(b.update(Eigen::Vector2d(0, 0), h, Eigen::Matrix3d::Identity()), InvalidArgument);
}

cv::Mat texture(int w, int h, unsigned seed) {
  cv::Mat noise(h / 4, w / 4, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::Mat img;
  cv::resize(noise, img, cv::Size(w, h), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8);
  return img;
}

cv::Mat shifted(const cv::Mat& img, double dx, double dy) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(img, out, m, img.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

TEST(StereoTracker, FindsTheKnownDisparityAndFollowsAKnownShift) {
  const cv::Mat left = texture(640, 400, 3);
  const cv::Mat right = shifted(left, -12.0, 0.0);  // every point 12 px to the left: disparity 12
  vio::StereoTracker tr(rig());
  const auto f0 = tr.track(0, left, right);
  EXPECT_GE(f0.stats.added, 100U);
  EXPECT_GE(f0.stats.stereo, 0.8 * static_cast<double>(f0.stats.tracks));
  for (const auto& f : f0.features) {
    if (f.right_u && f.left.x() > 30) {
      EXPECT_NEAR(f.left.x() - *f.right_u, 12.0, 0.2) << f.id;
    }
  }
  const auto f1 = tr.track(50'000'000, shifted(left, 3.0, -2.0), shifted(right, 3.0, -2.0));
  EXPECT_GE(f1.stats.tracked, 0.8 * static_cast<double>(f0.stats.tracks));
  std::size_t checked = 0;
  for (const auto& f : f1.features) {
    for (const auto& g : f0.features) {
      if (g.id != f.id) continue;
      EXPECT_NEAR(f.left.x() - g.left.x(), 3.0, 0.2);
      EXPECT_NEAR(f.left.y() - g.left.y(), -2.0, 0.2);
      EXPECT_EQ(f.age, 1);
      ++checked;
    }
  }
  EXPECT_GE(checked, 80U);
  EXPECT_THROW(tr.track(1, left, cv::Mat(10, 10, CV_8UC1)), InvalidArgument);
}

/// A simulated never-stopping motion with its rendered camera, through `nav4d run`'s library call.
nlohmann::json run_motion(sim::MotionKind kind, std::uint64_t seed, double duration, bool vision) {
  jobs::RunOptions o;
  sim::MotionSettings m;
  m.kind = kind;
  m.seed = seed;
  m.duration_s = duration;
  o.default_motion = m;
  o.vision = vision;
  o.out_dir = fresh_dir();
  o.settings.c = 299792458.0;
  o.report = false;
  return runfolder::to_json(jobs::run(o).summary);
}

TEST(SimulatedVio, HandheldAndDroneMotionsStayWithinTheIssuesBoundsWhereTheImuAloneDrifts) {
  for (auto kind : {sim::MotionKind::kHandheld, sim::MotionKind::kDrone}) {
    SCOPED_TRACE(sim::to_string(kind));
    const auto s = run_motion(kind, 11, 15.0, true);
    ASSERT_TRUE(s.contains("vio"));
    EXPECT_THAT(s["vio"]["initialisation"].get<std::string>(), ::testing::HasSubstr("visual-inertial start"));
    EXPECT_GE(s["vio"]["frames_used"].get<int>(), 280);  // of 299
    const auto& a = s["accuracy"];
    EXPECT_LT(a["ate_percent_of_distance"].get<double>(), 0.5);
    EXPECT_LT(a["ate_posyaw_percent_of_distance"].get<double>(), 1.0);
    EXPECT_LT(a["orientation_deg"]["inclination_rmse"].get<double>(), 0.5);
    EXPECT_LT(a["rpe_percent_by_distance"]["5m"]["median"].get<double>(), 2.0);
  }
  // The same motion without the cameras, from the same moving start: the IMU alone is far off.
  const auto imu_only = run_motion(sim::MotionKind::kHandheld, 11, 15.0, false);
  EXPECT_GT(imu_only["accuracy"]["ate_percent_of_distance"].get<double>(), 5.0);
}

TEST(SimulatedVio, ABlackoutFallsBackToTheImuFlagsItAndRecoversWhenCornersReturn) {
  sim::MotionSettings m;
  m.seed = 5;
  m.duration_s = 12.0;
  const imu::Recording rec = sim::simulate_motion(m);
  stereo::StereoSequence seq = sim::motion_stereo_sequence(rec, m);
  // Frames 100-109 (0.5 s, from t = 5.05 s) black, as a covered lens or a dark corridor.
  const auto render = seq.read;
  seq.read = [render](std::size_t k) {
    stereo::StereoPair p = render(k);
    if (k >= 100 && k < 110) {
      p.left.setTo(0);
      p.right.setTo(0);
    }
    return p;
  };
  imu::PositionerSettings ps;
  ps.c = 299792458.0;
  const auto r = vio::run_visual_inertial(rec, seq, ps, vio::VioSettings{});
  std::size_t lost = 0, after = 0;
  const std::int64_t t_dark_end = seq.stamps_ns[109];
  for (const auto& p : r.trajectory.poses) {
    lost += (p.flags & imu::kFlagVisionLost) ? 1U : 0U;
    if (p.t_ns > t_dark_end + 200'000'000) after += (p.flags & imu::kFlagVision) ? 1U : 0U;
  }
  EXPECT_GE(lost, 10U);    // every dark frame says so
  EXPECT_GE(after, 100U);  // and the cameras hold it again afterwards (of about 128 frames)
  EXPECT_EQ(r.stats.anchors, 2U);
  StampedTrajectory gt;
  for (const auto& g : rec.truth) gt.push_back({g.t_ns, g.p_world, g.q_world_body});
  const auto e = eval::evaluate(gt, io::to_stamped(r.trajectory.poses), eval::Alignment::kSe3, 1.0, 0.003);
  EXPECT_LT(e.ate_percent_of_distance(), 1.0);  // no divergence across the gap
  double vmax = 0;
  for (const auto& p : r.trajectory.poses) vmax = std::max(vmax, p.speed);
  EXPECT_LT(vmax, 2.0);
}

/// The shared MH_01 window and its cam0 ground truth; the tests skip without them.
class RealEurocVio : public ::testing::Test {
 protected:
  void SetUp() override {
    NAV4D_REQUIRE_DATASET(root_);
    NAV4D_REQUIRE_DATASET(gt_);
  }
  /// `nav4d run` on it scored against the ground truth, without pictures or perception.
  [[nodiscard]] jobs::RunOptions options() const {
    jobs::RunOptions o;
    o.recording = root_;
    o.out_dir = fresh_dir();
    o.settings.c = 299792458.0;
    o.report = false;
    o.perception = false;
    o.groundtruth = gt_;
    o.groundtruth_frame = io::GroundTruthFrame::kCam0;
    return o;
  }
  const std::filesystem::path root_ = dataset("euroc-mh-01-motion/MachineHall01_reduced");
  const std::filesystem::path gt_ = dataset("euroc-mh-01-motion/evaluation/Ground_truth/EuRoC_left_cam/MH01_GT.txt");
};

TEST_F(RealEurocVio, Mh01WindowHoldsTheTrajectoryFromAMovingStart) {
  const auto r = jobs::run(options());
  const auto s = runfolder::to_json(r.summary);
  ASSERT_TRUE(s.contains("vio"));
  EXPECT_GE(s["vio"]["frames_used"].get<int>(), 110);
  ASSERT_TRUE(r.landmarks_ply && std::filesystem::exists(*r.landmarks_ply));
  EXPECT_GT(vio::read_landmark_positions(*r.landmarks_ply).size(), 100u);
  const double gt_len = s["accuracy"]["gt_length_m"].get<double>();
  EXPECT_NEAR(gt_len, 3.04, 0.05);
  // The issue's bounds: ATE (SE(3)) <= 1 % of the path, roll and pitch within 1 deg.
  EXPECT_LT(s["accuracy"]["ate_percent_of_distance"].get<double>(), 1.0);
  EXPECT_LT(s["accuracy"]["orientation_deg"]["inclination_rmse"].get<double>(), 1.0);
  EXPECT_LT(s["top_speed_mps"].get<double>(), 1.5);  // the hand-carried rig, never diverging
}

TEST_F(RealEurocVio, Mh01GivenAWrongCameraOffsetFindsTheRightOneOnline) {
  // EuRoC's cameras and IMU are hardware-synchronised (offset about 0): told 25 ms, the run
  // must find its way back.
  jobs::RunOptions o = options();
  o.camera_time_offset_s = 0.025;
  const auto wrong = runfolder::to_json(jobs::run(o).summary);
  o.vio.estimate_time_offset = true;
  o.out_dir = fresh_dir();
  const auto s = runfolder::to_json(jobs::run(o).summary);
  EXPECT_NEAR(s["vio"]["camera_time_offset_s"].get<double>(), 0.0, 0.002);
  EXPECT_LT(s["accuracy"]["ate_percent_of_distance"].get<double>(), 0.4);
  EXPECT_GT(wrong["accuracy"]["ate_percent_of_distance"].get<double>(),
            2 * s["accuracy"]["ate_percent_of_distance"].get<double>());
}

TEST_F(RealEurocVio, Mh01WarmStartedFromTheGroundTruthDriftsAsTheColdStartDoes) {
  jobs::RunOptions o = options();
  o.vio.warm_start = true;
  const auto s = runfolder::to_json(jobs::run(o).summary);
  EXPECT_THAT(s["vio"]["initialisation"].get<std::string>(), ::testing::HasSubstr("warm start from the ground truth"));
  const auto& a = s["accuracy"];
  EXPECT_LT(a["ate_percent_of_distance"].get<double>(), 1.0);
  // Started in the ground truth's own world: even the unaligned heading holds.
  EXPECT_LT(a["orientation_deg"]["heading_rmse"].get<double>(), 2.0);
  // Without a ground truth there is nothing to start from.
  o.groundtruth.reset();
  o.out_dir = fresh_dir();
  EXPECT_THROW((void)jobs::run(o), InvalidArgument);
}

TEST(VioTruthState, InterpolatesThePoseAndDifferencesTheVelocity) {
  std::vector<imu::TruthSample> truth;
  for (int k = 0; k <= 20; ++k) {
    imu::TruthSample g;
    g.t_ns = std::int64_t{k} * 50'000'000;
    const double t = static_cast<double>(g.t_ns) * 1e-9;
    g.p_world = Eigen::Vector3d(2.0 * t, -1.0 * t, 0.5);
    g.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d::UnitZ()));
    truth.push_back(g);
  }
  const imu::NavState x = vio::truth_state_at(truth, 312'000'000);
  EXPECT_LT((x.p - Eigen::Vector3d(0.624, -0.312, 0.5)).norm(), 1e-12);
  EXPECT_LT((x.v - Eigen::Vector3d(2.0, -1.0, 0.0)).norm(), 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(x.q).angle(), 0.3 * 0.312, 1e-9);
  EXPECT_THROW((void)vio::truth_state_at(truth, 2'000'000'000), InvalidArgument);
}

TEST(Landmarks, PlyRoundTripsItsPositionsAndABadFileNamesLineAndField) {
  const auto d = fresh_dir();
  std::vector<vio::Landmark> lms(3);
  for (std::size_t i = 0; i < lms.size(); ++i) {
    lms[i].id = i;
    lms[i].p_world = Eigen::Vector3d(1.5 * static_cast<double>(i), -2.25, 0.125 + static_cast<double>(i));
  }
  imu::PositionerSettings ps;  // ENU world: written as they are
  vio::write_landmarks_ply(d / "l.ply", lms, ps, 0);
  const auto back = vio::read_landmark_positions(d / "l.ply");
  ASSERT_EQ(back.size(), lms.size());
  for (std::size_t i = 0; i < lms.size(); ++i) EXPECT_LT((back[i] - lms[i].p_world).norm(), 1e-9);
  write_text(d / "short.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nend_header\n1 2 3\n");
  EXPECT_THAT([&] { (void)vio::read_landmark_positions(d / "short.ply"); },
              ::testing::ThrowsMessage<ParseError>(::testing::HasSubstr("announces 2 vertices, the file has 1")));
  write_text(d / "nan.ply", "ply\nformat ascii 1.0\nelement vertex 1\nend_header\n1 nan 3\n");
  EXPECT_THAT([&] { (void)vio::read_landmark_positions(d / "nan.ply"); },
              ::testing::Throws<ParseError>(::testing::Property(&ParseError::field, "y")));
  // fuzz_landmarks_ply: a header announcing 10^8 vertices in a file of a few bytes reserved
  // 2.4 GB before finding out (an out-of-memory finding); now the file's size bounds it.
  write_text(d / "huge.ply", "ply\nformat ascii 1.0\nelement vertex 99999999\nend_header\n1 2 3\n");
  EXPECT_THAT(
      [&] { (void)vio::read_landmark_positions(d / "huge.ply"); },
      ::testing::ThrowsMessage<ParseError>(::testing::HasSubstr("announces 99999999 vertices, the file has 1")));
  write_text(d / "bin.ply", "ply\nformat binary_little_endian 1.0\n");
  EXPECT_THROW((void)vio::read_landmark_positions(d / "bin.ply"), ParseError);
}

}  // namespace
}  // namespace nav4d::test
