/// @file
/// @brief Shared validation of recordings.
#include "recording_validate.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/statistics.hpp"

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

namespace {

std::string axis_name(int k) { return std::string(1, static_cast<char>('x' + k)); }

/// Samples of an axis at its extreme value (a flat top: the sensor's range clipped the signal).
std::size_t clipped(const std::vector<imu::ImuSample>& v, bool gyro, int axis, double& extreme) {
  extreme = 0.0;
  for (const auto& s : v) extreme = std::max(extreme, std::abs((gyro ? s.gyro_radps : s.accel_mps2)(axis)));
  std::size_t n = 0;
  for (const auto& s : v) n += std::abs((gyro ? s.gyro_radps : s.accel_mps2)(axis)) == extreme;
  return n;
}

/// Values no IMU gives (a 1e308, a misplaced column of stamps): an error naming the sample.
/// Shock accelerometers reach 10^4 g, gyros 10^2 rad/s, a magnet on a magnetometer 10^4 uT.
/// `first_imu`, `first_mag`: the samples before this part of a recording read in chunks; t0_ns its
/// first IMU stamp.
void check_ranges(const imu::Recording& rec, const std::string& file, std::size_t first_imu = 0,
                  std::size_t first_mag = 0, std::optional<std::int64_t> t0_ns = std::nullopt) {
  constexpr double kMaxAccel = 1e5, kMaxGyro = 1e3, kMaxField = 1e5;
  const std::int64_t t0 = t0_ns.value_or(rec.imu.empty() ? 0 : rec.imu.front().t_ns);
  const auto at = [&](std::size_t i, std::int64_t t_ns) {
    return "sample " + std::to_string(first_imu + i + 1) + " (t = " + fmt_num(static_cast<double>(t_ns - t0) * 1e-9) +
           " s after the first)";
  };
  for (std::size_t i = 0; i < rec.imu.size(); ++i) {
    const auto& s = rec.imu[i];
    if (!(s.accel_mps2.cwiseAbs().maxCoeff() <= kMaxAccel)) {
      throw ParseError(file, 0, "accelerometer",
                       at(i, s.t_ns) + ": " + fmt_num(s.accel_mps2.cwiseAbs().maxCoeff()) +
                           " m/s^2 is beyond any accelerometer's range (|a| <= 1e5 m/s^2 per axis expected)");
    }
    if (!(s.gyro_radps.cwiseAbs().maxCoeff() <= kMaxGyro)) {
      throw ParseError(file, 0, "gyroscope",
                       at(i, s.t_ns) + ": " + fmt_num(s.gyro_radps.cwiseAbs().maxCoeff()) +
                           " rad/s is beyond any gyroscope's range (|w| <= 1000 rad/s per axis expected)");
    }
  }
  for (std::size_t i = 0; i < rec.mag.size(); ++i) {
    if (!(rec.mag[i].field_ut.cwiseAbs().maxCoeff() <= kMaxField)) {
      throw ParseError(file, 0, "magnetometer",
                       "sample " + std::to_string(first_mag + i + 1) + ": " +
                           fmt_num(rec.mag[i].field_ut.cwiseAbs().maxCoeff()) +
                           " uT is beyond any magnetometer's range (|B| <= 1e5 uT per axis expected)");
    }
  }
}

/// An accelerometer whose every sample is zero is dead (no data): an error, as nothing can be
/// positioned from it.
void check_alive(const imu::Recording& rec, const std::string& file) {
  const bool dead =
      std::all_of(rec.imu.begin(), rec.imu.end(), [](const imu::ImuSample& s) { return s.accel_mps2.isZero(0.0); });
  if (dead) {
    throw ParseError(file, 0, "accelerometer",
                     "every one of the " + std::to_string(rec.imu.size()) +
                         " samples is zero: the sensor gave no data (a dead or unconnected accelerometer)");
  }
}

/// Units and ranges that would give a silently wrong attitude: an accelerometer in g (an
/// error), clipped axes and a constant magnetometer (warnings; the magnetometer is dropped).
bool check_sensors(imu::Recording& rec, const std::string& file) {
  std::vector<double> norms;
  norms.reserve(rec.imu.size());
  for (const auto& s : rec.imu) norms.push_back(s.accel_mps2.norm());
  const double a_med = *upper_median(std::move(norms));
  if (a_med > 0.5 && a_med < 2.0) {
    throw ParseError(file, 0, "accelerometer",
                     "the median specific force is " + fmt_num(a_med, 3) +
                         " m/s^2, about 1 g: the values look like g, not the m/s^2 expected (gravity is 9.81 "
                         "m/s^2); declare the unit (a CSV header such as 'ax [g]') or convert");
  }
  if (a_med < 3.0 || a_med > 30.0) {
    rec.warnings.push_back("accelerometer: the median specific force is " + fmt_num(a_med, 3) +
                           " m/s^2, far from gravity (9.81): check the unit and scale");
  }
  for (const bool gyro : {true, false}) {
    for (int k = 0; k < 3; ++k) {
      double extreme = 0.0;
      const std::size_t n = clipped(rec.imu, gyro, k, extreme);
      // Noise makes repeated extremes rare; a handful at one value above a plausible motion is a
      // clipped range (gyros clip at 4.4 rad/s (250 deg/s) and up, accelerometers at 2 g and up).
      if (n >= 3 && extreme >= (gyro ? 4.0 : 19.0)) {
        rec.warnings.push_back(std::string(gyro ? "gyroscope" : "accelerometer") + " axis " + axis_name(k) + ": " +
                               std::to_string(n) + " samples at its extreme " + fmt_num(extreme, 4) +
                               (gyro ? " rad/s: the range clipped the signal there and the attitude integrates a "
                                       "wrong rate"
                                     : " m/s^2: the range clipped the signal there (impacts) and the velocity "
                                       "integrates a wrong value"));
      }
    }
  }
  if (!rec.mag.empty()) {
    Eigen::Vector3d lo = rec.mag[0].field_ut, hi = lo;
    for (const auto& m : rec.mag) {
      lo = lo.cwiseMin(m.field_ut);
      hi = hi.cwiseMax(m.field_ut);
    }
    // A reader may keep a held value once; over more than a second a real sensor's noise moves.
    const double span_s = static_cast<double>(rec.imu[rec.imu.size() - 1].t_ns - rec.imu[0].t_ns) * 1e-9;
    if ((hi - lo).maxCoeff() < 1e-6 && (hi.isZero() || rec.mag.size() >= 2 || span_s > 1.0)) {
      rec.warnings.push_back("magnetometer: every sample is " + std::string(hi.isZero() ? "zero" : "the same value") +
                             " (no sensor data): it is not used");
      rec.repairs.mag_samples_dropped += rec.mag.size();
      rec.mag.clear();
      return true;
    }
  }
  return false;
}

}  // namespace

