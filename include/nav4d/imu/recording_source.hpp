/// @file
/// @brief A recording read piece by piece: what a run over a day-long log (or a live stream)
/// consumes, so that memory does not grow with the recording's length.
#pragma once

#include <cstddef>
#include <memory>

#include "nav4d/imu/imu_types.hpp"

namespace nav4d::imu {

/// A source of a recording's samples in time order, chunk by chunk. The readers of long formats
/// (ASL folders, CSV logs) and the walk simulator produce chunks as they read or generate them;
/// any recording in memory is one chunk (MemorySource).
class RecordingSource {
 public:
  virtual ~RecordingSource() = default;
  /// Replaces `chunk`'s imu, mag and truth samples with the next ones (each stream in time order,
  /// continuing the previous chunk's); false when there are no more (the chunk is then empty).
  /// Every chunk returned with true holds at least one IMU sample. Throws as the readers do.
  virtual bool next(Recording& chunk) = 0;
  /// The recording without its samples (source, format, noise, frames, GNSS fixes, ...) and the
  /// repairs and warnings found so far: complete once next() has returned false.
  [[nodiscard]] virtual const Recording& info() const = 0;
  /// How much has been read, 0..1 (for a progress bar; 0 when unknown).
  [[nodiscard]] virtual double progress() const { return 0.0; }
};

/// A recording held in memory, given out as a single chunk.
class MemorySource final : public RecordingSource {
 public:
  explicit MemorySource(Recording rec);
  bool next(Recording& chunk) override;
  [[nodiscard]] const Recording& info() const override { return info_; }
  [[nodiscard]] double progress() const override { return done_ ? 1.0 : 0.0; }

 private:
  Recording info_;
  Recording samples_;
  bool done_ = false;
};

/// A source whose first chunk is read at construction (so that a recording that cannot be read,
/// or fails the readers' checks of its head, throws before the caller creates any output) and
/// given out first, then the rest of the inner source.
class PeekedSource final : public RecordingSource {
 public:
  explicit PeekedSource(std::unique_ptr<RecordingSource> inner);
  bool next(Recording& chunk) override;
  [[nodiscard]] const Recording& info() const override { return inner_->info(); }
  [[nodiscard]] double progress() const override { return inner_->progress(); }

 private:
  std::unique_ptr<RecordingSource> inner_;
  Recording head_;
  bool has_head_ = false;
};

/// Reads a whole source into one recording (the batch readers' result).
[[nodiscard]] Recording read_all(RecordingSource& source);

}  // namespace nav4d::imu
