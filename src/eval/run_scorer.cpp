/// @file
/// @brief Scores of runs too long to hold.
#include "nav4d/eval/run_scorer.hpp"

#include <algorithm>
#include <cstdlib>

#include "nav4d/core/error.hpp"

namespace nav4d::eval {
namespace {
constexpr std::int64_t kFirstSlotNs = 1'953'125;  // 1/512 s: doubling it reaches 1 s exactly
constexpr std::int64_t kKeepNs = 10'000'000;      // reference kept within 10 ms of a kept estimate
}  // namespace

RunScorer::RunScorer(std::size_t max_poses) : max_(max_poses) {
  if (max_ < 16) throw InvalidArgument("a run's score needs room for at least 16 poses");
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
  if (slot_ns_ > 0 && ref_.size() > 4 * max_) prune_reference();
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
  est_.push_back(p);
  if (est_.size() > max_) coarsen();
}

void RunScorer::coarsen() {
  while (est_.size() > max_) {
    slot_ns_ = slot_ns_ == 0 ? kFirstSlotNs : 2 * slot_ns_;
    std::vector<StampedPose> kept;
    kept.reserve(est_.size() / 2 + 1);
    std::int64_t next = t0_ns_;
    for (const auto& e : est_) {
      if (e.t_ns < next) continue;
      kept.push_back(e);
      next = t0_ns_ + ((e.t_ns - t0_ns_) / slot_ns_ + 1) * slot_ns_;
    }
    est_ = std::move(kept);
    next_ns_ = next;
  }
  ref_checked_ = 0;
  prune_reference();
}

void RunScorer::prune_reference() {
  if (est_.empty()) return;
  // Reference samples later than the newest estimate wait: their estimate may still come.
  const std::int64_t decided = est_.back().t_ns - kKeepNs;
  std::vector<Ref> kept;
  kept.reserve(ref_.size());
  std::size_t j = 0;
  for (std::size_t i = 0; i < ref_.size(); ++i) {
    const Ref& r = ref_[i];
    if (i < ref_checked_ || r.pose.t_ns > decided) {
      kept.push_back(r);
      continue;
    }
    while (j + 1 < est_.size() && est_[j + 1].t_ns <= r.pose.t_ns) ++j;
    const bool near = std::llabs(est_[j].t_ns - r.pose.t_ns) <= kKeepNs ||
                      (j + 1 < est_.size() && std::llabs(est_[j + 1].t_ns - r.pose.t_ns) <= kKeepNs);
    if (near) kept.push_back(r);
  }
  ref_ = std::move(kept);
  // Everything up to `decided` is final now.
  ref_checked_ =
      static_cast<std::size_t>(std::upper_bound(ref_.begin(), ref_.end(), decided,
                                                [](std::int64_t t, const Ref& r) { return t < r.pose.t_ns; }) -
                               ref_.begin());
}

RunAccuracy RunScorer::score(bool positions) const {
  ReferenceTrajectory ref;
  ref.all.reserve(ref_.size());
  ref.scored.reserve(ref_.size());
  for (const Ref& r : ref_) {
    ref.all.push_back(r.pose);
    ref.scored.push_back(r.scored);
    if (r.complete) ref.complete.push_back(r.pose);
  }
  return score_run(ref, est_, positions);
}

}  // namespace nav4d::eval
