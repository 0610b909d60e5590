/// @file
/// @brief `nav4d stereo` and `nav4d stereo-eval`.
#include "nav4d/jobs/stereo_job.hpp"

#include <algorithm>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/version.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/jobs/run_folder.hpp"
#include "nav4d/sim/stereo_scene.hpp"
#include "nav4d/stereo/rectification.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
namespace sf = stereo_files;
using nlohmann::json;

namespace {

json calib_json(const stereo::StereoCalib& c) {
  return {{"f_px", c.f}, {"cx_px", c.cx0}, {"cy_px", c.cy}, {"doffs_px", c.doffs}, {"baseline_m", c.baseline_m}};
}

json settings_json(const stereo::SgmSettings& s) {
  return {{"min_disparity", s.min_disparity},
          {"num_disparities", s.num_disparities},
          {"paths", s.paths},
          {"coarse_paths", s.coarse_paths},
          {"levels", s.levels},
          {"band", s.band},
          {"reject_band_edges", s.reject_band_edges},
          {"reject_range_ends", s.reject_range_ends},
          {"p1", s.p1},
          {"p2", s.p2},
          {"adaptive_p2", s.adaptive_p2},
          {"uniqueness_percent", s.uniqueness_percent},
          {"lr_max_diff", s.lr_max_diff},
          {"median", s.median},
          {"speckle_window", s.speckle_window},
          {"threads", s.threads},
          {"fill", s.fill},
          {"avx2", stereo::SgmMatcher::uses_avx2()},
          {"avx512_popcount", stereo::SgmMatcher::uses_vector_popcount()}};
}

}  // namespace

json write_stereo_outputs(const fs::path& dir, const stereo::StereoPair& pair, const stereo::DisparityResult& result,
                          const stereo::SgmSettings& settings, bool cloud) {
  ensure_directory(dir);
  const cv::Mat& d = result.disparity;
  stereo::write_pfm(dir / sf::kDisparityPfm, d);
  stereo::write_preview(dir / sf::kDisparityPng, d, settings.min_disparity,
                        settings.min_disparity + settings.num_disparities, "px");
  double dmin = 0, dmax = 0;
  {
    cv::Mat valid = d != std::numeric_limits<float>::infinity();
    if (cv::countNonZero(valid) > 0) cv::minMaxLoc(d, &dmin, &dmax, nullptr, nullptr, valid);
  }
  json j = {{"width", d.cols},
            {"height", d.rows},
            {"valid_share", result.valid_share},
            {"disparity_min_px", dmin},
            {"disparity_max_px", dmax},
            {"compute_ms", result.compute_ms},
            {"stage_ms",
             {{"cost", result.cost_ms},
              {"aggregate", result.aggregate_ms},
              {"select", result.select_ms},
              {"filter", result.filter_ms}}},
            {"files", {sf::kDisparityPfm.name, sf::kDisparityPng.name}}};
  if (pair.calib) {
    const cv::Mat depth = stereo::depth_from_disparity(d, *pair.calib);
    stereo::write_depth_png(dir / sf::kDepthPng, depth);
    const auto [zmin, zmax] = stereo::preview_range(depth);
    stereo::write_preview(dir / sf::kDepthPreview, depth, zmin, zmax, "m");
    j["files"].push_back(sf::kDepthPng.name);
    j["files"].push_back(sf::kDepthPreview.name);
    j["depth_min_m"] = zmin;
    j["depth_p99_m"] = zmax;
    if (cloud) {
      j["cloud_points"] = stereo::write_ply(dir / sf::kCloud, depth, pair.left, *pair.calib);
      j["files"].push_back(sf::kCloud.name);
    }
  }
  return j;
}

