/// @file
/// @brief Recordings in chunks.
#include "nav4d/imu/recording_source.hpp"

#include <utility>

namespace nav4d::imu {
namespace {

/// A chunk's samples (IMU, magnetometer, truth) removed; the description stays.
void clear_samples(Recording& r) {
  r.imu.clear();
  r.mag.clear();
  r.truth.clear();
}

/// The samples of `from` moved into `to` (whose own are replaced); `from` keeps none.
void move_samples(Recording& from, Recording& to) {
  to.imu = std::move(from.imu);
  to.mag = std::move(from.mag);
  to.truth = std::move(from.truth);
  clear_samples(from);
}

/// The recording's description without its samples.
Recording description_of(const RecordingSource& source) {
  Recording r = source.info();
  clear_samples(r);
  return r;
}

}  // namespace

MemorySource::MemorySource(Recording rec) : info_(std::move(rec)) { move_samples(info_, samples_); }

bool MemorySource::next(Recording& chunk) {
  clear_samples(chunk);
  if (done_) return false;
  done_ = true;
  move_samples(samples_, chunk);
  return !chunk.imu.empty();
}

PeekedSource::PeekedSource(std::unique_ptr<RecordingSource> inner) : inner_(std::move(inner)) {
  has_head_ = inner_->next(head_);
}

bool PeekedSource::next(Recording& chunk) {
  if (!has_head_) return inner_->next(chunk);
  has_head_ = false;
  chunk = std::move(head_);
  head_ = Recording{};
  return true;
}

ReadAheadSource::ReadAheadSource(std::unique_ptr<RecordingSource> inner)
    : inner_(std::move(inner)), info_(description_of(*inner_)), progress_(inner_->progress()) {
  read_ahead();
}

ReadAheadSource::~ReadAheadSource() {
  if (!pending_.valid()) return;
  try {
    (void)pending_.get();
  } catch (...) {
    // The chunk nobody asked for: what reading it threw has no one to go to.
  }
}

void ReadAheadSource::read_ahead() {
  pending_ = std::async(std::launch::async, [this] {
    Ahead a;
    a.more = inner_->next(a.chunk);
    return a;
  });
}

bool ReadAheadSource::next(Recording& chunk) {
  clear_samples(chunk);
  if (done_) return false;
  Ahead a;
  try {
    a = pending_.get();
  } catch (...) {
    done_ = true;
    throw;
  }
  // Nothing is being read now: the inner source's description can be copied safely.
  info_ = description_of(*inner_);
  progress_ = inner_->progress();
  if (!a.more) {
    done_ = true;
    return false;
  }
  move_samples(a.chunk, chunk);
  read_ahead();
  return true;
}

Recording read_all(RecordingSource& source) {
  Recording chunk;
  Recording out;
  bool first = true;
  while (source.next(chunk)) {
    if (first) {
      out.imu = std::move(chunk.imu);
      out.mag = std::move(chunk.mag);
      out.truth = std::move(chunk.truth);
      chunk = Recording{};
      first = false;
      continue;
    }
    out.imu.insert(out.imu.end(), chunk.imu.begin(), chunk.imu.end());
    out.mag.insert(out.mag.end(), chunk.mag.begin(), chunk.mag.end());
    out.truth.insert(out.truth.end(), chunk.truth.begin(), chunk.truth.end());
  }
  std::vector<ImuSample> imu = std::move(out.imu);
  std::vector<MagSample> mag = std::move(out.mag);
  std::vector<TruthSample> truth = std::move(out.truth);
  out = source.info();
  out.imu = std::move(imu);
  out.mag = std::move(mag);
  out.truth = std::move(truth);
  return out;
}

}  // namespace nav4d::imu
