/// @file
/// @brief `nav4d stereo` (depth from a rectified pair or an ASL recording's cameras) and
/// `nav4d stereo-eval` (Middlebury metrics).
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "nav4d/jobs/stereo_job.hpp"
#include "progress.hpp"

namespace nav4d::cli {

void add_stereo(CLI::App& app, Registry& registry) {
  struct Args {
    std::string left, right, calib, dataset, out = "nav4d-stereo";
    std::optional<int> max_disp;  // unset: calib.txt's ndisp, else 64
    int every = 1;
    std::size_t max_frames = 0;
    int paths = stereo::SgmSettings{}.paths;
    int coarse_paths = stereo::SgmSettings{}.coarse_paths;
    int levels = stereo::SgmSettings{}.levels;
    int band = stereo::SgmSettings{}.band;
    stereo::RightView right_view = stereo::SgmSettings{}.right_view;
    int threads = 2;
    bool fill = false;
    bool keep_range_ends = false;
    bool no_cloud = false;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub =
      app.add_subcommand("stereo", "Disparity, depth and point cloud from a rectified stereo pair or an ASL recording");
  sub->add_option("--left", a->left, "left image (rectified)");
  sub->add_option("--right", a->right, "right image (rectified)");
  sub->add_option("--calib", a->calib, "Middlebury calib.txt (gives depth and cloud)");
  sub->add_option("--dataset", a->dataset, "ASL/EuRoC recording with cam0/ and cam1/ (rectified here)");
  sub->add_option("--max-disp", a->max_disp, "disparity levels (default: calib ndisp, else 64)");
  sub->add_option("--out", a->out, "output folder")->capture_default_str();
  sub->add_option("--every", a->every, "dataset: match every N-th pair")->capture_default_str();
  sub->add_option("--max-frames", a->max_frames, "dataset: at most this many pairs (0 = all)");
  sub->add_option("--paths", a->paths, "aggregation paths, 4 or 8")
      ->check(CLI::IsMember({4, 8}))
      ->capture_default_str();
  sub->add_option("--coarse-paths", a->coarse_paths, "aggregation paths at the coarsest level, 4 or 8 (0: as --paths)")
      ->check(CLI::IsMember({0, 4, 8}))
      ->capture_default_str();
  sub->add_option("--levels", a->levels,
                  "coarse-to-fine levels: 0 searches every disparity at full size; L searches them at 1/2^L, then a "
                  "band per pixel")
      ->check(CLI::Range(0, 4))
      ->capture_default_str();
  sub->add_option("--band", a->band, "disparities searched per pixel at the refined levels (multiple of 16)")
      ->capture_default_str();
  add_enum_option(sub, "--right-view", a->right_view, stereo::kRightViewNames,
                  "left-right check against each right pixel's own minimum (search) or the left winners (left, as "
                  "StereoSGBM)");
  sub->add_option("--threads", a->threads, "worker threads")->capture_default_str();
  sub->add_flag("--fill", a->fill, "fill invalid pixels from the background neighbour");
  sub->add_flag("--keep-range-ends", a->keep_range_ends,
                "keep winners at the last disparity of the range (by default invalid: the point may be nearer)");
  sub->add_flag("--no-cloud", a->no_cloud, "do not write cloud.ply");
  sub->add_flag("--quiet", a->quiet, "no progress bar");
  registry.add(sub, [a] {
    jobs::StereoOptions o;
    if (!a->left.empty()) o.left = a->left;
    if (!a->right.empty()) o.right = a->right;
    if (!a->calib.empty()) o.calib = a->calib;
    if (!a->dataset.empty()) o.dataset = a->dataset;
    o.max_disp = a->max_disp;  // checked by the job
    if (a->max_frames != 0) o.max_frames = a->max_frames;
    o.out_dir = a->out;
    o.every = a->every;
    o.matcher.paths = a->paths;
    o.matcher.coarse_paths = a->coarse_paths;
    o.matcher.levels = a->levels;
    o.matcher.band = a->band;
    o.matcher.right_view = a->right_view;
    o.matcher.threads = a->threads;
    o.matcher.fill = a->fill;
    o.matcher.reject_range_ends = !a->keep_range_ends;
    o.clouds = !a->no_cloud;
    if (o.dataset) o.progress = make_progress("nav4d stereo", a->quiet);
    const auto r = jobs::stereo(o);
    const auto& s = r.summary;
    if (o.dataset) {
      std::cout << "matched " << s["frames_matched"].get<std::size_t>() << " pairs, " << std::fixed
                << std::setprecision(1) << s["compute_ms_per_frame"].get<double>() << " ms per pair, valid "
                << 100.0 * s["valid_share"].get<double>() << " %\n";
    } else {
      std::cout << s["width"].get<int>() << "x" << s["height"].get<int>() << ", valid " << std::fixed
                << std::setprecision(1) << 100.0 * s["valid_share"].get<double>() << " %, ";
      if (s.contains("depth_valid_share"))
        std::cout << "depth " << 100.0 * s["depth_valid_share"].get<double>() << " %, ";
      std::cout << s["compute_ms"].get<double>() << " ms\n";
      if (s.contains("warnings"))
        for (const auto& w : s["warnings"]) std::cerr << "nav4d: warning: " << w.get<std::string>() << "\n";
    }
    std::cout << "wrote " << r.summary_json.parent_path().string() << "/\n";
    return 0;
  });
}

void add_stereo_eval(CLI::App& app, Registry& registry) {
  struct Args {
    std::string est, gt, mask, json;
    double gt_scale = 1.0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub =
      app.add_subcommand("stereo-eval", "Middlebury metrics (bad-0.5/1/2/4, density, errors) of a disparity map");
  sub->add_option("est", a->est, "estimated disparity (PFM)")->required();
  sub->add_option("gt", a->gt, "ground-truth disparity (PFM or PNG)")->required();
  sub->add_option("--mask", a->mask, "evaluate where this mask is 255 (e.g. mask0nocc.png)");
  sub->add_option("--gt-scale", a->gt_scale, "PNG ground truth: stored value per pixel of disparity")
      ->capture_default_str();
  sub->add_option("--json", a->json, "also write the figures to this JSON file");
  registry.add(sub, [a] {
    jobs::StereoEvalOptions o;
    o.estimate = a->est;
    o.ground_truth = a->gt;
    if (!a->mask.empty()) o.mask = a->mask;
    o.gt_scale = a->gt_scale;
    if (!a->json.empty()) o.json_out = a->json;
    const auto m = jobs::stereo_evaluate(o);
    std::cout << std::fixed << std::setprecision(2) << "bad-0.5 " << m.bad05 << " %\nbad-1.0 " << m.bad1
              << " %\nbad-2.0 " << m.bad2 << " %\nbad-4.0 " << m.bad4 << " %\ninvalid " << m.invalid << " %\ndensity "
              << m.density << " %\navg error " << m.avg_err << " px\nrms error " << m.rms_err << " px\nevaluated "
              << m.evaluated << " px\n";
    return 0;
  });
}

}  // namespace nav4d::cli
