/// @file
/// @brief Pictures and the report as a person sees them: the files parse, the drawn elements are
/// there (axes, arrow counts, highlight, legend), and the report opened in headless Chromium has
/// no console error, is not blank, and its timeline moves the marker.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "cli/cli_runner.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/viz/canvas.hpp"
#include "nav4d/viz/pictures.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::size_t count(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t pos = hay.find(needle); pos != std::string::npos; pos = hay.find(needle, pos + 1)) ++n;
  return n;
}

/// 10 s at rest, then accelerating along x to 0.5 m/s at t = 30 s, then 10 s at rest.
std::vector<imu::Pose4D> synthetic_walk() {
  std::vector<imu::Pose4D> out;
  double x = 0;
  for (int i = 0; i <= 500; ++i) {
    const double t = 0.1 * i;
    const double v = t < 10 ? 0.0 : t < 30 ? 0.025 * (t - 10) : t < 40 ? 0.0 : 0.0;
    imu::Pose4D p;
    p.t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    x += v * 0.1;
    p.p = Eigen::Vector3d(x, 0.1 * std::sin(t), 0.0);
    p.v = Eigen::Vector3d(v, 0, 0);
    p.speed = v;
    p.zeta = t;
    p.gamma = 1.0 / std::sqrt(1 - v * v);
    if (v == 0.0) p.flags = imu::kFlagAtRest;
    out.push_back(p);
  }
  return out;
}

TEST(Canvas, NiceTicksAndBase64) {
  EXPECT_THAT(viz::nice_ticks(0, 10, 5), ::testing::ElementsAre(0, 2, 4, 6, 8, 10));
  EXPECT_EQ(viz::base64("Man"), "TWFu");
  EXPECT_EQ(viz::base64("Ma"), "TWE=");
  EXPECT_EQ(viz::base64("M"), "TQ==");
  viz::Canvas c(100, 50);
  EXPECT_THROW(c.save("x.bmp"), InvalidArgument);
}

TEST(Canvas, PdfDateFollowsSourceDateEpochAndRunsAreByteIdentical) {
  // The reproducible-builds convention: with SOURCE_DATE_EPOCH the PDF carries that date, so two
  // renderings are the same bytes; a malformed value is an error naming the variable.
  const fs::path dir = fresh_dir();
  viz::Canvas c(120, 80);
  c.segment({10, 10}, {100, 70}, viz::Rgb{0.2, 0.4, 0.8}, 2.0);
  c.text({20, 40}, "nav4d", 11.0);
  ASSERT_EQ(setenv("SOURCE_DATE_EPOCH", "1700000000", 1), 0);
  c.save(dir / "a.pdf");
  c.save(dir / "b.pdf");
  const std::string a = slurp(dir / "a.pdf");
  EXPECT_EQ(a, slurp(dir / "b.pdf"));
  EXPECT_THAT(a, HasSubstr("/CreationDate (20231114221320Z)"));
  ASSERT_EQ(setenv("SOURCE_DATE_EPOCH", "17e8", 1), 0);
  try {
    c.save(dir / "c.pdf");
    ADD_FAILURE() << "a malformed SOURCE_DATE_EPOCH was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("SOURCE_DATE_EPOCH = '17e8'"));
  }
  EXPECT_FALSE(fs::exists(dir / "c.pdf"));
  ASSERT_EQ(unsetenv("SOURCE_DATE_EPOCH"), 0);
  c.save(dir / "d.pdf");  // Cairo's own date again
  EXPECT_THAT(slurp(dir / "d.pdf"), HasSubstr("/CreationDate ("));
}

