/// @file
/// @brief Stereo module: file formats round trip, metrics against hand counts, the matcher
/// against exact truth (rendered pairs, a pure shift), rectification of a known rig, real
/// Middlebury and EuRoC data against thresholds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "nav4d/core/error.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/sim/stereo_scene.hpp"
#include "nav4d/stereo/rectification.hpp"
#include "nav4d/stereo/sgm_matcher.hpp"
#include "nav4d/stereo/stereo_io.hpp"
#include "nav4d/stereo/stereo_metrics.hpp"
#include "sgm_reference.hpp"
#include "support/data_dir.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::test {
namespace {

namespace fs = std::filesystem;
using namespace nav4d::stereo;
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(Pfm, RoundTripKeepsValuesAndInfinity) {
  const fs::path d = fresh_dir();
  cv::Mat m(7, 5, CV_32F);
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x) m.at<float>(y, x) = static_cast<float>(y * 10 + x) + 0.25f;
  }
  m.at<float>(2, 3) = kInf;
  write_pfm(d / "a.pfm", m);
  const cv::Mat r = read_pfm(d / "a.pfm");
  ASSERT_EQ(r.size(), m.size());
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x) EXPECT_EQ(r.at<float>(y, x), m.at<float>(y, x)) << y << "," << x;
  }
}

// Issue 24, item 6: previews of images narrower than the colour bar's margins (an OpenCV ROI
// assertion up to 129 px wide), down to one pixel.
TEST(Preview, NarrowImagesGetABarWithinThem) {
  const fs::path d = fresh_dir();
  for (const int w : {1, 7, 60, 129, 130, 400}) {
    cv::Mat values(20, w, CV_32F);
    for (int x = 0; x < w; ++x) values.col(x).setTo(static_cast<float>(x));
    const fs::path f = d / ("preview" + std::to_string(w) + ".png");
    ASSERT_NO_THROW(stereo::write_preview(f, values, 0.0, std::max(1.0, w - 1.0), "px")) << w;
    const cv::Mat back = cv::imread(f.string(), cv::IMREAD_COLOR);
    EXPECT_EQ(back.cols, w);
    EXPECT_EQ(back.rows, 20 + 40);  // the image and the bar below it
  }
}

TEST(Pfm, TruncatedFileIsAnError) {
  const fs::path d = fresh_dir();
  write_text(d / "t.pfm", "Pf\n5 7\n-1.0\nabc");
  EXPECT_THROW((void)read_pfm(d / "t.pfm"), Error);
}

TEST(MiddleburyCalib, IrregularWhitespaceParsesAndGivesMetricDepth) {
  const fs::path d = fresh_dir();
  write_text(d / "calib.txt",
             "cam0=[1000.5 0 300; 0 1000.5 200; 0 0 1]\ncam1=[1000.5 0 310;0 1000.5 200;0 0 1]\n"
             "doffs=10\nbaseline=  200.0\nwidth=640\nheight=480\nndisp=  96 \nvmin=1\nvmax=90\n");
  const StereoCalib c = read_middlebury_calib(d / "calib.txt");
  EXPECT_DOUBLE_EQ(c.f, 1000.5);
  EXPECT_DOUBLE_EQ(c.cx0, 300.0);
  EXPECT_DOUBLE_EQ(c.doffs, 10.0);
  EXPECT_DOUBLE_EQ(c.baseline_m, 0.2);
  EXPECT_EQ(c.ndisp, 96);
  EXPECT_NEAR(c.depth_of(90.0), 0.2 * 1000.5 / 100.0, 1e-12);
}

TEST(MiddleburyCalib, MissingBaselineNamesFileAndKey) {
  const fs::path d = fresh_dir();
  write_text(d / "calib.txt", "cam0=[1 0 0; 0 1 0; 0 0 1]\ndoffs=0\n");
  try {
    (void)read_middlebury_calib(d / "calib.txt");
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("calib.txt"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("baseline"));
  }
}

TEST(SimStereo, RenderingDoesNotDependOnTheThreads) {
  // The image noise comes from one generator per row: the same pair on one thread as on many
  // (the rows' split among threads varies from run to run).
  const sim::StereoRigModel rig = sim::StereoRigModel{}.resized(160, 120);
  EXPECT_DOUBLE_EQ(rig.f, 105.0);
  EXPECT_DOUBLE_EQ(rig.cx, 79.5);
  const auto pose = sim::look_at({-2.0, -0.3, 1.4}, {3.0, 0.3, 0.9});
  const auto many = sim::render_stereo(sim::StereoScene::default_scene(), rig, pose, 0.0, 7);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const auto one = sim::render_stereo(sim::StereoScene::default_scene(), rig, pose, 0.0, 7);
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::norm(many.left, one.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(many.right, one.right, cv::NORM_INF), 0.0);
  const auto other_seed = sim::render_stereo(sim::StereoScene::default_scene(), rig, pose, 0.0, 8);
  EXPECT_GT(cv::norm(many.left, other_seed.left, cv::NORM_INF), 0.0);
}