bool finish_recording(imu::Recording& rec, const std::string& file) {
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
    if (static_cast<double>(st) > 5.0 * static_cast<double>(median)) {  // (in double: no overflow)
      ++rec.repairs.gaps;
      rec.repairs.longest_gap_s = std::max(rec.repairs.longest_gap_s, static_cast<double>(st) * 1e-9);
    }
  }
  check_ranges(rec, file);
  check_alive(rec, file);
  const bool constant_mag = check_sensors(rec, file);
  // Magnetometer samples outside the IMU time span carry no usable information.
  const auto t0 = rec.imu.front().t_ns;
  const auto t1 = rec.imu.back().t_ns;
  const auto before = rec.mag.size();
  std::erase_if(rec.mag, [&](const imu::MagSample& m) { return m.t_ns < t0 || m.t_ns > t1; });
  rec.repairs.mag_samples_dropped += before - rec.mag.size();
  return constant_mag;
}

ChunkCheck ChunkCheck::after_head(const imu::Recording& head, bool magnetometer_dropped) {
  ChunkCheck c;
  c.drop_mag = magnetometer_dropped;
  std::vector<std::int64_t> steps;
  steps.reserve(head.imu.size() - 1);
  for (std::size_t i = 1; i < head.imu.size(); ++i) steps.push_back(head.imu[i].t_ns - head.imu[i - 1].t_ns);
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  c.median_step_ns = steps[steps.size() / 2];
  c.t0_ns = head.imu.front().t_ns;
  c.last_t_ns = head.imu.back().t_ns;
  c.imu_samples = head.imu.size();
  c.mag_samples = head.mag.size();
  return c;
}

void check_chunk(imu::Recording& chunk, const std::string& file, ChunkCheck& c) {
  if (chunk.imu.empty()) return;
  if (c.drop_mag) {  // the head's magnetometer was constant: dropped for the whole recording
    chunk.repairs.mag_samples_dropped += chunk.mag.size();
    chunk.mag.clear();
  }
  check_ranges(chunk, file, c.imu_samples, c.mag_samples, c.t0_ns);
  std::int64_t prev = c.last_t_ns;
  for (const auto& s : chunk.imu) {
    const std::int64_t st = s.t_ns - prev;
    if (static_cast<double>(st) > 5.0 * static_cast<double>(c.median_step_ns)) {
      ++chunk.repairs.gaps;
      chunk.repairs.longest_gap_s = std::max(chunk.repairs.longest_gap_s, static_cast<double>(st) * 1e-9);
    }
    prev = s.t_ns;
  }
  c.last_t_ns = prev;
  c.imu_samples += chunk.imu.size();
  c.mag_samples += chunk.mag.size();
}

bool check_next_chunk(imu::Recording& chunk, const std::string& file, bool& head_done, ChunkCheck& check,
                      imu::Recording& info) {
  if (!head_done) {
    head_done = true;
    const bool mag_dropped = finish_recording(chunk, file);  // throws for fewer than 2 samples
    info.repairs = chunk.repairs;
    info.warnings = chunk.warnings;
    check = ChunkCheck::after_head(chunk, mag_dropped);
    return true;
  }
  if (chunk.imu.empty()) {
    add_repairs(info.repairs, chunk.repairs);
    return false;
  }
  check_chunk(chunk, file, check);
  add_repairs(info.repairs, chunk.repairs);
  return true;
}

void add_repairs(imu::RepairCounts& total, const imu::RepairCounts& r) {
  total.exact_duplicates_dropped += r.exact_duplicates_dropped;
  total.gaps += r.gaps;
  total.longest_gap_s = std::max(total.longest_gap_s, r.longest_gap_s);
  total.mag_samples_dropped += r.mag_samples_dropped;
  total.junk_rows_skipped += r.junk_rows_skipped;
  total.gnss_fixes_skipped += r.gnss_fixes_skipped;
}

}  // namespace nav4d::io::detail