StereoResult stereo(const StereoOptions& o) {
  if (o.dataset.has_value() == (o.left.has_value() || o.right.has_value())) {
    throw InvalidArgument("give either --left and --right, or --dataset (not both)");
  }
  if (!o.dataset && !(o.left && o.right)) throw InvalidArgument("--left needs --right and vice versa");
  if (o.every < 1) throw InvalidArgument("--every = " + std::to_string(o.every) + " must be >= 1");
  if (o.max_disp && *o.max_disp <= 0) {
    throw InvalidArgument("--max-disp = " + std::to_string(*o.max_disp) + " must be > 0");
  }
  stereo::SgmSettings st = o.matcher;
  json summary = {{"nav4d_version", version()}};
  StereoResult r;
  r.summary_json = o.out_dir / sf::kSummary;
  if (!o.dataset) {
    const stereo::StereoPair pair = stereo::read_pair(*o.left, *o.right, o.calib);
    if (o.max_disp)
      st.num_disparities = *o.max_disp;
    else if (pair.calib && pair.calib->ndisp > 0)
      st.num_disparities = pair.calib->ndisp;
    st.validate(pair.left.size());
    stereo::SgmMatcher matcher(st);
    const auto res = matcher.match(pair.left, pair.right);
    ensure_directory(o.out_dir);
    summary["input"] = {
        {"left", o.left->string()}, {"right", o.right->string()}, {"calib", o.calib ? o.calib->string() : ""}};
    if (pair.calib) summary["calibration"] = calib_json(*pair.calib);
    summary["settings"] = settings_json(st);
    summary.update(write_stereo_outputs(o.out_dir, pair, res, st, o.clouds));
    if (o.progress) o.progress(1.0);
  } else {
    const fs::path root = io::find_stereo_root(*o.dataset);
    const io::CameraFolder cam0 = io::read_camera_folder(root / "cam0");
    const io::CameraFolder cam1 = io::read_camera_folder(root / "cam1");
    const stereo::Rectifier rect(cam0.sensor, cam1.sensor);
    std::size_t unmatched = 0;
    const std::vector<stereo::PairReader::Frame> pairs = stereo::matched_frames(cam0, cam1, &unmatched);
    if (pairs.empty())
      throw NoResult("no stereo pair in '" + root.string() + "': cam0 and cam1 share no timestamp with an image");
    st.num_disparities = o.max_disp.value_or(st.num_disparities);
    st.validate(rect.size());
    stereo::SgmMatcher matcher(st);
    ensure_directory(o.out_dir);
    json frames = json::array();
    std::vector<std::string> unreadable;
    double total_ms = 0.0, valid = 0.0;
    std::size_t done = 0;
    const std::size_t limit = o.max_frames.value_or(pairs.size());
    const auto every = static_cast<std::size_t>(o.every);
    const std::size_t selected = std::min(limit, (pairs.size() + every - 1) / every);
    // Every selected pair, each decoded and rectified while the previous one is matched.
    std::vector<stereo::PairReader::Frame> chosen;
    for (std::size_t i = 0; i < pairs.size(); i += every) chosen.push_back(pairs[i]);
    stereo::PairReader reader(rect, std::move(chosen));
    while (done < limit) {
      const auto next = reader.next();
      if (!next) break;
      if (!next->unreadable.empty()) {
        // A corrupt or truncated image: skip the pair, name it in summary.json.
        unreadable.push_back("cannot decode image '" + next->unreadable.string() + "' (unreadable or truncated)");
        continue;
      }
      const stereo::StereoPair& pr = next->rectified;
      const auto res = matcher.match(pr.left, pr.right);
      const std::string name = std::to_string(next->t_ns);
      json fj = write_stereo_outputs(o.out_dir / sf::kFrames / name, pr, res, st, o.clouds);
      fj["t_ns"] = next->t_ns;
      fj["dir"] = std::string(sf::kFrames.name) + "/" + name;
      frames.push_back(fj);
      total_ms += res.compute_ms;
      valid += res.valid_share;
      ++done;
      if (o.progress) o.progress(static_cast<double>(done) / static_cast<double>(selected));
    }
    summary["input"] = {{"dataset", o.dataset->string()}, {"root", root.string()}};
    summary["calibration"] = calib_json(rect.calib());
    summary["settings"] = settings_json(st);
    summary["width"] = rect.size().width;
    summary["height"] = rect.size().height;
    summary["pairs_available"] = pairs.size();
    summary["frames_matched"] = done;
    summary["skipped"] = {{"cam0_missing_images", cam0.missing_images},
                          {"cam1_missing_images", cam1.missing_images},
                          {"cam0_without_cam1", unmatched},
                          {"unreadable", unreadable}};
    summary["compute_ms"] = total_ms;
    if (done == 0) throw NoResult("every selected pair of '" + root.string() + "' was unreadable");
    summary["compute_ms_per_frame"] = total_ms / static_cast<double>(done);
    summary["valid_share"] = valid / static_cast<double>(done);
    summary["frames"] = frames;
  }
  write_json(r.summary_json, summary);
  r.summary = std::move(summary);
  return r;
}

