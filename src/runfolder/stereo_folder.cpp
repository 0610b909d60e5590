/// @file
/// @brief The files of a matched stereo pair and their summary entries.
#include "nav4d/runfolder/stereo_folder.hpp"

#include <limits>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/runfolder/layout.hpp"

namespace nav4d::runfolder {
namespace fs = std::filesystem;
namespace sf = stereo_files;
using nlohmann::json;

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
    // Depth exists where d + doffs > 0: a doffs below minus the disparities leaves none.
    const double depth_share = static_cast<double>(cv::countNonZero(depth != std::numeric_limits<float>::infinity())) /
                               static_cast<double>(std::max(1, depth.rows * depth.cols));
    j["depth_valid_share"] = depth_share;
    if (result.valid_share > 0.0 && depth_share < 0.5 * result.valid_share) {
      j["warnings"] = {"calibration: doffs = " + fmt_num(pair.calib->doffs) + " px leaves d + doffs <= 0 at " +
                       fmt_num(100.0 * (1.0 - depth_share / result.valid_share), 3) +
                       " % of the matched pixels, which get no depth (depth.png 0 there): check doffs in calib.txt"};
    }
    if (cloud) {
      j["cloud_points"] = stereo::write_ply(dir / sf::kCloud, depth, pair.left, *pair.calib);
      j["files"].push_back(sf::kCloud.name);
    }
  }
  return j;
}

json to_json(const stereo::StereoMetrics& m) {
  return {{"bad0.5_percent", m.bad05}, {"bad1_percent", m.bad1},       {"bad2_percent", m.bad2},
          {"bad4_percent", m.bad4},    {"invalid_percent", m.invalid}, {"density_percent", m.density},
          {"avg_error_px", m.avg_err}, {"rms_error_px", m.rms_err},    {"evaluated_pixels", m.evaluated}};
}

json to_json(const stereo::DepthErrors& e) {
  return {{"median_abs_m", e.median_abs_m},
          {"median_rel", e.median_rel},
          {"share_within_5pc", e.share_within_5pc},
          {"bad2_percent", e.bad2_percent}};
}

StereoFolder::StereoFolder(fs::path dir, stereo::SgmSettings settings, bool clouds)
    : dir_(std::move(dir)), settings_(std::move(settings)), clouds_(clouds) {
  ensure_directory(dir_);
}

void StereoFolder::add(std::int64_t t_ns, const stereo::StereoPair& pair, const stereo::DisparityResult& result) {
  const std::string name = std::to_string(t_ns);
  json fj = write_stereo_outputs(dir_ / sf::kFrames / name, pair, result, settings_, clouds_);
  fj["t_ns"] = t_ns;
  fj["dir"] = std::string(sf::kFrames.name) + "/" + name;
  frames_.push_back(std::move(fj));
  total_ms_ += result.compute_ms;
  valid_ += result.valid_share;
  ++done_;
}

void StereoFolder::finish(json& summary) const {
  summary["frames_matched"] = done_;
  summary["compute_ms"] = total_ms_;
  summary["compute_ms_per_frame"] = total_ms_ / static_cast<double>(done_);
  summary["valid_share"] = valid_ / static_cast<double>(done_);
  summary["frames"] = frames_;
}

}  // namespace nav4d::runfolder