TEST(Metrics, CountsMatchAHandComputedExample) {
  cv::Mat gt(1, 10, CV_32F, cv::Scalar(10.0f));
  cv::Mat est = gt.clone();
  est.at<float>(0, 0) = 10.4f;  // good at 0.5
  est.at<float>(0, 1) = 10.7f;  // bad-0.5 only
  est.at<float>(0, 2) = 11.5f;  // bad-0.5, bad-1
  est.at<float>(0, 3) = 13.0f;  // bad-0.5, 1, 2
  est.at<float>(0, 4) = 15.0f;  // bad at every threshold
  est.at<float>(0, 5) = kInf;   // invalid: bad everywhere
  gt.at<float>(0, 9) = kInf;    // not evaluated
  const StereoMetrics m = evaluate_disparity(est, gt);
  EXPECT_EQ(m.evaluated, 9u);
  EXPECT_NEAR(m.bad05, 100.0 * 5 / 9, 1e-9);
  EXPECT_NEAR(m.bad1, 100.0 * 4 / 9, 1e-9);
  EXPECT_NEAR(m.bad2, 100.0 * 3 / 9, 1e-9);
  EXPECT_NEAR(m.bad4, 100.0 * 2 / 9, 1e-9);
  EXPECT_NEAR(m.invalid, 100.0 / 9, 1e-9);
  EXPECT_NEAR(m.density, 100.0 * 8 / 9, 1e-9);
  EXPECT_NEAR(m.avg_err, (0.4 + 0.7 + 1.5 + 3.0 + 5.0) / 8, 1e-5);
}

TEST(Matcher, PureShiftOfRandomTextureGivesTheShift) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> u(0, 255);
  cv::Mat base(120, 200, CV_8U);
  for (int y = 0; y < base.rows; ++y) {
    for (int x = 0; x < base.cols; ++x) base.at<uchar>(y, x) = static_cast<uchar>(u(rng));
  }
  cv::GaussianBlur(base, base, cv::Size(3, 3), 0.8);
  const int shift = 7;
  // A scene point at left column x appears at right column x - shift.
  const cv::Mat left = base(cv::Rect(0, 0, 180, 120)).clone();
  const cv::Mat right = base(cv::Rect(shift, 0, 180, 120)).clone();
  SgmSettings s;
  s.num_disparities = 32;
  SgmMatcher m(s);
  const auto r = m.match(left, right);
  int good = 0, total = 0;
  for (int y = 5; y < 115; ++y) {
    for (int x = 40; x < 175; ++x) {
      ++total;
      if (std::abs(r.disparity.at<float>(y, x) - static_cast<float>(shift)) < 0.25f) ++good;
    }
  }
  EXPECT_GT(static_cast<double>(good) / total, 0.98);
}

TEST(Matcher, RenderedPairMatchesExactDepth) {
  const auto scene = sim::StereoScene::default_scene();
  sim::StereoRigModel rig = sim::StereoRigModel{}.resized(320, 240);  // f = 210 px
  rig.baseline_m = 0.2;
  const auto rp = sim::render_stereo(scene, rig, sim::look_at({-2.0, -0.3, 1.4}, {3.0, 0.3, 0.9}));
  SgmSettings s;
  s.num_disparities = 48;
  for (int paths : {4, 8}) {
    s.paths = paths;
    SgmMatcher m(s);
    const auto r = m.match(rp.left, rp.right);
    const auto e = depth_errors(r.disparity, rp.depth, StereoCalib{rig.f, rig.cx, rig.cy, 0.0, rig.baseline_m, 0});
    EXPECT_LT(e.median_rel, 0.02) << paths << " paths";
    EXPECT_GT(e.share_within_5pc, 0.9) << paths << " paths";
    EXPECT_LT(e.bad2_percent, 6.0) << paths << " paths";
    EXPECT_GT(r.valid_share, 0.9);
  }
}

/// The simulator's default pair at a quarter of its size, gray: small enough for the reference.
std::pair<cv::Mat, cv::Mat> quarter_gray_pair() {
  const auto rp = sim::render_stereo(sim::StereoScene::default_scene(), sim::StereoRigModel{},
                                     sim::look_at({-2.0, 0.0, 1.4}, {3.0, 0.0, 1.0}));
  cv::Mat left, right;
  cv::resize(rp.left, left, cv::Size(), 0.25, 0.25, cv::INTER_AREA);
  cv::resize(rp.right, right, cv::Size(), 0.25, 0.25, cv::INTER_AREA);
  if (left.channels() == 3) {
    cv::cvtColor(left, left, cv::COLOR_BGR2GRAY);
    cv::cvtColor(right, right, cv::COLOR_BGR2GRAY);
  }
  return {left, right};
}

