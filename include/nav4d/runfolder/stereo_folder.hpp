/// @file
/// @brief A stereo output folder (`nav4d stereo --out DIR`, each frame of a dataset, a run's
/// stereo/): the files of a matched pair and the summary entries that describe them.
#pragma once

#include <cstdint>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "nav4d/stereo/sgm_matcher.hpp"
#include "nav4d/stereo/stereo_io.hpp"
#include "nav4d/stereo/stereo_metrics.hpp"

namespace nav4d::runfolder {

/// Writes the outputs of one matched pair into `dir` (disparity.pfm and its preview; with the
/// pair's calibration depth.png, depth_preview.png and, if `cloud`, cloud.ply); returns its
/// summary entry (size, valid share, ranges, stage times, the files).
nlohmann::json write_stereo_outputs(const std::filesystem::path& dir, const stereo::StereoPair& pair,
                                    const stereo::DisparityResult& result, const stereo::SgmSettings& settings,
                                    bool cloud);

/// The summary's "calibration" of a rectified pair.
[[nodiscard]] nlohmann::json calib_json(const stereo::StereoCalib& c);
/// The summary's "settings" of the matcher (and the vector kernels it runs on this CPU).
[[nodiscard]] nlohmann::json settings_json(const stereo::SgmSettings& s);
/// Middlebury metrics as `nav4d stereo-eval --json` writes them.
[[nodiscard]] nlohmann::json to_json(const stereo::StereoMetrics& m);
/// Depth errors against exact truth (the summary's "depth_error" of the built-in default).
[[nodiscard]] nlohmann::json to_json(const stereo::DepthErrors& e);

/// The frames of a stereo dataset matched into DIR/frames/<t_ns>/ (write_stereo_outputs each),
/// with the summary's per-frame entries and means.
class StereoFolder {
 public:
  StereoFolder(std::filesystem::path dir, stereo::SgmSettings settings, bool clouds);
  /// Writes the outputs of one matched pair stamped `t_ns`.
  void add(std::int64_t t_ns, const stereo::StereoPair& pair, const stereo::DisparityResult& result);
  [[nodiscard]] std::size_t frames() const { return done_; }
  /// Adds "frames_matched", "compute_ms", "compute_ms_per_frame", "valid_share" and "frames" to
  /// `summary`; frames() >= 1.
  void finish(nlohmann::json& summary) const;

 private:
  std::filesystem::path dir_;
  stereo::SgmSettings settings_;
  bool clouds_;
  nlohmann::json frames_ = nlohmann::json::array();
  double total_ms_ = 0.0, valid_ = 0.0;
  std::size_t done_ = 0;
};

}  // namespace nav4d::runfolder
