/// @file
/// @brief Shared validation of recordings.
#include "recording_validate.hpp"

#include <algorithm>

#include "nav4d/core/error.hpp"

namespace nav4d::io::detail {

void append_imu(imu::Recording& rec, const imu::ImuSample& s, const std::string& file, std::size_t line,
                bool drop_exact_duplicates) {
  if (!rec.imu.empty()) {
    const auto& last = rec.imu.back();
    if (s.t_ns == last.t_ns && drop_exact_duplicates && s.gyro_radps == last.gyro_radps &&
        s.accel_mps2 == last.accel_mps2) {
      ++rec.repairs.exact_duplicates_dropped;
      return;
    }
    if (s.t_ns <= last.t_ns) {
      throw ParseError(file, line, "timestamp",
                       "timestamp " + std::to_string(s.t_ns) + " ns is not after the previous " +
                           std::to_string(last.t_ns) + " ns (timestamps must increase strictly)");
    }
  }
  rec.imu.push_back(s);
}

void append_mag(imu::Recording& rec, const imu::MagSample& m, const std::string& file, std::size_t line) {
  if (!rec.mag.empty()) {
    const auto& last = rec.mag.back();
    if (m.t_ns == last.t_ns && m.field_ut == last.field_ut) {
      ++rec.repairs.exact_duplicates_dropped;
      return;
    }
    if (m.t_ns <= last.t_ns) {
      throw ParseError(file, line, "timestamp",
                       "magnetometer timestamp " + std::to_string(m.t_ns) + " ns is not after the previous " +
                           std::to_string(last.t_ns) + " ns");
    }
  }
  rec.mag.push_back(m);
}

void finish_recording(imu::Recording& rec, const std::string& file) {
  if (rec.imu.size() < 2) {
    throw ParseError(file, 0, "", "expected at least 2 IMU samples, got " + std::to_string(rec.imu.size()));
  }
  std::vector<std::int64_t> steps;
  steps.reserve(rec.imu.size() - 1);
  for (std::size_t i = 1; i < rec.imu.size(); ++i) steps.push_back(rec.imu[i].t_ns - rec.imu[i - 1].t_ns);
  std::vector<std::int64_t> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const std::int64_t median = sorted[sorted.size() / 2];
  for (const auto st : steps) {
    if (st > 5 * median) {
      ++rec.repairs.gaps;
      rec.repairs.longest_gap_s = std::max(rec.repairs.longest_gap_s, static_cast<double>(st) * 1e-9);
    }
  }
  // Magnetometer samples outside the IMU time span carry no usable information.
  const auto t0 = rec.imu.front().t_ns;
  const auto t1 = rec.imu.back().t_ns;
  const auto before = rec.mag.size();
  std::erase_if(rec.mag, [&](const imu::MagSample& m) { return m.t_ns < t0 || m.t_ns > t1; });
  rec.repairs.mag_samples_dropped += before - rec.mag.size();
}

}  // namespace nav4d::io::detail