/// Settings as the reference has them: no median, the whole range at full resolution.
SgmSettings unfiltered(int dn, int dmin, int paths, RightView view) {
  SgmSettings s;
  s.num_disparities = dn;
  s.min_disparity = dmin;
  s.paths = paths;
  s.right_view = view;
  s.median = 0;
  s.levels = 0;
  return s;
}

/// Pixels where two disparity maps differ (both invalid counts as equal).
int count_differing(const cv::Mat& a, const cv::Mat& b) {
  EXPECT_EQ(a.size(), b.size());
  int differ = 0;
  for (int y = 0; y < b.rows; ++y) {
    for (int x = 0; x < b.cols; ++x) {
      const float u = a.at<float>(y, x), v = b.at<float>(y, x);
      if (!(u == v || (std::isinf(u) && std::isinf(v)))) ++differ;
    }
  }
  return differ;
}

TEST(Matcher, EqualsThePlainReferenceImplementation) {
  // Disparity counts that are and are not whole vectors, a minimum disparity, both path counts,
  // both right views, fixed and adaptive P2: the vectorised matcher must give the very same map.
  const auto [left, right] = quarter_gray_pair();
  struct Case {
    int dn, dmin, paths;
    RightView view;
    bool adaptive;
  };
  for (const Case c : {Case{16, 0, 8, RightView::kSearch, true}, Case{21, 1, 8, RightView::kSearch, true},
                       Case{37, 0, 4, RightView::kFromLeft, false}, Case{32, 2, 8, RightView::kFromLeft, true}}) {
    SgmSettings s = unfiltered(c.dn, c.dmin, c.paths, c.view);
    s.adaptive_p2 = c.adaptive;
    SCOPED_TRACE(::testing::Message() << "dn " << c.dn << " dmin " << c.dmin << " paths " << c.paths);
    const cv::Mat ours = SgmMatcher(s).match(left, right).disparity;
    const cv::Mat ref = reference_sgm(left, right, s);
    EXPECT_EQ(count_differing(ours, ref), 0);
    EXPECT_GT(cv::countNonZero(ref != kInf), ref.total() / 3);  // the comparison is not vacuous
  }
}

TEST(Matcher, TiesBreakAsThePlainReferenceOnFlatRegions) {
  // A flat band in both images: census codes of zero there, so every disparity costs the same and
  // both the left selection and the right view of the left-right check decide by their tie rules
  // (the smaller disparity keeps a tie). The vectorised matcher must decide as the reference.
  auto [left, right] = quarter_gray_pair();
  const cv::Rect band(0, left.rows / 3, left.cols, left.rows / 4);
  left(band).setTo(128);
  right(band).setTo(128);
  for (const RightView view : {RightView::kSearch, RightView::kFromLeft}) {
    for (const int dn : {16, 21}) {
      SCOPED_TRACE(::testing::Message() << "dn " << dn << " view " << static_cast<int>(view));
      const SgmSettings s = unfiltered(dn, 0, 8, view);
      const cv::Mat ours = SgmMatcher(s).match(left, right).disparity;
      const cv::Mat ref = reference_sgm(left, right, s);
      EXPECT_EQ(count_differing(ours, ref), 0);
      // Not vacuous: the tied band keeps valid pixels, chosen by the tie rules.
      EXPECT_GT(cv::countNonZero(ref(band) != kInf), static_cast<int>(band.area() / 4));
    }
  }
}

TEST(Matcher, SameMapOnOneTwoAndThreeThreads) {
  // The sweeps' threads select the rows both sweeps have finished while the other sweep runs;
  // one thread runs both sweeps in turn. Every split gives the same map, call after call.
  const auto [left, right] = quarter_gray_pair();
  SgmSettings s;
  s.num_disparities = 48;
  s.threads = 1;
  const cv::Mat one = SgmMatcher(s).match(left, right).disparity;
  EXPECT_GT(cv::countNonZero(one != kInf), one.total() / 2);
  for (const int threads : {2, 3}) {
    s.threads = threads;
    SgmMatcher m(s);
    for (int call = 0; call < 3; ++call) {
      EXPECT_EQ(count_differing(m.match(left, right).disparity, one), 0) << threads << " threads, call " << call;
    }
  }
}