TEST(Schlingel, DrawsFourAxesArrowsAndHighlightAndNoVelocityArrowAtRest) {
  const fs::path d = fresh_dir();
  const auto poses = synthetic_walk();
  const auto samples = viz::report_samples(poses, 100);
  viz::SchlingelOptions o;
  o.arrows = 26;
  const viz::Picture pic = viz::draw_schlingel(poses, samples, d / "s.svg", o);
  EXPECT_EQ(pic.stats.axes, 4);
  EXPECT_EQ(pic.stats.legend_entries, 5);
  EXPECT_GE(pic.stats.orientation_arrows, 0);
  EXPECT_GT(pic.stats.rest_samples_without_arrow, 5);  // the two rests: no velocity arrows
  EXPECT_GE(pic.stats.highlighted_arrows, 1);
  EXPECT_GT(pic.stats.velocity_arrows, pic.stats.highlighted_arrows);
  EXPECT_EQ(pic.marker_px.size(), samples.size());
  const std::string svg = slurp(d / "s.svg");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_THAT(svg, HasSubstr("<svg"));
  EXPECT_THAT(svg, HasSubstr("</svg>"));
  // Arrow heads in the file: one per drawn arrow plus one in the legend.
  EXPECT_EQ(count(svg, "fill:rgb(100%,80%,0%)"), static_cast<std::size_t>(pic.stats.highlighted_arrows + 1));
  EXPECT_EQ(count(svg, "fill:rgb(10%,30%,70%)"),
            static_cast<std::size_t>(pic.stats.velocity_arrows - pic.stats.highlighted_arrows + 1));
  // PNG and PDF of the same drawing.
  (void)viz::draw_schlingel(poses, samples, d / "s.png", o);
  (void)viz::draw_schlingel(poses, samples, d / "s.pdf", o);
  const cv::Mat png = cv::imread((d / "s.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, pic.width);
  EXPECT_EQ(slurp(d / "s.pdf").rfind("%PDF", 0), 0u);
}

TEST(Pictures, EuclideanTopSideAndTimeSeriesParse) {
  const fs::path d = fresh_dir();
  const auto poses = synthetic_walk();
  const auto samples = viz::report_samples(poses, 50);
  for (auto [view, name] :
       {std::pair{viz::EuclideanView::kOblique, "e.png"}, std::pair{viz::EuclideanView::kTop, "t.png"},
        std::pair{viz::EuclideanView::kSide, "s.png"}}) {
    const auto pic = viz::draw_euclidean(poses, samples, d / name, view);
    EXPECT_GE(pic.stats.axes, 2);
    EXPECT_GT(pic.stats.dots, 100);
    EXPECT_GT(pic.stats.orientation_arrows, 10);
    const cv::Mat img = cv::imread((d / name).string());
    ASSERT_FALSE(img.empty()) << name;
    cv::Scalar mean, sd;
    cv::meanStdDev(img, mean, sd);
    EXPECT_GT(sd[2], 10.0) << name;  // not blank
  }
  const auto ts = viz::draw_time_series(poses, samples, d / "ts.svg");
  EXPECT_EQ(ts.stats.axes, 5);
  EXPECT_EQ(ts.stats.legend_entries, 6 + 5);  // six angles, five flags
}

TEST(Pictures, GnssTrackOverFixesWithAndWithoutReference) {
  const fs::path d = fresh_dir();
  const auto poses = synthetic_walk();
  std::vector<viz::FixMark> fixes;
  std::vector<Eigen::Vector3d> ref;
  std::vector<double> ref_t;
  for (std::size_t i = 0; i < poses.size(); i += 20) {
    const double t = static_cast<double>(poses[i].t_ns) * 1e-9;
    fixes.push_back({t, poses[i].p + Eigen::Vector3d(0.3, -0.2, 0.5), i % 100 != 0});
    ref.push_back(poses[i].p);
    ref_t.push_back(t);
  }
  const auto pic = viz::draw_gnss(poses, fixes, ref, ref_t, d / "gnss.png");
  EXPECT_EQ(pic.stats.axes, 4);
  EXPECT_EQ(pic.stats.dots, static_cast<int>(fixes.size()));
  EXPECT_EQ(pic.stats.legend_entries, 4);
  EXPECT_FALSE(cv::imread((d / "gnss.png").string()).empty());
  // A track standing still, no fixes, no reference: still a picture.
  std::vector<imu::Pose4D> still(2);
  still[1].t_ns = 1'000'000'000;
  EXPECT_EQ(viz::draw_gnss(still, {}, {}, {}, d / "still.svg").stats.legend_entries, 3);
}

/// A series of n poses with every field a function of the index; each awkward case below is one.
std::vector<imu::Pose4D> series(std::size_t n, const std::function<void(std::size_t, imu::Pose4D&)>& fill) {
  std::vector<imu::Pose4D> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i].t_ns = static_cast<std::int64_t>(i) * 5'000'000;
    out[i].zeta = static_cast<double>(i) * 0.005;
    out[i].gamma = 1.0;
    fill(i, out[i]);
  }
  return out;
}

