/// @file
/// @brief Quality and speed of nav4d's SGM against OpenCV StereoSGBM (MODE_SGBM_3WAY, blockSize 5,
/// P1 = 8*5*5, P2 = 32*5*5, uniquenessRatio 10, disp12MaxDiff 1, preFilterCap 63, same range) on
/// the MiddEval3 quarter-size training scenes, both in this process with 2 threads.
/// Usage: stereo_middlebury [DATA_DIR] [--repeat N] [--paths 4|8] [--levels L] [--band B] [--keep-band-edges]
/// [--speckle N] [--median 0|3|5] [--p1 N] [--p2 N]
///        [--uniq N] [--right-view search|left] [--cold N]
/// --cold N: also the cold figure, per scene: `nav4d stereo` as a user calls it on the pair, N fresh
/// processes (the matcher's compute_ms of summary.json and the process's wall time, medians),
/// against SGBM's warm median in this process. NAV4D_CLI overrides the nav4d executable.
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cold_calls.hpp"
#include "nav4d/core/memory.hpp"
#include "nav4d/stereo/sgm_matcher.hpp"
#include "nav4d/stereo/stereo_io.hpp"
#include "nav4d/stereo/stereo_metrics.hpp"

using namespace nav4d::stereo;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  nav4d::keep_freed_memory();  // as the nav4d tool does
  fs::path data = "../shared/data";
  int repeat = 3;
  int cold = 0;
  SgmSettings base;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc)
      repeat = std::atoi(argv[++i]);
    else if (a == "--cold" && i + 1 < argc)
      cold = std::atoi(argv[++i]);
    else if (a == "--paths" && i + 1 < argc)
      base.paths = std::atoi(argv[++i]);
    else if (a == "--coarse-paths" && i + 1 < argc)
      base.coarse_paths = std::atoi(argv[++i]);
    else if (a == "--levels" && i + 1 < argc)
      base.levels = std::atoi(argv[++i]);
    else if (a == "--band" && i + 1 < argc)
      base.band = std::atoi(argv[++i]);
    else if (a == "--keep-band-edges")
      base.reject_band_edges = false;
    else if (a == "--speckle" && i + 1 < argc)
      base.speckle_window = std::atoi(argv[++i]);
    else if (a == "--median" && i + 1 < argc)
      base.median = std::atoi(argv[++i]);
    else if (a == "--p1" && i + 1 < argc)
      base.p1 = std::atoi(argv[++i]);
    else if (a == "--p2" && i + 1 < argc)
      base.p2 = std::atoi(argv[++i]);
    else if (a == "--uniq" && i + 1 < argc)
      base.uniqueness_percent = std::atoi(argv[++i]);
    else if (a == "--right-view" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v != "search" && v != "left") {
        std::fprintf(stderr, "--right-view must be search or left, got '%s'\n", v.c_str());
        return 2;
      }
      base.right_view = v == "left" ? RightView::kFromLeft : RightView::kSearch;
    } else
      data = a;
  }
  const fs::path root = data / "middlebury-2014-trainingQ";
  if (!fs::exists(root)) {
    std::printf("dataset not found at %s\n", root.string().c_str());
    return 0;
  }
  cv::setNumThreads(2);
  const std::vector<std::string> scenes = {"Adirondack", "ArtL",  "Jadeplant", "Motorcycle",
                                           "Piano",      "Pipes", "Playtable", "Teddy"};
  std::printf("%-11s %6s | %8s %8s %8s | %8s %8s %8s | %8s %8s %7s\n", "scene", "ndisp", "sgbm_b2", "sgbm_fb2",
              "sgbm_ms", "ours_b2", "ours_fb2", "ours_ms", "ratio_b2", "ratio_fb2", "speedup");
  double sum_sgbm = 0, sum_ours = 0, sum_sgbm_f = 0, sum_ours_f = 0, t_sgbm = 0, t_ours = 0;
  double t_sgbm_median = 0, t_cold = 0, t_cold_wall = 0;
  std::vector<std::string> cold_rows;
  for (const auto& s : scenes) {
    const fs::path d = root / "MiddEval3/trainingQ" / s;
    const StereoPair p = read_pair(d / "im0.png", d / "im1.png", d / "calib.txt");
    const cv::Mat gt = read_pfm(root / "MiddEval3GT/trainingQ" / s / "disp0GT.pfm");
    const cv::Mat mask =
        cv::imread((root / "MiddEval3GT/trainingQ" / s / "mask0nocc.png").string(), cv::IMREAD_GRAYSCALE);
    const int nd = ((p.calib->ndisp + 15) / 16) * 16;  // SGBM needs a multiple of 16; both use it
    auto sgbm =
        cv::StereoSGBM::create(0, nd, 5, 8 * 5 * 5, 32 * 5 * 5, 1, 63, 10, 0, 0, cv::StereoSGBM::MODE_SGBM_3WAY);
    cv::Mat raw;
    double best_sgbm = 1e9;
    std::vector<double> sgbm_ms;
    SgmSettings st = base;
    st.num_disparities = nd;
    SgmMatcher m(st);
    DisparityResult res;
    double best_ours = 1e9;
    DisparityResult fastest;
    // Both matchers in turn, best of `repeat` each: a load change on the machine hits both.
    for (int r = 0; r < repeat; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      sgbm->compute(p.left, p.right, raw);
      sgbm_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      best_sgbm = std::min(best_sgbm, sgbm_ms.back());
      res = m.match(p.left, p.right);
      if (res.compute_ms < best_ours) fastest = res;
      best_ours = std::min(best_ours, res.compute_ms);
    }
    cv::Mat ds;
    raw.convertTo(ds, CV_32F, 1.0 / 16.0);
    ds.setTo(std::numeric_limits<float>::infinity(), raw < 0);
    const auto es = evaluate_disparity(ds, gt, mask);
    const auto eo = evaluate_disparity(res.disparity, gt, mask);
    cv::Mat dsf = ds.clone(), dof = res.disparity.clone();
    fill_invalid(dsf);
    fill_invalid(dof);
    const auto esf = evaluate_disparity(dsf, gt, mask);
    const auto eof = evaluate_disparity(dof, gt, mask);
    std::printf("%-11s %6d | %8.2f %8.2f %8.1f | %8.2f %8.2f %8.1f | %8.3f %8.3f %7.2f\n", s.c_str(), nd, es.bad2,
                esf.bad2, best_sgbm, eo.bad2, eof.bad2, best_ours, eo.bad2 / es.bad2, eof.bad2 / esf.bad2,
                best_sgbm / best_ours);
    std::printf("%-11s stages ms: cost %.1f, aggregate %.1f, select %.1f, filter %.1f\n", "", fastest.cost_ms,
                fastest.aggregate_ms, fastest.select_ms, fastest.filter_ms);
    if (cold > 0) {
      // A fresh process per call, as a user runs it; between the SGBM runs of this scene.
      const fs::path out = fs::temp_directory_path() / "nav4d_stereo_cold";
      const std::string cmd = nav4d::bench::quoted(nav4d::bench::nav4d_cli()) + " stereo --quiet --left " +
                              nav4d::bench::quoted(d / "im0.png") + " --right " + nav4d::bench::quoted(d / "im1.png") +
                              " --calib " + nav4d::bench::quoted(d / "calib.txt") + " --max-disp " +
                              std::to_string(nd) + " --threads " + std::to_string(st.threads) + " --out " +
                              nav4d::bench::quoted(out);
      std::vector<double> compute, wall;
      for (int r = 0; r < cold; ++r) {
        fs::remove_all(out);
        const auto ms = nav4d::bench::run_process(cmd);
        const auto c = nav4d::bench::json_number(out / "summary.json", "compute_ms");
        if (!ms || !c) return 1;
        wall.push_back(*ms);
        compute.push_back(*c);
        const auto t0 = std::chrono::steady_clock::now();
        sgbm->compute(p.left, p.right, raw);
        sgbm_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      }
      fs::remove_all(out);
      const double sgbm_median = *nav4d::median(sgbm_ms), cold_median = *nav4d::median(compute);
      const double wall_median = *nav4d::median(wall);
      t_sgbm_median += sgbm_median;
      t_cold += cold_median;
      t_cold_wall += wall_median;
      char row[200];
      std::snprintf(row, sizeof row, "%-11s %6d | %12.1f | %13.1f %13.1f | %9.2fx", s.c_str(), nd, sgbm_median,
                    cold_median, wall_median, sgbm_median / cold_median);
      cold_rows.emplace_back(row);
    }
    sum_sgbm += es.bad2;
    sum_ours += eo.bad2;
    sum_sgbm_f += esf.bad2;
    sum_ours_f += eof.bad2;
    t_sgbm += best_sgbm;
    t_ours += best_ours;
  }
  const double n = static_cast<double>(scenes.size());
  // The 2001-2006 scenes (no calibration): disparity metrics only, same protocol.
  struct Old {
    std::string name;
    fs::path dir, left, right, gt, mask;
    double scale;
    int ndisp;
  };
  std::vector<Old> old;
  const fs::path v2 = data / "middlebury-v2/data/MiddV2";
  for (const std::string s : {"tsukuba", "venus", "teddy", "cones"}) {
    std::ifstream info(v2 / s / "info.txt");
    double scale = 0;
    int ndisp = 0;
    if (info >> scale >> ndisp)
      old.push_back({s, v2 / s, "imL.png", "imR.png", "groundtruth.png", "nonocc.png", scale, ndisp});
  }
  const fs::path m6 = data / "middlebury-2005-2006-third/MiddEval2";
  for (const std::string s : {"Aloe", "Baby1", "Books", "Reindeer"}) {
    if (fs::exists(m6 / s)) old.push_back({s, m6 / s, "view1.png", "view5.png", "disp1.png", "", 3.0, 80});
  }
  std::printf("\n2001-2006 scenes (v2: nonocc mask; 2005/2006: all pixels with ground truth)\n");
  for (const auto& o : old) {
    const StereoPair p = read_pair(o.dir / o.left, o.dir / o.right);
    const cv::Mat gt = read_disparity(o.dir / o.gt, o.scale);
    cv::Mat mask;
    if (!o.mask.empty()) mask = cv::imread((o.dir / o.mask).string(), cv::IMREAD_GRAYSCALE);
    const int nd = ((o.ndisp + 1 + 15) / 16) * 16;
    auto sgbm =
        cv::StereoSGBM::create(0, nd, 5, 8 * 5 * 5, 32 * 5 * 5, 1, 63, 10, 0, 0, cv::StereoSGBM::MODE_SGBM_3WAY);
    cv::Mat raw, ds;
    sgbm->compute(p.left, p.right, raw);
    raw.convertTo(ds, CV_32F, 1.0 / 16.0);
    ds.setTo(std::numeric_limits<float>::infinity(), raw < 0);
    SgmSettings st = base;
    st.num_disparities = nd;
    SgmMatcher m(st);
    const auto res = m.match(p.left, p.right);
    const auto es = evaluate_disparity(ds, gt, mask);
    const auto eo = evaluate_disparity(res.disparity, gt, mask);
    std::printf("%-11s %6d | sgbm bad-2 %6.2f | ours bad-2 %6.2f | ratio %.3f\n", o.name.c_str(), nd, es.bad2, eo.bad2,
                eo.bad2 / es.bad2);
  }

  std::printf(
      "average bad-2.0 nonocc: SGBM %.2f %%, nav4d %.2f %% (ratio %.3f); filled: SGBM %.2f %%, nav4d %.2f %% (ratio "
      "%.3f)\n",
      sum_sgbm / n, sum_ours / n, sum_ours / sum_sgbm, sum_sgbm_f / n, sum_ours_f / n, sum_ours_f / sum_sgbm_f);
  std::printf("total time: SGBM %.1f ms, nav4d %.1f ms, speed-up %.2fx (AVX2 kernels: %s, AVX-512 popcount: %s)\n",
              t_sgbm, t_ours, t_sgbm / t_ours, SgmMatcher::uses_avx2() ? "yes" : "no",
              SgmMatcher::uses_vector_popcount() ? "yes" : "no");
  if (cold > 0) {
    std::printf("\ncold: `nav4d stereo` on each pair, %d fresh processes (medians), against SGBM's warm median\n",
                cold);
    std::printf("%-11s %6s | %12s | %13s %13s | %10s\n", "scene", "ndisp", "sgbm_warm_ms", "cold_compute",
                "cold_wall_ms", "speedup");
    for (const auto& r : cold_rows) std::printf("%s\n", r.c_str());
    std::printf("cold total: SGBM warm %.1f ms, nav4d compute %.1f ms (speed-up %.2fx), process wall %.1f ms (%s)\n",
                t_sgbm_median, t_cold, t_sgbm_median / t_cold, t_cold_wall, nav4d::bench::nav4d_cli().c_str());
  }
  return 0;
}