json simulated_stereo(const fs::path& dir) {
  const sim::StereoScene scene = sim::StereoScene::default_scene();
  const sim::StereoRigModel rig;
  const Eigen::Isometry3d pose = sim::look_at({-2.0, -0.3, 1.4}, {3.0, 0.3, 0.9});
  const sim::RenderedPair rp = sim::render_stereo(scene, rig, pose);
  stereo::StereoPair pair;
  pair.left = rp.left;
  pair.right = rp.right;
  pair.calib = stereo::StereoCalib{rig.f, rig.cx, rig.cy, 0.0, rig.baseline_m, 0};
  stereo::SgmSettings st;
  st.num_disparities = 64;  // depth >= f B / 64 = 0.72 m
  stereo::SgmMatcher matcher(st);
  const auto res = matcher.match(pair.left, pair.right);
  json j = write_stereo_outputs(dir, pair, res, st, true);
  stereo::write_png(dir / sf::kLeft, rp.left);
  stereo::write_png(dir / sf::kRight, rp.right);
  stereo::write_depth_png(dir / sf::kDepthTruth, rp.depth);
  const stereo::DepthErrors e = stereo::depth_errors(res.disparity, rp.depth, *pair.calib);
  j["source"] = "simulated textured room (sim::StereoScene::default_scene)";
  j["calibration"] = calib_json(*pair.calib);
  j["depth_error"] = {{"median_abs_m", e.median_abs_m},
                      {"median_rel", e.median_rel},
                      {"share_within_5pc", e.share_within_5pc},
                      {"bad2_percent", e.bad2_percent}};
  return j;
}

stereo::StereoMetrics stereo_evaluate(const StereoEvalOptions& o) {
  const cv::Mat est = stereo::read_disparity(o.estimate, 1.0);
  const cv::Mat gt = stereo::read_disparity(o.ground_truth, o.gt_scale);
  cv::Mat mask;
  if (o.mask) {
    if (!fs::exists(*o.mask)) throw IoError("mask '" + o.mask->string() + "' does not exist");
    mask = cv::imread(o.mask->string(), cv::IMREAD_GRAYSCALE);
    if (mask.empty()) throw IoError("cannot decode mask '" + o.mask->string() + "'");
  }
  if (est.size() != gt.size()) {
    throw InvalidArgument("estimate " + o.estimate.string() + " is " + std::to_string(est.cols) + "x" +
                          std::to_string(est.rows) + " but ground truth " + o.ground_truth.string() + " is " +
                          std::to_string(gt.cols) + "x" + std::to_string(gt.rows));
  }
  const auto m = stereo::evaluate_disparity(est, gt, mask);
  if (o.json_out) write_json(*o.json_out, to_json(m));
  return m;
}

json to_json(const stereo::StereoMetrics& m) {
  return {{"bad0.5_percent", m.bad05}, {"bad1_percent", m.bad1},       {"bad2_percent", m.bad2},
          {"bad4_percent", m.bad4},    {"invalid_percent", m.invalid}, {"density_percent", m.density},
          {"avg_error_px", m.avg_err}, {"rms_error_px", m.rms_err},    {"evaluated_pixels", m.evaluated}};
}

}  // namespace nav4d::jobs
