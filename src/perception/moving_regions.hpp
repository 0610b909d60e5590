/// @file
/// @brief The moving regions of a frame (private to the perception module): the moving mask's
/// connected regions placed in the world, without tracking (region_tracker.hpp joins them to
/// tracks).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "nav4d/perception/perceiver.hpp"
#include "nav4d/perception/perception_settings.hpp"
#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::perception::detail {

/// The moving mask opened (3x3), its 8-connected regions of at least the settings'
/// min_region_share of the image placed in the world: centroid and radius from the object's
/// points (near the region's median depth), world velocity the median unexplained change of the
/// region, velocity relative to the robot plainly and by the Lorentz transformation (Eq. 9).
/// `moving` keeps the regions' pixels; regions without a pixel with a depth are dropped. The
/// regions' `track` stays -1.
[[nodiscard]] std::vector<Region> find_moving_regions(cv::Mat& moving, const cv::Mat& depth,
                                                      const cv::Mat& unexplained_flow, const Eigen::Isometry3d& t_wc,
                                                      const Eigen::Vector3d& v_robot, const stereo::StereoCalib& calib,
                                                      const PerceptionSettings& s);

}  // namespace nav4d::perception::detail
