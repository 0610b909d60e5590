/// @file
/// @brief The pictures of a run: the Schlingel diagram (four axes zeta, x, y, z in one plane,
/// orientation and velocity arrows), the Euclidean views of the paper's Figure 1 (oblique, top,
/// side), time series of the 4D quantities, and a plan among moving obstacles. Each drawing
/// reports where the pose at every report time lands in its pixels (for the report's timeline
/// marker) and what it drew (for tests).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/planning/planner.hpp"
#include "nav4d/viz/canvas.hpp"

namespace nav4d::viz {

/// What a drawing contains.
struct DrawStats {
  int orientation_arrows = 0;
  int velocity_arrows = 0;
  int highlighted_arrows = 0;  ///< velocity arrows at the run's top speed (yellow)
  int rest_samples_without_arrow = 0;
  int axes = 0;
  int legend_entries = 0;
  int dots = 0;
  std::size_t line_points = 0;                ///< points of all polylines drawn (bounded for any length)
  std::vector<Eigen::Vector2d> value_ranges;  ///< time series: per panel, lowest and highest value drawn
};

struct Picture {
  std::filesystem::path file;
  std::string title;
  int width = 0, height = 0;
  std::vector<Eigen::Vector2d> marker_px;  ///< per report time; empty if the view has no marker
  DrawStats stats;
};

/// The report's time grid: up to n poses evenly spread in time, first and last included.
[[nodiscard]] std::vector<std::size_t> report_samples(const std::vector<imu::Pose4D>& poses, std::size_t n = 400);

struct SchlingelOptions {
  double c = 1.0;            ///< speed of light of the run (zeta = c t)
  int arrows = 28;           ///< about this many arrow positions, evenly in time, ends included
  double rest_speed = 0.02;  ///< below this (or flagged at rest) no velocity arrow
  double top_share = 0.95;   ///< speeds >= this share of the maximum are highlighted
};
/// The Schlingel diagram (SVG, PDF or PNG by extension).
Picture draw_schlingel(const std::vector<imu::Pose4D>& poses, const std::vector<std::size_t>& samples,
                       const std::filesystem::path& file, const SchlingelOptions& options = {});

enum class EuclideanView { kOblique, kTop, kSide };
/// Figure 1: positions as red dots, black orientation arrows, x/y/z in metres.
Picture draw_euclidean(const std::vector<imu::Pose4D>& poses, const std::vector<std::size_t>& samples,
                       const std::filesystem::path& file, EuclideanView view, double azimuth_deg = -60.0,
                       double elevation_deg = 25.0);

/// Speed, Gamma, T_zeta, the six rotation angles, rest and rejection flags over t.
Picture draw_time_series(const std::vector<imu::Pose4D>& poses, const std::vector<std::size_t>& samples,
                         const std::filesystem::path& file);

/// One GNSS fix as the picture shows it: ENU position in the run's frame, and whether the fusion
/// used it (else gated out or inside an outage).
struct FixMark {
  double t_s = 0.0;  ///< seconds on the recording's clock (the poses' clock)
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  bool used = true;
};
/// GPS as the reference: the fused track over the fixes (top view, equal scale, a scale bar) and,
/// below, the horizontal distance of each fix from the track over time, with the horizontal error
/// against `reference` (ENU, same frame) when one is given.
Picture draw_gnss(const std::vector<imu::Pose4D>& poses, const std::vector<FixMark>& fixes,
                  const std::vector<Eigen::Vector3d>& reference, const std::vector<double>& reference_t_s,
                  const std::filesystem::path& file);

/// A plan among the obstacles' space-time tubes: x-y with time as colour (`file_xy`) and the
/// x-t / y-t view (`file_xt`); markers at the trajectory samples `samples` (indices). At most
/// kPlanObstaclesDrawn obstacles are drawn, those that come nearest the robot (the rest are counted
/// in the titles), so that a crowd of 100 000 keeps the pictures and the report small.
inline constexpr std::size_t kPlanObstaclesDrawn = 100;
std::vector<Picture> draw_plan(const planning::Scenario& scenario, const planning::Plan& plan,
                               const std::vector<std::size_t>& samples, const std::filesystem::path& file_xy,
                               const std::filesystem::path& file_xt);

}  // namespace nav4d::viz