TEST(Canvas, TicksAndRangesStayBoundedForConstantTinyHugeAndNonFiniteRanges) {
  const double one_ulp_above_1 = std::nextafter(1.0, 2.0);
  for (auto [lo, hi] : std::vector<std::pair<double, double>>{{1.0, one_ulp_above_1},
                                                              {1.0, 1.0},
                                                              {0.0, 0.0},
                                                              {1e12, 1e12 + 1e-4},
                                                              {-1e300, 1e300},
                                                              {1e-300, 2e-300},
                                                              {5.0, -5.0},
                                                              {std::nan(""), 1.0},
                                                              {-INFINITY, INFINITY}}) {
    SCOPED_TRACE(std::to_string(lo) + " .. " + std::to_string(hi));
    EXPECT_LE(viz::nice_ticks(lo, hi, 6).size(), 29U);
    const Eigen::Vector2d r = viz::drawable_range(lo, hi);
    ASSERT_TRUE(r.allFinite());
    EXPECT_GT(r.y(), r.x());
    const auto ticks = viz::nice_ticks(r.x(), r.y(), 6);
    EXPECT_GE(ticks.size(), 2U);
    EXPECT_LE(ticks.size(), 29U);
    for (std::size_t k = 1; k < ticks.size(); ++k) EXPECT_GT(ticks[k], ticks[k - 1]);
  }
  EXPECT_TRUE(viz::nice_ticks(0, 1, 1000000).size() <= 201U);
}

TEST(Pictures, EveryPictureDrawsConstantOneUlpHugeAndNonFiniteSeries) {
  // At SI c a walk's Gamma spans one unit in the last place of 1 and zeta spans 1e12 m in an
  // hour: that range once made the time series' tick loop run until memory ran out.
  const double ulp_gamma = std::nextafter(1.0, 2.0);
  const std::vector<std::pair<std::string, std::vector<imu::Pose4D>>> cases = {
      {"gamma within one ulp of 1", series(2000,
                                           [&](std::size_t i, imu::Pose4D& p) {
                                             p.gamma = i % 2 ? ulp_gamma : 1.0;
                                             p.p = Eigen::Vector3d(0.01 * static_cast<double>(i), 0, 0);
                                             p.speed = 1.0;
                                           })},
      {"everything constant", series(500, [](std::size_t, imu::Pose4D& p) { p.zeta = 3.0; })},
      {"two samples", series(2, [](std::size_t i, imu::Pose4D& p) { p.p.x() = static_cast<double>(i); })},
      {"zeta of SI c over an hour", series(3000,
                                           [](std::size_t i, imu::Pose4D& p) {
                                             p.zeta = 299792458.0 * 1.2 * static_cast<double>(i);
                                             p.t_zeta = p.zeta;
                                             p.p = Eigen::Vector3d(1e-9 * static_cast<double>(i), 1e6, -1e6);
                                           })},
      {"non-finite values", series(300,
                                   [](std::size_t i, imu::Pose4D& p) {
                                     p.speed = i == 100 ? std::nan("") : 0.1;
                                     p.t_zeta = i == 200 ? std::numeric_limits<double>::infinity() : 0.0;
                                     p.angles.psi = static_cast<double>(i);
                                   })},
  };
  for (const auto& [name, poses] : cases) {
    SCOPED_TRACE(name);
    const fs::path d = fresh_dir();
    const auto samples = viz::report_samples(poses, 50);
    EXPECT_NO_THROW({
      const auto ts = viz::draw_time_series(poses, samples, d / "ts.svg");
      EXPECT_EQ(ts.stats.axes, 5);
      (void)viz::draw_schlingel(poses, samples, d / "s.svg");
      for (auto view : {viz::EuclideanView::kOblique, viz::EuclideanView::kTop, viz::EuclideanView::kSide})
        (void)viz::draw_euclidean(poses, samples, d / "e.svg", view);
    });
    // Bounded work: the SVG of a picture stays small whatever the values are.
    EXPECT_LT(fs::file_size(d / "ts.svg"), 4U << 20U);
    EXPECT_LT(fs::file_size(d / "s.svg"), 4U << 20U);
  }
}

TEST(Pictures, TimeSeriesDecimationKeepsASingleSpike) {
  auto poses = series(200000, [](std::size_t, imu::Pose4D& p) { p.speed = 0.2; });
  poses[123457].speed = 7.5;  // the top speed, one sample among 200 000
  const fs::path d = fresh_dir();
  const auto ts = viz::draw_time_series(poses, viz::report_samples(poses, 50), d / "ts.svg");
  EXPECT_LT(fs::file_size(d / "ts.svg"), 4U << 20U);
  ASSERT_FALSE(ts.stats.value_ranges.empty());
  EXPECT_DOUBLE_EQ(ts.stats.value_ranges[0].y(), 7.5);  // the speed panel reaches the spike
  EXPECT_DOUBLE_EQ(ts.stats.value_ranges[0].x(), 0.2);
  EXPECT_LT(ts.stats.line_points, 9 * 4100U);  // nine lines of about 2000 points, not 200 000
}

/// Headless Chromium, as the CI machine has it.
std::string chromium() {
  if (const char* e = std::getenv("NAV4D_CHROMIUM")) return e;
  for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"}) {
    if (fs::exists(c)) return c;
  }
  return "";
}

