/// @file
/// @brief Scores of runs too long to hold.
#include "nav4d/eval/run_scorer.hpp"

#include <algorithm>
#include <cstdlib>

#include "nav4d/core/error.hpp"

namespace nav4d::eval {
namespace {
constexpr std::int64_t kFirstSlotNs = 1'953'125;  // 1/512 s: doubling it reaches 1 s exactly
constexpr std::int64_t kKeepNs = 5'000'000;       // reference kept within 5 ms of a kept estimate
}  // namespace

RunScorer::RunScorer(std::size_t max_poses) : max_(max_poses) {
  if (max_ < 16) throw InvalidArgument("a run's score needs room for at least 16 poses");
}

void RunScorer::release() {
  std::vector<StampedPose>().swap(est_);
  std::vector<Ref>().swap(ref_);
  ref_checked_ = ref_after_prune_ = 0;
}

void RunScorer::add_reference(const ReferenceTrajectory& chunk) {
  // `complete` is the subsequence of `all` with valid positions: walk both.
  std::size_t c = 0;
  for (std::size_t i = 0; i < chunk.all.size(); ++i) {
    const StampedPose& p = chunk.all[i];
    const bool complete = c < chunk.complete.size() && chunk.complete[c].t_ns == p.t_ns;
    ref_.push_back({complete ? chunk.complete[c] : p, i < chunk.scored.size() && chunk.scored[i], complete});
    if (complete) ++c;
  }
  // Pruned whenever max_ / 2 samples came since the last time (amortised O(1) per sample).
  if (slot_ns_ > 0 && ref_.size() > ref_after_prune_ + max_ / 2) prune_reference();
}

void RunScorer::add_estimate(const StampedPose& p) {
  if (!have_t0_) {
    t0_ns_ = p.t_ns;
    have_t0_ = true;
  }
  if (slot_ns_ > 0) {
    if (p.t_ns < next_ns_) return;
    next_ns_ = t0_ns_ + ((p.t_ns - t0_ns_) / slot_ns_ + 1) * slot_ns_;
  }
  if (est_.empty()) est_.reserve(max_ + 1);
  est_.push_back(p);
  if (est_.size() > max_) coarsen();
}

void RunScorer::coarsen() {
  while (est_.size() > max_) {
    slot_ns_ = slot_ns_ == 0 ? kFirstSlotNs : 2 * slot_ns_;
    // In place: the kept poses move to the front.
    std::size_t w = 0;
    std::int64_t next = t0_ns_;
    for (std::size_t i = 0; i < est_.size(); ++i) {
      if (est_[i].t_ns < next) continue;
      next = t0_ns_ + ((est_[i].t_ns - t0_ns_) / slot_ns_ + 1) * slot_ns_;
      est_[w++] = est_[i];
    }
    est_.resize(w);
    next_ns_ = next;
  }
  ref_checked_ = 0;
  prune_reference();
}

void RunScorer::prune_reference() {
  if (est_.empty()) return;
  // Reference samples later than the newest estimate wait: their estimate may still come.
  const std::int64_t decided = est_.back().t_ns - kKeepNs;
  // In place: the kept samples move to the front.
  std::size_t w = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < ref_.size(); ++i) {
    const Ref r = ref_[i];
    bool keep = i < ref_checked_ || r.pose.t_ns > decided;
    if (!keep) {
      while (j + 1 < est_.size() && est_[j + 1].t_ns <= r.pose.t_ns) ++j;
      keep = std::llabs(est_[j].t_ns - r.pose.t_ns) <= kKeepNs ||
             (j + 1 < est_.size() && std::llabs(est_[j + 1].t_ns - r.pose.t_ns) <= kKeepNs);
    }
    if (keep) ref_[w++] = r;
  }
  ref_.resize(w);
  ref_after_prune_ = ref_.size();
  // Everything up to `decided` is final now.
  ref_checked_ =
      static_cast<std::size_t>(std::upper_bound(ref_.begin(), ref_.end(), decided,
                                                [](std::int64_t t, const Ref& r) { return t < r.pose.t_ns; }) -
                               ref_.begin());
}

RunAccuracy RunScorer::score(bool positions, bool heading_free) const {
  ReferenceTrajectory ref;
  ref.all.reserve(ref_.size());
  ref.scored.reserve(ref_.size());
  for (const Ref& r : ref_) {
    ref.all.push_back(r.pose);
    ref.scored.push_back(r.scored);
    if (r.complete) ref.complete.push_back(r.pose);
  }
  return score_run(ref, est_, positions, heading_free);
}

}  // namespace nav4d::eval
