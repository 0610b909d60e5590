/// @file
/// @brief The settings of perception over time.
#pragma once
#include <cstddef>

namespace nav4d::perception {

struct PerceptionSettings {
  double c = 1.0;                      ///< speed of light (zeta = c t, Lorentz transformation)
  double sigma_disparity_px = 0.3;     ///< stereo disparity noise: depth sigma = z^2 sigma_d / (f B)
  double sigma_flow_px = 0.5;          ///< optical-flow noise
  double k_sigma = 3.0;                ///< moving if the unexplained displacement's Mahalanobis distance exceeds k
  double min_motion_m = 0.02;          ///< and at least this per frame
  double min_region_share = 0.002;     ///< regions smaller than this share of the image are dropped
  double max_depth_m = 20.0;           ///< points farther are ignored
  double voxel_m = 0.05;               ///< 4D cloud voxel edge (x, y, z)
  double zeta_bin_m = 0.5;             ///< moving points: one voxel per zeta bin (in metres of zeta)
  std::size_t max_voxels = 2'000'000;  ///< memory bound of the 4D cloud
  int cloud_stride = 2;                ///< every n-th pixel in each direction enters the cloud
  double track_gate_m = 0.75;          ///< a region joins a track whose prediction is this close
  /// A region's object: its points within this share of the median depth of it (the rest is
  /// background the object uncovered); they give the centroid and radius. The velocity is the
  /// median over the whole region (over the object's points alone it was worse: docs/benchmarks.md,
  /// "Perception over time").
  double region_depth_window = 0.25;
  double max_object_speed_mps = 5.0;  ///< faster world changes are correspondence failures: no estimate
  /// OpenCV DIS optical-flow preset: 0, 1, 2 = cv::DISOpticalFlow::PRESET_ULTRAFAST, _FAST, _MEDIUM.
  int flow_preset = 2;
  /// Overrides of the preset (negative: the preset's own value). The defaults trade the
  /// preset's dense patches and variational refinement (MEDIUM: stride 3, 25 descent steps, 5
  /// refinement steps) for speed, the MH_01 and simulated figures staying within their goals
  /// (the figures: docs/benchmarks.md, "Perception over time").
  int flow_patch_stride = 6;           ///< pixels between patch centres, 1..8
  int flow_descent_iterations = 16;    ///< gradient-descent steps per patch
  int flow_refinement_iterations = 0;  ///< variational refinement steps per scale (0: none)
  /// Start the flow from the image motion of the camera's rotation between the frames (from the
  /// poses; depth-free) where that motion reaches flow_prior_min_px somewhere in the image: a
  /// turning camera moves the image by tens of pixels per frame, which the flow's coarse-to-fine
  /// search alone loses in part; below, the flow starts from zero (the prior costs time).
  bool flow_rotation_prior = true;
  double flow_prior_min_px = 24.0;
  void validate() const;
};

}  // namespace nav4d::perception
