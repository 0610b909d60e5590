/// @file
/// @brief The moving regions of a frame.
#include "perception/moving_regions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "nav4d/core/error.hpp"
#include "nav4d/core/statistics.hpp"
#include "nav4d/spacetime/lorentz.hpp"
#include "perception/pixel_maps.hpp"

namespace nav4d::perception::detail {
namespace {

/// The upper median (0 for an empty set), reordering `v`.
template <class T>
double median_of(std::vector<T>& v) {
  return upper_median_inplace(v).value_or(0.0);
}

/// A pixel of a region with a depth.
struct RegionPoint {
  Eigen::Vector3d p_w;
  float z;         // depth in the camera
  cv::Vec3f flow;  // unexplained change, m/s (NaN: none)
};

/// The points of region `label` (within `bbox` of `labels`) that have a depth, in the world; the
/// region's pixels set in `kept`.
std::vector<RegionPoint> region_points(const cv::Mat& labels, int label, const cv::Rect& bbox, const cv::Mat& depth,
                                       const cv::Mat& unexplained_flow, const Eigen::Isometry3d& t_wc,
                                       const BackProjector& backproject, cv::Mat& kept) {
  std::vector<RegionPoint> pts;
  for (int v = bbox.y; v < bbox.y + bbox.height; ++v) {
    for (int u = bbox.x; u < bbox.x + bbox.width; ++u) {
      if (labels.at<int>(v, u) != label) continue;
      kept.at<std::uint8_t>(v, u) = 255;
      // The opening's dilation can add pixels without depth: in the mask, not in the region's
      // points (an infinite point would poison the medians and the radius).
      const float z = depth.at<float>(v, u);
      if (!std::isfinite(z)) continue;
      pts.push_back({t_wc * backproject(u, v, z), z, unexplained_flow.at<cv::Vec3f>(v, u)});
    }
  }
  return pts;
}

/// The region's centroid, radius and world velocity from its points (not empty).
/// The object is the region's points near its median depth (within `depth_window` of it): a
/// moving object's mask also holds background it has just uncovered (whose depth changed by its
/// passing), metres behind it, which would inflate the radius (4.5 m for a sphere of 0.45 m in
/// the default run) and bend the centroid. The velocity stays the median over the whole region.
void place_region(Region& reg, const std::vector<RegionPoint>& pts, double depth_window) {
  std::vector<float> zs;
  for (const auto& q : pts) zs.push_back(q.z);
  const double z_med = median_of(zs);
  const double window = depth_window * z_med;
  std::vector<double> px, py, pz, vx, vy, vz;
  for (const auto& q : pts) {
    if (std::isfinite(q.flow[0])) {
      vx.push_back(q.flow[0]);
      vy.push_back(q.flow[1]);
      vz.push_back(q.flow[2]);
    }
    if (std::abs(static_cast<double>(q.z) - z_med) > window) continue;
    px.push_back(q.p_w.x());
    py.push_back(q.p_w.y());
    pz.push_back(q.p_w.z());
  }
  reg.object_pixels = px.size();
  std::vector<double> cxs = px, cys = py, czs = pz;
  reg.centroid_w = Eigen::Vector3d(median_of(cxs), median_of(cys), median_of(czs));
  reg.velocity_w = Eigen::Vector3d(median_of(vx), median_of(vy), median_of(vz));
  std::vector<double> rad;
  for (std::size_t i = 0; i < px.size(); ++i)
    rad.push_back(std::hypot(px[i] - reg.centroid_w.x(), py[i] - reg.centroid_w.y()));
  std::sort(rad.begin(), rad.end());
  reg.radius_m = rad.empty() ? 0.0 : rad[static_cast<std::size_t>(0.9 * static_cast<double>(rad.size() - 1))];
}

/// The region's velocity relative to the robot: plain, and in the robot's frame by the Lorentz
/// transformation (NaN and flagged superluminal where a speed reaches c).
void relative_velocities(Region& reg, const Eigen::Vector3d& v_robot, double c) {
  reg.relative_plain = reg.velocity_w - v_robot;
  try {
    reg.relative_lorentz = spacetime::relative_velocity(reg.velocity_w, v_robot, c);
  } catch (const SuperluminalError&) {
    // v >= c: the transformation is undefined; say so instead of a number.
    reg.relative_lorentz = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    reg.superluminal = true;
  }
}

}  // namespace

std::vector<Region> find_moving_regions(cv::Mat& moving, const cv::Mat& depth, const cv::Mat& unexplained_flow,
                                        const Eigen::Isometry3d& t_wc, const Eigen::Vector3d& v_robot,
                                        const stereo::StereoCalib& calib, const PerceptionSettings& s) {
  const int W = depth.cols, H = depth.rows;
  const BackProjector backproject(calib);
  cv::morphologyEx(moving, moving, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  cv::Mat labels, stats, cents;
  const int n = cv::connectedComponentsWithStats(moving, labels, stats, cents, 8, CV_32S);
  const auto min_px = static_cast<int>(s.min_region_share * W * H);
  cv::Mat kept = cv::Mat::zeros(H, W, CV_8U);
  std::vector<Region> regions;
  for (int l = 1; l < n; ++l) {
    if (stats.at<int>(l, cv::CC_STAT_AREA) < std::max(1, min_px)) continue;
    Region reg;
    reg.bbox = cv::Rect(stats.at<int>(l, cv::CC_STAT_LEFT), stats.at<int>(l, cv::CC_STAT_TOP),
                        stats.at<int>(l, cv::CC_STAT_WIDTH), stats.at<int>(l, cv::CC_STAT_HEIGHT));
    const std::vector<RegionPoint> pts =
        region_points(labels, l, reg.bbox, depth, unexplained_flow, t_wc, backproject, kept);
    reg.pixels = pts.size();
    if (pts.empty()) continue;  // no pixel of it has a depth: nothing to place
    place_region(reg, pts, s.region_depth_window);
    relative_velocities(reg, v_robot, s.c);
    regions.push_back(reg);
  }
  moving = kept;
  return regions;
}

}  // namespace nav4d::perception::detail