TEST(Matcher, BandsEqualThePlainReferenceRestrictedToThem) {
  // Per-pixel bands around a full search's disparities, jittered, with jumps wider than a band:
  // the register kernels of one to five vectors (bands 16 to 80) and the general one (96) must
  // give the reference's map, with and without the rejection of winners on a band's edge; on a
  // width that is a multiple of 16 pixels and on one that is not (the kernels plan rows in
  // blocks of 16).
  const auto [full_left, full_right] = quarter_gray_pair();
  for (const cv::Size size : {full_left.size(), cv::Size(full_left.cols - 9, full_left.rows - 7)}) {
    const cv::Mat left = full_left(cv::Rect({0, 0}, size)).clone();
    const cv::Mat right = full_right(cv::Rect({0, 0}, size)).clone();
    struct Case {
      int dn, dmin, band, paths;
      RightView view;
      bool reject_edges;
    };
    for (const Case c :
         {Case{37, 3, 16, 8, RightView::kSearch, true}, Case{40, 0, 16, 4, RightView::kFromLeft, true},
          Case{48, 2, 32, 8, RightView::kSearch, true}, Case{37, 3, 16, 8, RightView::kFromLeft, false},
          Case{64, 0, 48, 8, RightView::kSearch, true}, Case{80, 1, 64, 4, RightView::kSearch, true},
          Case{96, 0, 80, 8, RightView::kFromLeft, true}, Case{112, 2, 96, 8, RightView::kSearch, true}}) {
      SgmSettings s = unfiltered(c.dn, c.dmin, c.paths, c.view);
      s.band = c.band;
      s.reject_band_edges = c.reject_edges;
      SCOPED_TRACE(::testing::Message() << size << " dn " << c.dn << " band " << c.band << " paths " << c.paths
                                        << " reject " << c.reject_edges);
      const cv::Mat full = SgmMatcher(s).match(left, right).disparity;
      cv::Mat bases(left.size(), CV_16S);
      for (int y = 0; y < bases.rows; ++y) {
        for (int x = 0; x < bases.cols; ++x) {
          const float d = full.at<float>(y, x);
          int b = std::isfinite(d) ? static_cast<int>(std::lround(d)) - c.dmin - c.band / 2 + (x * 7 + y * 3) % 9 - 4
                                   : (x + y) % (c.dn - c.band + 1);
          if (x % 23 == 0) b = 0;  // a jump wider than the band
          bases.at<std::int16_t>(y, x) = static_cast<std::int16_t>(std::clamp(b, 0, c.dn - c.band));
        }
      }
      const cv::Mat ours = SgmMatcher(s).match_in_bands(left, right, bases).disparity;
      const cv::Mat ref = reference_sgm(left, right, s, &bases);
      EXPECT_EQ(count_differing(ours, ref), 0);
      EXPECT_GT(cv::countNonZero(ref != kInf), ref.total() / 3);  // the comparison is not vacuous
    }
  }
}

TEST(Matcher, BandBasesEqualTheirDefinitionPixelByPixel) {
  // band_bases' separable 3x3 minimum and maximum against the definition written out per pixel,
  // on random maps with holes (inf and NaN), thin ones included, and fine sizes that are and are
  // not twice the coarse one (fine pixel x, y takes coarse min(x / 2, wc - 1), min(y / 2, hc - 1)).
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> disparity(0.0f, 30.0f);
  std::uniform_int_distribution<int> kind(0, 9);
  const float inf = std::numeric_limits<float>::infinity();
  for (const cv::Size size : {cv::Size(31, 17), cv::Size(1, 9), cv::Size(12, 1), cv::Size(1, 1)}) {
    cv::Mat coarse(size, CV_32F);
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        const int k = kind(rng);
        coarse.at<float>(y, x) = k == 0 ? inf : k == 1 ? std::numeric_limits<float>::quiet_NaN() : disparity(rng);
      }
    }
    const int dmin = 3, dn = 64, band = 16;
    for (const cv::Size fine :
         {cv::Size(2 * size.width, 2 * size.height - 1), cv::Size(2 * size.width + 3, 2 * size.height + 2),
          cv::Size(std::max(1, 2 * size.width - 5), size.height)}) {
      const auto bases = band_bases(coarse, fine, dmin, dn, band);
      ASSERT_EQ(bases.size(), fine.area());
      for (int y = 0; y < fine.height; ++y) {
        for (int x = 0; x < fine.width; ++x) {
          const int xc = std::min(x / 2, size.width - 1), yc = std::min(y / 2, size.height - 1);
          double lo = inf, hi = -inf;
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              const float v =
                  coarse.at<float>(std::clamp(yc + dy, 0, size.height - 1), std::clamp(xc + dx, 0, size.width - 1));
              if (!std::isfinite(v)) continue;
              lo = std::min(lo, static_cast<double>(v));
              hi = std::max(hi, static_cast<double>(v));
            }
          }
          const double own = coarse.at<float>(yc, xc);
          double centre = 0.5 * (dmin + dn);
          if (std::isfinite(lo)) {
            centre = 2.0 * hi + 2.0 - (2.0 * lo - 2.0) + 1.0 <= band
                         ? (lo + hi)
                         : 2.0 * (std::isfinite(own) ? own : 0.5 * (lo + hi));
          }
          const int expected =
              std::clamp(static_cast<int>(std::lround(centre - dmin - 0.5 * (band - 1))), 0, dn - band);
          ASSERT_EQ(bases[static_cast<std::size_t>(y * fine.width + x)], expected)
              << size << " to " << fine << " at " << x << "," << y;
        }
      }
    }
  }
}

