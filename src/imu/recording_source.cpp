/// @file
/// @brief Recordings in chunks.
#include "nav4d/imu/recording_source.hpp"

#include <utility>

namespace nav4d::imu {

MemorySource::MemorySource(Recording rec) : info_(std::move(rec)) {
  samples_.imu = std::move(info_.imu);
  samples_.mag = std::move(info_.mag);
  samples_.truth = std::move(info_.truth);
  info_.imu.clear();
  info_.mag.clear();
  info_.truth.clear();
}

bool MemorySource::next(Recording& chunk) {
  chunk.imu.clear();
  chunk.mag.clear();
  chunk.truth.clear();
  if (done_) return false;
  done_ = true;
  chunk.imu = std::move(samples_.imu);
  chunk.mag = std::move(samples_.mag);
  chunk.truth = std::move(samples_.truth);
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

namespace {

/// The recording's description without its samples.
Recording description_of(const RecordingSource& source) {
  Recording r = source.info();
  r.imu.clear();
  r.mag.clear();
  r.truth.clear();
  return r;
}

}  // namespace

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
  chunk.imu.clear();
  chunk.mag.clear();
  chunk.truth.clear();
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
  chunk.imu = std::move(a.chunk.imu);
  chunk.mag = std::move(a.chunk.mag);
  chunk.truth = std::move(a.chunk.truth);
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
