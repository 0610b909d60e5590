/// @file
/// @brief One self-contained HTML report per run: the pictures (embedded, no network, no external
/// files), the summary figures, a 3-D trajectory view to rotate and zoom with the mouse, and a
/// timeline slider that moves a marker to the pose at time t in every view at once.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "nav4d/viz/pictures.hpp"

namespace nav4d::viz {

/// Pictures without a timeline marker under one heading.
struct ImageSection {
  std::string heading;
  std::vector<std::pair<std::string, std::filesystem::path>> images;  ///< (title, file): PNG or SVG
};

struct ReportInput {
  std::string title = "nav4d run";
  std::vector<std::pair<std::string, std::string>> figures;  ///< key figures (label, value with unit), a table
  std::vector<double> times;                                 ///< report times, s since start
  std::vector<Eigen::Vector3d> positions;                    ///< pose at each report time (3-D view)
  std::vector<Eigen::Vector3d> landmarks;                    ///< visual fixed points (3-D view), world frame
  std::vector<Picture> pictures;                             ///< with marker_px per report time (or none)
  std::vector<ImageSection> image_sections;                  ///< more pictures without marker, a section each
  /// Pictures that change with the timeline: per time (s since start, as `times`) one picture
  /// for each of `timed_titles`; the report shows the set at or before the slider's time.
  std::vector<std::string> timed_titles;
  std::vector<std::pair<double, std::vector<std::filesystem::path>>> timed;
};

/// Writes the report atomically. Throws IoError if a picture cannot be read.
void write_report(const std::filesystem::path& file, const ReportInput& input);

}  // namespace nav4d::viz
