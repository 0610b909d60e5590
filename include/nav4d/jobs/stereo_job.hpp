/// @file
/// @brief `nav4d stereo` and `nav4d stereo-eval` as library calls.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>

#include <nlohmann/json.hpp>

#include "nav4d/stereo/sgm_matcher.hpp"
#include "nav4d/stereo/stereo_io.hpp"
#include "nav4d/stereo/stereo_metrics.hpp"

namespace nav4d::jobs {

struct StereoOptions {
  /// Either a rectified pair (left, right, optional Middlebury calib.txt) ...
  std::optional<std::filesystem::path> left, right, calib;
  /// ... or an ASL/EuRoC recording with cam0/ and cam1/ (rectified here).
  std::optional<std::filesystem::path> dataset;
  std::filesystem::path out_dir = "nav4d-stereo";
  stereo::SgmSettings matcher;
  /// Disparity levels; default: calib.txt's ndisp, else matcher.num_disparities.
  std::optional<int> max_disp;
  int every = 1;                          ///< dataset: match every N-th frame pair
  std::optional<std::size_t> max_frames;  ///< dataset: stop after this many pairs
  bool clouds = true;                     ///< write cloud.ply where depth is known
  std::function<void(double)> progress;
};

struct StereoResult {
  std::filesystem::path summary_json;
  nlohmann::json summary;
};

/// Matches one pair or every pair of a dataset; writes disparity.pfm, disparity.png and, with
/// calibration, depth.png, depth_preview.png, cloud.ply (per frame under frames/<t_ns>/ for a
/// dataset), and summary.json. Every file is written atomically.
[[nodiscard]] StereoResult stereo(const StereoOptions& options);

/// The built-in default's depth: renders the simulator's scene as a rectified pair, matches it,
/// writes the outputs into `dir` (as write_stereo_outputs, plus left.png, right.png and
/// depth_truth.png) and returns its summary entry with the depth errors against the truth.
nlohmann::json simulated_stereo(const std::filesystem::path& dir);

struct StereoEvalOptions {
  std::filesystem::path estimate;             ///< PFM (or PNG / gt_scale)
  std::filesystem::path ground_truth;         ///< PFM or PNG
  std::optional<std::filesystem::path> mask;  ///< evaluated where 255
  double gt_scale = 1.0;                      ///< PNG value per pixel of disparity
  std::optional<std::filesystem::path> json_out;
};
/// `nav4d stereo-eval`: Middlebury metrics of an estimate against ground truth.
[[nodiscard]] stereo::StereoMetrics stereo_evaluate(const StereoEvalOptions& options);

}  // namespace nav4d::jobs