TEST(Matcher, BandBasesHoldTheCoarseDisparitiesAndRejectBadMaps) {
  // A coarse step from 10 to 14 px (20 to 28 at full size) fits a band of 16 with its margins:
  // every fine pixel's band holds both sides near the step and its own disparity everywhere.
  cv::Mat coarse(20, 30, CV_32F, cv::Scalar(10.0f));
  coarse(cv::Rect(15, 0, 15, 20)).setTo(14.0f);
  coarse.at<float>(5, 5) = std::numeric_limits<float>::infinity();  // a hole is left out
  const auto bases = band_bases(coarse, cv::Size(60, 40), 2, 60, 16);
  ASSERT_EQ(bases.size(), 60u * 40u);
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 60; ++x) {
      const int b = bases[static_cast<std::size_t>(y * 60 + x)] + 2;  // first disparity of the band
      const int own = x / 2 < 15 ? 20 : 28;
      EXPECT_LE(b, own) << x << "," << y;
      EXPECT_GE(b + 15, own) << x << "," << y;
      if (x / 2 == 14 || x / 2 == 15) {  // coarse windows across the step
        EXPECT_LE(b, 20);
        EXPECT_GE(b + 15, 28);
      }
    }
  }
  EXPECT_THROW((void)band_bases(cv::Mat(), cv::Size(60, 40), 2, 60, 16), InvalidArgument);
  EXPECT_THROW((void)band_bases(cv::Mat(20, 30, CV_8U), cv::Size(60, 40), 2, 60, 16), InvalidArgument);
  EXPECT_THROW((void)band_bases(coarse, cv::Size(60, 40), 2, 12, 16), InvalidArgument);  // band wider than the range
  SgmSettings s;
  s.num_disparities = 32;
  SgmMatcher m(s);
  const cv::Mat img(40, 60, CV_8U, cv::Scalar(0));
  try {
    (void)m.match_in_bands(img, img, cv::Mat(40, 60, CV_16S, cv::Scalar(17)));  // 17 > 32 - 16
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("[0, 16]"));
  }
  EXPECT_THROW((void)m.match_in_bands(img, img, cv::Mat(40, 60, CV_32F, cv::Scalar(0))), InvalidArgument);
}

TEST(Matcher, CoarseToFineAgreesWithTheFullSearch) {
  // The default (one coarse level, bands of 16), and the same with 4 paths at the coarse level,
  // against the whole range at full resolution on a rendered pair with exact depth: nearly the
  // same map, and no worse against the truth.
  const auto rp = sim::render_stereo(sim::StereoScene::default_scene(), sim::StereoRigModel{},
                                     sim::look_at({-2.0, -0.3, 1.4}, {3.0, 0.3, 0.9}));
  SgmSettings s;
  s.num_disparities = 64;
  s.levels = 0;
  const auto full = SgmMatcher(s).match(rp.left, rp.right);
  const sim::StereoRigModel rig;
  const StereoCalib cal{rig.f, rig.cx, rig.cy, 0.0, rig.baseline_m, 0};
  const auto ef = depth_errors(full.disparity, rp.depth, cal);
  for (const int coarse_paths : {0, 4}) {
    SCOPED_TRACE("coarse_paths " + std::to_string(coarse_paths));
    s.levels = 1;
    s.coarse_paths = coarse_paths;
    const auto coarse_to_fine = SgmMatcher(s).match(rp.left, rp.right);
    int both = 0, close = 0;
    for (int y = 0; y < full.disparity.rows; ++y) {
      for (int x = 0; x < full.disparity.cols; ++x) {
        const float a = coarse_to_fine.disparity.at<float>(y, x), b = full.disparity.at<float>(y, x);
        if (std::isinf(a) || std::isinf(b)) continue;
        ++both;
        if (std::abs(a - b) <= 1.0f) ++close;
      }
    }
    EXPECT_GT(both, static_cast<int>(full.disparity.total()) * 8 / 10);
    EXPECT_GT(static_cast<double>(close) / both, 0.97);
    const auto ec = depth_errors(coarse_to_fine.disparity, rp.depth, cal);
    EXPECT_LT(ec.bad2_percent, ef.bad2_percent + 1.0);
    EXPECT_LT(ec.median_rel, 0.02);
  }
}