struct Browser {
  std::string dom, log;
};
Browser open_report(const fs::path& html, const std::string& hash, const fs::path& screenshot = {}) {
  const fs::path out = html.parent_path() / ("dom" + std::to_string(std::hash<std::string>{}(hash)) + ".html");
  const fs::path err = out.string() + ".log";
  std::string cmd =
      "timeout 120 '" + chromium() +
      "' --headless=new --no-sandbox --disable-gpu --hide-scrollbars --no-first-run --enable-logging=stderr --v=0 "
      "--virtual-time-budget=3000 --window-size=1000,3000 ";
  cmd += screenshot.empty() ? std::string("--dump-dom ") : "--screenshot='" + screenshot.string() + "' ";
  cmd += "'file://" + fs::absolute(html).string() + hash + "' >'" + out.string() + "' 2>'" + err.string() + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << slurp(err);
  return {slurp(out), slurp(err)};
}

/// The marker's position (left %, top %) in a DOM dump: `id="v0-marker" style="left: X%; top: Y%;"`.
std::pair<double, double> marker(const std::string& dom, const std::string& id) {
  const std::string key = "id=\"" + id + "-marker\" style=\"left: ";
  const auto at = dom.find(key);
  if (at == std::string::npos) return {-1, -1};
  const auto top = dom.find("top: ", at);
  if (top == std::string::npos) return {-1, -1};
  return {std::stod(dom.substr(at + key.size(), 12)), std::stod(dom.substr(top + 5, 12))};
}

TEST(Report, OpensInHeadlessChromiumWithoutErrorsAndTheTimelineMovesTheMarker) {
  if (chromium().empty())
    GTEST_SKIP() << "no chromium found (scripts/install-deps.sh installs it; or set NAV4D_CHROMIUM)";
  const fs::path d = fresh_dir();
  const auto run = run_cli("run --duration 30 --quiet --out '" + d.string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // The README's first command ends by printing where the report is.
  EXPECT_THAT(run.out, ::testing::EndsWith("report: " + (d / "report.html").string() + "\n"));
  const std::string html = slurp(d / "report.html");
  EXPECT_EQ(html.find("http://"), std::string::npos);  // self-contained: no network
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find(" src=\"pictures/"), std::string::npos);  // no external files
  const Browser start = open_report(d / "report.html", "#t=0");
  const Browser end = open_report(d / "report.html", "#t=1");
  for (const auto* b : {&start, &end}) {
    EXPECT_THAT(b->dom, HasSubstr("data-ready=\"1\""));
    EXPECT_THAT(b->dom, HasSubstr("data-errors=\"0\""));
    EXPECT_EQ(b->log.find("Uncaught"), std::string::npos) << b->log;
    EXPECT_EQ(b->log.find(":ERROR:CONSOLE"), std::string::npos) << b->log;
  }
  // The slider moved the marker in every view (Schlingel, Euclidean, top, side, time series).
  for (const char* id : {"v0", "v1", "v2", "v3", "v4"}) {
    const auto a = marker(start.dom, id), b = marker(end.dom, id);
    ASSERT_GE(a.first, 0) << id;
    EXPECT_GT(std::hypot(a.first - b.first, a.second - b.second), 1.0) << id;
  }
  // The perception frames follow the timeline (frames 0 and 20 of the built-in sequence).
  EXPECT_THAT(start.dom, HasSubstr("data-timed=\"0\""));
  EXPECT_THAT(end.dom, HasSubstr("data-timed=\"4\""));
  const Browser shot = open_report(d / "report.html", "#t=0.5", d / "shot.png");
  const cv::Mat img = cv::imread((d / "shot.png").string());
  ASSERT_FALSE(img.empty()) << shot.log;
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_GT(sd[0], 15.0);  // not blank
}

TEST(Report, ReportCommandRerendersWithoutRecomputingAndRejectsAForeignFolder) {
  const fs::path d = fresh_dir();
  ASSERT_EQ(run_cli("run --duration 10 --quiet --out '" + d.string() + "'").exit_code, 0);
  fs::remove(d / "report.html");
  fs::remove_all(d / "pictures");
  const auto r = run_cli("report '" + d.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "report.html"));
  EXPECT_TRUE(fs::exists(d / "pictures" / "schlingel.svg"));
  EXPECT_TRUE(fs::exists(d / "pictures" / "schlingel.pdf"));
  const auto bad = run_cli("report '" + (d / "pictures").string() + "'");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("trajectory4d.csv"));
}

}  // namespace
}  // namespace nav4d::test
