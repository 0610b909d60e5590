/// @file
/// @brief Private helpers shared by the recording readers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "nav4d/imu/imu_types.hpp"

namespace nav4d::io::detail {

/// Appends an IMU sample read at file:line, enforcing strictly increasing stamps. An exact repeat
/// of the previous sample is dropped and counted when allowed; any other repeated or decreasing
/// stamp throws ParseError.
void append_imu(imu::Recording& rec, const imu::ImuSample& s, const std::string& file, std::size_t line,
                bool drop_exact_duplicates);
/// Appends a magnetometer sample with the same rules (duplicates are dropped silently-counted).
void append_mag(imu::Recording& rec, const imu::MagSample& m, const std::string& file, std::size_t line);
/// Counts gaps (> 5x the median step) and checks the recording is usable (>= 2 IMU samples);
/// true when it dropped a constant magnetometer (a warning says so).
bool finish_recording(imu::Recording& rec, const std::string& file);

/// What the later chunks of a recording read in chunks are checked against: the head's median
/// step (gaps), the recording's first stamp and the samples before the chunk (sample numbers).
struct ChunkCheck {
  std::int64_t median_step_ns = 0;
  std::int64_t t0_ns = 0;
  std::int64_t last_t_ns = 0;  ///< the previous chunk's last IMU stamp
  std::size_t imu_samples = 0, mag_samples = 0;
  bool drop_mag = false;  ///< the head's magnetometer was constant: later chunks' are dropped too
  /// After the head (checked with finish_recording: at least 2 samples; `magnetometer_dropped`
  /// what it returned).
  static ChunkCheck after_head(const imu::Recording& head, bool magnetometer_dropped);
};
/// A later chunk: its values' ranges (errors name the sample's number in the whole recording)
/// and its gaps (counted into chunk.repairs, against the head's median step; the step from the
/// previous chunk included).
void check_chunk(imu::Recording& chunk, const std::string& file, ChunkCheck& check);
/// A chunked reader's hand-over: the samples of `from` after its first `kept` (0 or 1: the
/// previous chunk's last sample, kept for the order checks) into `to`, moved where none is kept
/// (a whole read is not copied); `from` then keeps the last sample given out.
template <class T>
void hand_on(std::vector<T>& from, std::size_t kept, std::vector<T>& to) {
  if (kept == 0) {
    to = std::move(from);
    from.clear();
    if (!to.empty()) from.push_back(to.back());
  } else {
    to.assign(from.begin() + static_cast<std::ptrdiff_t>(kept), from.end());
    from.erase(from.begin(), from.end() - 1);
  }
}
/// What every reader that reads in chunks does with a chunk it has made: the head checked as a
/// whole recording (finish_recording; `info` takes its repairs and warnings, `check` is set up),
/// a later chunk by check_chunk (its repairs added to info's). False for an empty later chunk:
/// the recording has ended.
bool check_next_chunk(imu::Recording& chunk, const std::string& file, bool& head_done, ChunkCheck& check,
                      imu::Recording& info);
/// total += r (counts added, the longest gap the larger).
void add_repairs(imu::RepairCounts& total, const imu::RepairCounts& r);
}  // namespace nav4d::io::detail