TEST(Matcher, RejectsBadInputWithAClearMessage) {
  SgmMatcher m(SgmSettings{});
  const cv::Mat a(50, 60, CV_8U, cv::Scalar(0)), b(50, 61, CV_8U, cv::Scalar(0));
  EXPECT_THROW((void)m.match(a, b), InvalidArgument);
  EXPECT_THROW((void)m.match(cv::Mat(), a), InvalidArgument);
  try {
    (void)m.match(a, a);  // 64 disparities on a 60 px wide image
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("narrower than the image width 60"));
  }
  SgmSettings s;
  s.num_disparities = 0;
  EXPECT_THROW(s.validate(cv::Size(100, 100)), InvalidArgument);
  s.num_disparities = 16;
  s.paths = 5;
  EXPECT_THROW(s.validate(cv::Size(100, 100)), InvalidArgument);
  s.paths = 8;
  s.coarse_paths = 6;
  EXPECT_THROW(s.validate(cv::Size(100, 100)), InvalidArgument);
  s.coarse_paths = 4;
  EXPECT_NO_THROW(s.validate(cv::Size(100, 100)));
  s.band = 24;  // not whole vectors
  EXPECT_THROW(s.validate(cv::Size(100, 100)), InvalidArgument);
  s.band = 16;
  s.levels = 5;
  EXPECT_THROW(s.validate(cv::Size(100, 100)), InvalidArgument);
}

TEST(Matcher, ReusedAcrossFramesGivesTheSameResult) {
  const auto rp = sim::render_stereo(sim::StereoScene::default_scene(), sim::StereoRigModel{},
                                     sim::look_at({-2.0, 0.0, 1.4}, {3.0, 0.0, 1.0}));
  SgmSettings s;
  s.num_disparities = 48;
  SgmMatcher m(s);
  const cv::Mat a = m.match(rp.left, rp.right).disparity.clone();
  const cv::Mat b = m.match(rp.left, rp.right).disparity;
  EXPECT_EQ(cv::norm(a != b, cv::NORM_L1), 0.0);
}

/// A 320x240 rig: cam1 0.12 m to the right of cam0, rotated by `yaw` rad about y.
std::pair<io::CameraSensor, io::CameraSensor> known_rig(double yaw) {
  io::CameraSensor c0;
  c0.width = 320;
  c0.height = 240;
  c0.intrinsics = {300.0, 300.0, 160.0, 120.0};
  io::CameraSensor c1 = c0;
  c1.t_body_sensor.translation() = Eigen::Vector3d(0.12, 0.0, 0.0);
  c1.t_body_sensor.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return {c0, c1};
}

TEST(Rectifier, RecoversBaselineOfAKnownRig) {
  auto [c0, c1] = known_rig(0.02);
  const Rectifier r(c0, c1);
  EXPECT_NEAR(r.calib().baseline_m, 0.12, 1e-9);
  EXPECT_NEAR(r.calib().doffs, 0.0, 1e-9);
  // Swapped cameras are refused.
  EXPECT_THROW(Rectifier(c1, c0), InvalidArgument);
  c1.width = 300;
  EXPECT_THROW(Rectifier(c0, c1), InvalidArgument);
}

/// `n` uniform 320x240 pairs in `d`, grey 'step' times (i + 1), stamped 1000 (i + 1) ns.
std::vector<PairReader::Frame> uniform_frames(const fs::path& d, int n, int step) {
  std::vector<PairReader::Frame> frames;
  for (int i = 0; i < n; ++i) {
    const cv::Mat img(240, 320, CV_8U, cv::Scalar(step * (i + 1)));
    const std::string stem = std::to_string(i) + ".png";
    const fs::path l = d / ('l' + stem), r = d / ('r' + stem);
    cv::imwrite(l.string(), img);
    cv::imwrite(r.string(), img);
    frames.push_back({1000 * (i + 1), l, r});
  }
  return frames;
}

