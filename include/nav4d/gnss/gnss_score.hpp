/// @file
/// @brief The errors of a GNSS-referenced run against a geo-referenced truth (summary.json's
/// "gnss" figures, docs/gnss.md).
#pragma once
#include <optional>
#include <vector>

#include "nav4d/core/frames.hpp"
#include "nav4d/core/geodetic.hpp"
#include "nav4d/eval/trajectory_metrics.hpp"
#include "nav4d/gnss/gnss_inertial.hpp"
#include "nav4d/imu/imu_types.hpp"
#include "nav4d/imu/pose4d.hpp"

namespace nav4d::gnss {

/// The horizontal error over one outage of the fixes: at its end and its largest inside it, m.
struct OutageError {
  Outage outage;
  double at_end_m = 0.0;
  double max_m = 0.0;
};

struct GnssScore {
  eval::LocalFrameErrors errors;     ///< in the run's ENU frame, along the truth
  std::vector<OutageError> outages;  ///< each outage whose end the truth covers (within 0.5 s)
};

/// The run's poses (world frame `frame`, ENU at `run_datum`) against the recording's truth (ENU
/// at the recording's datum, converted through ECEF when the two datums differ). nullopt unless
/// the truth is geo-referenced ENU and the run and the truth overlap in time.
[[nodiscard]] std::optional<GnssScore> score_against_truth(const imu::Recording& rec,
                                                           const std::vector<imu::Pose4D>& poses, WorldFrame frame,
                                                           const Geodetic& run_datum,
                                                           const std::vector<Outage>& outages);

}  // namespace nav4d::gnss
