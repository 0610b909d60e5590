/// @file
/// @brief The bounded, voxel-filtered world-frame 4D point cloud of perception over time.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <span>

#include "nav4d/perception/perception_settings.hpp"

namespace nav4d::perception {

/// Voxel-filtered world-frame 4D cloud: static points keep one voxel per (x, y, z) cell (latest
/// zeta), moving points one per (x, y, z, zeta bin).
class Cloud4D {
 public:
  explicit Cloud4D(const PerceptionSettings& s);
  ~Cloud4D();
  // Neither copyable nor movable: the cache of the latest voxels points into the maps (and the
  // Perceiver that holds the cloud is neither).
  Cloud4D(const Cloud4D&) = delete;
  Cloud4D& operator=(const Cloud4D&) = delete;
  /// One point of a frame: world position, colour, moving flag.
  struct Point {
    Eigen::Vector3d p_w;
    cv::Vec3b bgr;
    bool moving = false;
  };
  void add(const Eigen::Vector3d& p_w, double zeta, const cv::Vec3b& bgr, bool moving);
  /// A frame's points at one zeta: the same as adding them one by one, with the table lookups
  /// of the points ahead prefetched (they are cache misses in a table of millions of voxels).
  void add(std::span<const Point> points, double zeta);
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] std::size_t moving_size() const;
  [[nodiscard]] std::size_t dropped() const;
  /// Binary PLY: float x y z zeta, uchar red green blue moving. Atomic. Returns the point count.
  std::size_t write_ply(const std::filesystem::path& file) const;

 private:
  struct Tables;  // the voxel tables (cloud4d.cpp)
  std::unique_ptr<Tables> t_;
};

}  // namespace nav4d::perception
