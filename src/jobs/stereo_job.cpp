/// @file
/// @brief `nav4d stereo` and `nav4d stereo-eval`.
#include "nav4d/jobs/stereo_job.hpp"

#include <algorithm>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/version.hpp"
#include "nav4d/image/png.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/runfolder/layout.hpp"
#include "nav4d/runfolder/stereo_folder.hpp"
#include "nav4d/sim/stereo_scene.hpp"
#include "nav4d/stereo/rectification.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
namespace sf = runfolder::stereo_files;
using nlohmann::json;
using runfolder::calib_json;
using runfolder::settings_json;
using runfolder::write_stereo_outputs;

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
    runfolder::StereoFolder folder(o.out_dir, st, o.clouds);
    std::vector<std::string> unreadable;
    const std::size_t limit = o.max_frames.value_or(pairs.size());
    const auto every = static_cast<std::size_t>(o.every);
    const std::size_t selected = std::min(limit, (pairs.size() + every - 1) / every);
    // Every selected pair, each decoded and rectified while the previous one is matched.
    std::vector<stereo::PairReader::Frame> chosen;
    for (std::size_t i = 0; i < pairs.size(); i += every) chosen.push_back(pairs[i]);
    stereo::PairReader reader(rect, std::move(chosen));
    while (folder.frames() < limit) {
      const auto next = reader.next();
      if (!next) break;
      if (!next->unreadable.empty()) {
        // A corrupt or truncated image: skip the pair, name it in summary.json.
        unreadable.push_back(next->problem);
        continue;
      }
      folder.add(next->t_ns, next->rectified, matcher.match(next->rectified.left, next->rectified.right));
      if (o.progress) o.progress(static_cast<double>(folder.frames()) / static_cast<double>(selected));
    }
    summary["input"] = {{"dataset", o.dataset->string()}, {"root", root.string()}};
    summary["calibration"] = calib_json(rect.calib());
    summary["settings"] = settings_json(st);
    summary["width"] = rect.size().width;
    summary["height"] = rect.size().height;
    summary["pairs_available"] = pairs.size();
    summary["skipped"] = {{"cam0_missing_images", cam0.missing_images},
                          {"cam1_missing_images", cam1.missing_images},
                          {"cam0_without_cam1", unmatched},
                          {"unreadable", unreadable}};
    if (folder.frames() == 0) throw NoResult("every selected pair of '" + root.string() + "' was unreadable");
    folder.finish(summary);
  }
  write_json(r.summary_json, summary);
  r.summary = std::move(summary);
  return r;
}

json simulated_stereo(const fs::path& dir) {
  const sim::RenderedPair rp = sim::default_stereo_view();
  stereo::StereoPair pair{rp.left, rp.right, sim::StereoRigModel{}.calib()};
  stereo::SgmSettings st;
  st.num_disparities = 64;  // depth >= f B / 64 = 0.72 m
  stereo::SgmMatcher matcher(st);
  const auto res = matcher.match(pair.left, pair.right);
  json j = write_stereo_outputs(dir, pair, res, st, true);
  image::write_png(dir / sf::kLeft, rp.left);
  image::write_png(dir / sf::kRight, rp.right);
  stereo::write_depth_png(dir / sf::kDepthTruth, rp.depth);
  const stereo::DepthErrors e = stereo::depth_errors(res.disparity, rp.depth, *pair.calib);
  j["source"] = "simulated textured room (sim::StereoScene::default_scene)";
  j["calibration"] = calib_json(*pair.calib);
  j["depth_error"] = runfolder::to_json(e);
  return j;
}

stereo::StereoMetrics stereo_evaluate(const StereoEvalOptions& o) {
  const cv::Mat est = stereo::read_disparity(o.estimate, 1.0);
  const cv::Mat gt = stereo::read_disparity(o.ground_truth, o.gt_scale);
  cv::Mat mask;
  if (o.mask) {
    mask = image::read_png(*o.mask, image::PngPixels::kGray8, "mask");
  }
  if (est.size() != gt.size()) {
    throw InvalidArgument("estimate " + o.estimate.string() + " is " + std::to_string(est.cols) + "x" +
                          std::to_string(est.rows) + " but ground truth " + o.ground_truth.string() + " is " +
                          std::to_string(gt.cols) + "x" + std::to_string(gt.rows));
  }
  const auto m = stereo::evaluate_disparity(est, gt, mask);
  if (o.json_out) write_json(*o.json_out, runfolder::to_json(m));
  return m;
}

}  // namespace nav4d::jobs
