/// @file
/// @brief How the two sweeps of a level hand their rows to the selection (private to stereo).
#pragma once
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "nav4d/core/parallel.hpp"
#include "select.hpp"
#include "simd.hpp"

namespace nav4d::stereo::detail {

/// How the two sweeps of a level hand their rows to the selection. A row is selected once both
/// sweeps have finished it:
///  - by the sweep that passes it second, when the other sweep is still running: if the other had
///    finished the row before this one began it, this one keeps its sums of the row in its own row
///    buffer (cached stores) and selects from there and the other's volume as soon as it is done
///    (that row's sums are written past the caches and read back once instead of twice); if both
///    were in the row at once, the one to finish second selects it from both volumes;
///  - once a sweep has ended, the other streams every row to its volume and leaves it to be
///    selected by the ended sweep's thread, which selects behind it while it runs (so that a sweep
///    slowed by other work on its core delays the match less), or, where one thread runs both
///    sweeps in turn, by the second sweep's thread when that sweep has ended.
/// Sweep 0 is the forward one (`volumes[0]`, the selection's first operand), sweep 1 the backward.
class RowHandoff {
 public:
  using Clock = std::chrono::steady_clock;
  RowHandoff(const SelectParams& sp, int h, std::array<std::uint16_t*, 2> volumes, const std::int16_t* band_base,
             cv::Mat& disp)
      : sp_(sp),
        h_(h),
        volumes_(volumes),
        band_base_(band_base),
        disp_(disp),
        row_entries_(static_cast<std::size_t>(sp.w) * static_cast<std::size_t>(sp.dp)),
        state_(std::make_unique<std::atomic<std::uint8_t>[]>(static_cast<std::size_t>(h))) {
    for (int y = 0; y < h; ++y) state_[static_cast<std::size_t>(y)].store(kNone, std::memory_order_relaxed);
  }
  /// Sweep i's state; made by the thread that runs the sweep.
  struct Sweep {
    explicit Sweep(const SelectParams& sp)
        : row(static_cast<std::size_t>(sp.w) * static_cast<std::size_t>(sp.dp)), scratch(sp) {}
    std::vector<std::uint16_t> row;  ///< the sums of a row the other sweep has finished
    SelectScratch scratch;
    bool fused = false;      ///< the row in progress goes to `row`
    double select_ms = 0.0;  ///< time spent selecting
  };
  /// Before sweep i's first row.
  void start(int i) { started_[i].store(true, std::memory_order_seq_cst); }
  /// Where sweep i's sums of row y go (w x dp entries), and whether there (`s.fused`) with
  /// cached stores rather than streamed to the volume.
  std::uint16_t* begin_row(int i, int y, Sweep& s) const {
    s.fused = state_[static_cast<std::size_t>(y)].load(std::memory_order_acquire) == kOne &&
              !ended_[1 - i].load(std::memory_order_seq_cst);
    return s.fused ? s.row.data() : volumes_[static_cast<std::size_t>(i)] + row_offset(y);
  }
  /// Sweep i has written its sums of row y, its rows-th in sweep order, where begin_row said.
  void end_row(int i, int y, int rows, Sweep& s) {
    const std::size_t o = row_offset(y);
    auto& state = state_[static_cast<std::size_t>(y)];
    if (s.fused) {
      select(y, i == 0 ? s.row.data() : volumes_[0] + o, i == 0 ? volumes_[1] + o : s.row.data(), s);
      state.store(kSelected, std::memory_order_release);
    } else {
      stream_fence();  // this sweep's streamed sums, before another thread reads them
      if (state.fetch_add(1, std::memory_order_seq_cst) == kOne && !ended_[1 - i].load(std::memory_order_seq_cst)) {
        claim_and_select(y, s);
      }
    }
    progress_[i].store(rows, std::memory_order_release);
  }
  /// After sweep i's last row (or its failure): selects the rows both sweeps have finished and
  /// nobody has claimed, in the other sweep's order, until the other has ended; returns at once
  /// where the other has not started (one thread runs both: the other's own finish selects them).
  void finish(int i, Sweep& s) {
    ended_[i].store(true, std::memory_order_seq_cst);
    const int other = 1 - i;
    if (!started_[other].load(std::memory_order_seq_cst)) return;
    for (int k = 0, spins = 0;;) {
      if (k < progress_[other].load(std::memory_order_acquire)) {
        claim_and_select(other == 0 ? k : h_ - 1 - k, s);
        ++k;
        spins = 0;
      } else if (ended_[other].load(std::memory_order_acquire)) {
        if (k >= progress_[other].load(std::memory_order_acquire)) break;
      } else {
        spin_pause(spins++);
      }
    }
  }

 private:
  static constexpr std::uint8_t kNone = 0, kOne = 1, kBoth = 2, kSelected = 3;
  [[nodiscard]] std::size_t row_offset(int y) const { return static_cast<std::size_t>(y) * row_entries_; }
  void claim_and_select(int y, Sweep& s) {
    std::uint8_t both = kBoth;
    if (state_[static_cast<std::size_t>(y)].compare_exchange_strong(both, kSelected, std::memory_order_seq_cst)) {
      const std::size_t o = row_offset(y);
      select(y, volumes_[0] + o, volumes_[1] + o, s);
    }
  }
  void select(int y, const std::uint16_t* a, const std::uint16_t* b, Sweep& s) const {
    const auto t0 = Clock::now();
    const std::size_t px = static_cast<std::size_t>(y) * static_cast<std::size_t>(sp_.w);
    select_row(sp_, a, b, band_base_ != nullptr ? band_base_ + px : nullptr, disp_.ptr<float>(y), s.scratch);
    s.select_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  const SelectParams& sp_;
  const int h_;
  std::array<std::uint16_t*, 2> volumes_;
  const std::int16_t* band_base_;
  cv::Mat& disp_;
  std::size_t row_entries_;
  std::unique_ptr<std::atomic<std::uint8_t>[]> state_;  ///< per row: kNone, kOne, kBoth, kSelected
  std::atomic<int> progress_[2] = {0, 0};               ///< rows each sweep has finished
  std::atomic<bool> started_[2] = {false, false}, ended_[2] = {false, false};
};

}  // namespace nav4d::stereo::detail