TEST(PairReader, GivesThePairsInOrderRectifiedAndNamesAnUnreadableImage) {
  const auto [c0, c1] = known_rig(0.0);
  const Rectifier rect(c0, c1);
  const auto d = test::fresh_dir();
  const std::vector<PairReader::Frame> frames = uniform_frames(d, 4, 40);
  write_text(frames[2].right, "not a png");                                     // truncated or corrupt
  cv::imwrite(frames[3].left.string(), cv::Mat(48, 64, CV_8U, cv::Scalar(9)));  // of another size
  PairReader reader(rect, frames);
  std::vector<std::int64_t> order;
  while (const auto p = reader.next()) {
    order.push_back(p->t_ns);
    if (p->t_ns == 3000) {
      EXPECT_EQ(p->unreadable, frames[2].right);
      EXPECT_THAT(p->problem, ::testing::HasSubstr("cannot decode"));
      EXPECT_TRUE(p->rectified.left.empty());
      continue;
    }
    if (p->t_ns == 4000) {
      EXPECT_EQ(p->unreadable, frames[3].left);
      EXPECT_THAT(p->problem, ::testing::HasSubstr("is 64x48 but the calibration is for 320x240"));
      EXPECT_TRUE(p->rectified.left.empty());
      continue;
    }
    EXPECT_TRUE(p->unreadable.empty());
    ASSERT_EQ(p->rectified.left.size(), cv::Size(320, 240));
    // A uniform image stays uniform inside the rectified view.
    EXPECT_EQ(p->rectified.left.at<std::uint8_t>(120, 160), 40 * (p->t_ns / 1000));
  }
  EXPECT_EQ(order, (std::vector<std::int64_t>{1000, 2000, 3000, 4000}));
  EXPECT_FALSE(reader.next().has_value());
  // A reader dropped with a pair still being read waits for it.
  PairReader early(rect, frames);
  EXPECT_TRUE(early.next().has_value());
}

TEST(SharedPairs, TwoReadersOfOneSequenceDecodeEachPairOnce) {
  const auto [c0, c1] = known_rig(0.0);
  const Rectifier rect(c0, c1);
  const std::vector<PairReader::Frame> frames = uniform_frames(test::fresh_dir(), 6, 30);
  const auto read_all = [](PairReader& reader) {
    std::vector<std::uint8_t> grey;
    while (const auto p = reader.next()) grey.push_back(p->rectified.left.at<std::uint8_t>(120, 160));
    return grey;
  };
  const std::vector<std::uint8_t> want{30, 60, 90, 120, 150, 180};
  {
    // The reader ahead offers all six; the one behind takes them: six pairs handed over.
    const auto shared = std::make_shared<SharedPairs>(8);
    PairReader ahead(rect, frames, shared, 0), behind(rect, frames, shared, 1);
    EXPECT_EQ(read_all(ahead), want);
    EXPECT_EQ(read_all(behind), want);
    EXPECT_EQ(shared->handed(), 6u);
  }
  {
    // Room for two: the one behind takes those two and decodes the other four itself.
    const auto shared = std::make_shared<SharedPairs>(2);
    PairReader ahead(rect, frames, shared, 0), behind(rect, frames, shared, 1);
    EXPECT_EQ(read_all(ahead), want);
    EXPECT_EQ(read_all(behind), want);
    EXPECT_EQ(shared->handed(), 2u);
  }
  // What a side offered it does not take back itself, and a pair the other side passed is not
  // kept.
  SharedPairs pairs(4);
  const StereoPair p{cv::Mat(2, 2, CV_8U, cv::Scalar(1)), cv::Mat(2, 2, CV_8U, cv::Scalar(1)), {}};
  pairs.offer(0, 10, p);
  EXPECT_FALSE(pairs.take(0, 10).has_value());
  EXPECT_TRUE(pairs.take(1, 10).has_value());
  EXPECT_FALSE(pairs.take(1, 10).has_value());
  pairs.offer(0, 5, p);  // side 1 has passed 10
  EXPECT_FALSE(pairs.take(1, 5).has_value());
  EXPECT_THROW(pairs.offer(2, 20, p), InvalidArgument);
}

// Issue 24, item 9: a pair of two sizes is bad data (IoError, exit 1), naming both files.
TEST(StereoIo, APairOfTwoSizesIsADataErrorNamingBothImages) {
  const auto d = test::fresh_dir();
  cv::imwrite((d / "l.png").string(), cv::Mat(40, 60, CV_8U, cv::Scalar(1)));
  cv::imwrite((d / "r.png").string(), cv::Mat(40, 50, CV_8U, cv::Scalar(1)));
  try {
    (void)read_pair(d / "l.png", d / "r.png");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("l.png is 60x40 but right image"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("r.png is 50x40"));
  }
}

// Found writing fuzz_png (then through cv::imread, which threw cv::Exception for a header beyond
// its size limits, and decoded any format named .png): every reader of an image file refuses a
// file that is not a PNG with an IoError naming the file; a camera frame is skipped as unreadable.
TEST(StereoIo, AnImageThatIsNotAPngIsAnIoErrorNamingTheFile) {
  const auto d = test::fresh_dir();
  std::string bmp(70, '\0');
  bmp[0] = 'B';
  bmp[1] = 'M';
  write_text(d / "bmp.png", bmp);
  const auto refused = [](const std::string& file) {
    return ::testing::ThrowsMessage<IoError>(
        ::testing::AllOf(::testing::HasSubstr("not a PNG file"), ::testing::HasSubstr(file)));
  };
  const auto bad = d / "bmp.png";
  EXPECT_THAT([&] { (void)read_pair(bad, bad); }, refused("image: cannot decode '" + bad.string()));
  EXPECT_THAT([&] { (void)read_disparity(bad, 4.0); }, refused("disparity image: cannot decode '" + bad.string()));
  const auto [c0, c1] = known_rig(0.0);
  const Rectifier rect(c0, c1);
  cv::imwrite((d / "r.png").string(), cv::Mat(240, 320, CV_8U, cv::Scalar(40)));
  PairReader reader(rect, {{1000, bad, d / "r.png"}});
  const auto p = reader.next();
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->unreadable, bad);
  EXPECT_THAT(p->problem, ::testing::HasSubstr("cannot decode"));
  EXPECT_TRUE(p->rectified.left.empty());
}

