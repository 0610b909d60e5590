/// @file
/// @brief The settings of perception over time: their validation.
#include "nav4d/perception/perception_settings.hpp"

#include <opencv2/video/tracking.hpp>
#include <string>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"

namespace nav4d::perception {

// PerceptionSettings spells the presets as OpenCV's numbers without its header.
static_assert(cv::DISOpticalFlow::PRESET_ULTRAFAST == 0 && cv::DISOpticalFlow::PRESET_FAST == 1 &&
              cv::DISOpticalFlow::PRESET_MEDIUM == 2);

void PerceptionSettings::validate() const {
  if (!(c > 0)) throw InvalidArgument("perception: c must be > 0");
  if (!(sigma_disparity_px > 0) || !(sigma_flow_px >= 0) || !(k_sigma > 0) || !(min_motion_m >= 0)) {
    throw InvalidArgument("perception: noise levels and thresholds must be positive");
  }
  if (!(voxel_m > 0) || !(zeta_bin_m > 0) || max_voxels == 0 || cloud_stride < 1) {
    throw InvalidArgument("perception: voxel_m, zeta_bin_m must be > 0, max_voxels and cloud_stride >= 1");
  }
  if (!(min_region_share >= 0 && min_region_share < 1))
    throw InvalidArgument("perception: min_region_share must be in [0, 1)");
  if (!(max_object_speed_mps > 0)) throw InvalidArgument("perception: max_object_speed_mps must be > 0");
  if (!(flow_prior_min_px >= 0)) {
    throw InvalidArgument("perception: flow_prior_min_px " + fmt_num(flow_prior_min_px) + " must be >= 0");
  }
  if (!(region_depth_window > 0 && region_depth_window <= 1)) {
    throw InvalidArgument("perception: region_depth_window " + fmt_num(region_depth_window) + " must be in (0, 1]");
  }
  if (flow_preset != cv::DISOpticalFlow::PRESET_ULTRAFAST && flow_preset != cv::DISOpticalFlow::PRESET_FAST &&
      flow_preset != cv::DISOpticalFlow::PRESET_MEDIUM) {
    throw InvalidArgument("perception: flow_preset " + std::to_string(flow_preset) +
                          " must be a cv::DISOpticalFlow preset (ULTRAFAST 0, FAST 1, MEDIUM 2)");
  }
  // The presets' patches are 8 px: a stride beyond it would leave pixels without a patch.
  if (flow_patch_stride == 0 || flow_patch_stride > 8) {
    throw InvalidArgument("perception: flow_patch_stride " + std::to_string(flow_patch_stride) +
                          " must be in [1, 8] (or negative: the preset's)");
  }
  if (flow_descent_iterations == 0) {
    throw InvalidArgument("perception: flow_descent_iterations must be >= 1 (or negative: the preset's)");
  }
}

}  // namespace nav4d::perception
