/// @file
/// @brief The magnetic reference map of a floor (docs/indoor.md): the field's gravity-aligned
/// components (magnitude, horizontal, vertical) on a grid over the floor, each cell with its
/// weight of evidence, mean and variance; built from walks with waypoints; the floor's walkable
/// area from its image; the PDR calibration (step length, heading offset) the walks give.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "nav4d/indoor/pdr.hpp"
#include "nav4d/io/indoor_io.hpp"

namespace nav4d::indoor {

struct MapSettings {
  double cell_m = 1.0;  ///< grid cell size, m
  /// Position uncertainty of a sample between waypoints: base + rate * (time to the nearer waypoint).
  double position_sigma_m = 0.7;
  double position_sigma_per_s = 0.15;
  double max_position_sigma_m = 3.0;  ///< samples further from the waypoint path's knowledge are not used
  double min_weight = 2.0;            ///< a cell has data at this weight of evidence (about samples)
  /// Between waypoints, place samples on the walk's own dead-reckoned shape fitted to both
  /// waypoints (false: linear in time).
  bool pdr_between_waypoints = false;
  void validate() const;
};

/// The floor's walkable area from floor_image.png: a cell grid (true: corridor, i.e. the image's
/// white, or a place a mapping walk went).
struct FloorMask {
  double width_m = 0, height_m = 0, cell_m = 1;
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> walkable;  ///< row-major, iy * nx + ix, y up
  [[nodiscard]] bool is_walkable(Eigen::Vector2d p) const;
};
/// Throws IoError where the image is missing or unreadable.
[[nodiscard]] FloorMask floor_mask(const io::FloorInfo& floor, double cell_m = 0.5);

class MagneticMap {
 public:
  std::string floor_id;  ///< the walks' FloorId
  double width_m = 0, height_m = 0, cell_m = 1;
  int nx = 0, ny = 0;
  std::size_t walks = 0, samples = 0;
  double weinberg_k = kDefaultWeinbergK;  ///< step length calibrated on the walks
  double heading_offset_rad = 0;          ///< floor heading = AHRS yaw + this (calibrated on the walks)
  double min_weight = 2.0;
  Eigen::Vector3d floor_mean = Eigen::Vector3d::Zero(), floor_var = Eigen::Vector3d::Ones();
  std::vector<float> weight;  ///< per cell
  std::vector<Eigen::Vector3f> mean, var;

  struct Query {
    bool has_data = false;
    Eigen::Vector3d mean, var;  ///< var: the cell's spread plus its mean's uncertainty
  };
  /// The field at p, bilinear over the cells with data around it; has_data false outside the
  /// mapped area (mean and var are then the whole floor's).
  [[nodiscard]] Query at(Eigen::Vector2d p) const;
  [[nodiscard]] bool has_data(Eigen::Vector2d p) const;

  /// JSON (docs/formats.md): a header (format "nav4d-magmap", version, floor, size, calibration)
  /// and the cells with data. Written atomically.
  void save(const std::filesystem::path& file) const;
  /// Throws ParseError naming the field for a file that is not a nav4d magnetic map or is damaged.
  [[nodiscard]] static MagneticMap load(const std::filesystem::path& file);
};

/// Builds the map from walks with waypoints (each walk's samples between its first and last
/// waypoint, positions interpolated linearly in time). Throws InvalidArgument if the walks are of
/// different floors or none has two waypoints.
[[nodiscard]] MagneticMap build_magnetic_map(const std::vector<const PreparedWalk*>& walks, const io::FloorInfo& floor,
                                             const MapSettings& settings = {});

/// Step length k and heading offset from walks with waypoints: k by the ratio of the waypoint
/// path's length to the summed amplitude^(1/4); the offset by the length-weighted circular mean of
/// (waypoint segment direction - the steps' mean direction over it).
struct PdrCalibration {
  double weinberg_k = kDefaultWeinbergK;
  double heading_offset_rad = 0;
  double path_m = 0;  ///< waypoint path length used
};
[[nodiscard]] PdrCalibration calibrate_pdr(const std::vector<const PreparedWalk*>& walks);

}  // namespace nav4d::indoor
