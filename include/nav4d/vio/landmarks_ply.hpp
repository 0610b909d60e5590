/// @file
/// @brief landmarks.ply: the visual fixed points of a run, written and read back (the report draws
/// them). Apart from the estimator so that the reader builds on its own (fuzz/fuzz_landmarks_ply).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/vio/visual_update.hpp"

namespace nav4d::vio {

/// landmarks.ply: the visual fixed points in the run's world frame (ASCII PLY: x y z, zeta of the
/// first and last sighting, sigma = sqrt(trace cov), id, sightings), atomically.
void write_landmarks_ply(const std::filesystem::path& file, const std::vector<Landmark>& landmarks,
                         const imu::PositionerSettings& settings, std::int64_t t0_ns);

/// The landmark positions of a landmarks.ply (its first three properties, x y z in the run's world
/// frame), for the report. Throws IoError when the file cannot be read and ParseError naming the
/// file, line and field when it is not an ASCII PLY of write_landmarks_ply's layout.
[[nodiscard]] std::vector<Eigen::Vector3d> read_landmark_positions(const std::filesystem::path& file);

}  // namespace nav4d::vio