TEST(RealMiddlebury, TeddyQuarterBad2BelowTenPercent) {
  const fs::path root = dataset("middlebury-2014-trainingQ");
  NAV4D_REQUIRE_DATASET(root);
  const fs::path s = root / "MiddEval3/trainingQ/Teddy";
  const fs::path g = root / "MiddEval3GT/trainingQ/Teddy";
  const StereoPair p = read_pair(s / "im0.png", s / "im1.png", s / "calib.txt");
  SgmSettings st;
  st.num_disparities = p.calib->ndisp;
  SgmMatcher m(st);
  const auto r = m.match(p.left, p.right);
  const cv::Mat mask = cv::imread((g / "mask0nocc.png").string(), cv::IMREAD_GRAYSCALE);
  const auto e = evaluate_disparity(r.disparity, read_pfm(g / "disp0GT.pfm"), mask);
  EXPECT_LT(e.bad2, 10.0);
  // OpenCV StereoSGBM with the parameters, same range: ours must not be worse.
  auto sgbm = cv::StereoSGBM::create(0, ((p.calib->ndisp + 15) / 16) * 16, 5, 8 * 25, 32 * 25, 1, 63, 10, 0, 0,
                                     cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat raw, ds;
  sgbm->compute(p.left, p.right, raw);
  raw.convertTo(ds, CV_32F, 1.0 / 16.0);
  ds.setTo(kInf, raw < 0);
  EXPECT_LT(e.bad2, evaluate_disparity(ds, read_pfm(g / "disp0GT.pfm"), mask).bad2);
}

TEST(RealMiddlebury, TsukubaPaletteGroundTruthDecodesAndMatches) {
  const fs::path d = dataset("middlebury-v2/data/MiddV2/tsukuba");
  NAV4D_REQUIRE_DATASET(d);
  const StereoPair p = read_pair(d / "imL.png", d / "imR.png");
  const cv::Mat gt = read_disparity(d / "groundtruth.png", 16.0);  // palette PNG, value / 16 = px
  double lo = 0, hi = 0;
  cv::minMaxLoc(gt, &lo, &hi, nullptr, nullptr, gt != kInf);
  EXPECT_GE(lo, 4.0);  // palette grey 80 / 16: raw indices would give 0..7
  EXPECT_LE(hi, 15.0);
  SgmSettings st;
  st.num_disparities = 16;
  SgmMatcher m(st);
  const cv::Mat mask = cv::imread((d / "nonocc.png").string(), cv::IMREAD_GRAYSCALE);
  const auto e = evaluate_disparity(m.match(p.left, p.right).disparity, gt, mask);
  EXPECT_LT(e.bad2, 10.0);  // 8.2 % measured; SGBM gets 4.0 % here (docs/benchmarks.md)
}

TEST(RealEuroc, CameraFolderSkipsAndCountsRowsWithoutImages) {
  const fs::path root = dataset("euroc-mh-01-motion/MachineHall01_reduced");
  NAV4D_REQUIRE_DATASET(root);
  const auto cam0 = io::read_camera_folder(io::find_stereo_root(root) / "cam0");
  EXPECT_EQ(cam0.frames.size(), 120u);
  EXPECT_GT(cam0.missing_images, 3000u);
  EXPECT_EQ(cam0.sensor.width, 752);
  EXPECT_NEAR(cam0.sensor.intrinsics[0], 458.654, 1e-9);
  const auto cam1 = io::read_camera_folder(io::find_stereo_root(root) / "cam1");
  const Rectifier r(cam0.sensor, cam1.sensor);
  EXPECT_NEAR(r.calib().baseline_m, 0.110, 0.002);  // EuRoC's VI-sensor baseline is 11 cm
}

TEST(CameraYaml, UnsupportedModelNamesTheField) {
  const fs::path d = fresh_dir();
  write_text(d / "sensor.yaml", "%YAML:1.0\ncamera_model: omni\nresolution: [752, 480]\n");
  try {
    (void)io::read_camera_yaml(d / "sensor.yaml");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("camera_model"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("omni"));
  }
}

}  // namespace
}  // namespace nav4d::test
