/// @file
/// @brief The visual front end (see stereo_tracker.hpp and docs/vio.md).
#include "nav4d/vio/stereo_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"

namespace nav4d::vio {
namespace {

std::vector<cv::Point2f> to_cv(const std::vector<Feature>& f) {
  std::vector<cv::Point2f> out;
  out.reserve(f.size());
  for (const auto& x : f) out.emplace_back(static_cast<float>(x.left.x()), static_cast<float>(x.left.y()));
  return out;
}

bool inside(const cv::Point2f& p, const cv::Size& size, int border) {
  return p.x >= static_cast<float>(border) && p.y >= static_cast<float>(border) &&
         p.x < static_cast<float>(size.width - border) && p.y < static_cast<float>(size.height - border);
}

double dist(const cv::Point2f& a, const cv::Point2f& b) { return std::hypot(a.x - b.x, a.y - b.y); }

double ms_since(std::chrono::steady_clock::time_point& t) {
  const auto now = std::chrono::steady_clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - t).count();
  t = now;
  return ms;
}

}  // namespace

void TrackerSettings::validate() const {
  if (max_features < 8 || max_features > 5000) {
    throw InvalidArgument("max_features = " + std::to_string(max_features) + " must be in [8, 5000]");
  }
  if (grid_cols < 1 || grid_rows < 1 || grid_cols > 64 || grid_rows > 64) {
    throw InvalidArgument("the detection grid must have 1..64 columns and rows");
  }
  require_positive("min_distance_px", min_distance_px);
  require_positive("quality", quality);
  if (klt_window < 5 || klt_window > 101) throw InvalidArgument("klt_window must be in [5, 101]");
  if (klt_levels < 0 || klt_levels > 8) throw InvalidArgument("klt_levels must be in [0, 8]");
  require_positive("fb_max_px", fb_max_px);
  require_positive("epipolar_max_px", epipolar_max_px);
  require_positive("min_disparity_px", min_disparity_px);
  require_positive("ransac_px", ransac_px);
}

StereoTracker::StereoTracker(const stereo::StereoCalib& calib, const TrackerSettings& settings)
    : calib_(calib), s_(settings) {
  s_.validate();
  require_positive("rectified focal length", calib.f);
  require_positive("baseline", calib.baseline_m);
}

void StereoTracker::reset() {
  prev_.clear();
  prev_pyr_.clear();
}

TrackedFrame StereoTracker::track(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right,
                                  const std::optional<Eigen::Matrix3d>& r_cur_prev) {
  if (left.empty() || right.empty() || left.type() != CV_8UC1 || right.type() != CV_8UC1 ||
      left.size() != right.size()) {
    throw InvalidArgument("StereoTracker: left and right must be 8-bit one-channel images of one size");
  }
  if (left.cols <= 2 * s_.border_px + 16 || left.rows <= 2 * s_.border_px + 16) {
    throw InvalidArgument("StereoTracker: images of " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                          " px are too small to track corners in");
  }
  TrackedFrame out;
  out.t_ns = t_ns;
  const cv::Size win(s_.klt_window, s_.klt_window);
  auto clock = std::chrono::steady_clock::now();
  std::vector<cv::Mat> pyr;
  cv::buildOpticalFlowPyramid(left, pyr, win, s_.klt_levels);
  out.stats.ms_pyramid = ms_since(clock);
  const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);

  std::vector<Feature> feats;
  if (!prev_.empty() && !prev_pyr_.empty()) {
    const std::vector<cv::Point2f> p0 = to_cv(prev_);
    // The gyro's rotation predicts each track (a pure rotation moves pixels by K R K^-1).
    std::vector<cv::Point2f> p1 = p0;
    int flags = 0;
    if (r_cur_prev) {
      Eigen::Matrix3d k;
      k << calib_.f, 0, calib_.cx0, 0, calib_.f, calib_.cy, 0, 0, 1;
      const Eigen::Matrix3d hmg = k * *r_cur_prev * k.inverse();
      for (auto& p : p1) {
        const Eigen::Vector3d q = hmg * Eigen::Vector3d(p.x, p.y, 1.0);
        if (q.z() > 1e-6) p = cv::Point2f(static_cast<float>(q.x() / q.z()), static_cast<float>(q.y() / q.z()));
      }
      flags = cv::OPTFLOW_USE_INITIAL_FLOW;
    }
    std::vector<unsigned char> st, st_back;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(prev_pyr_, pyr, p0, p1, st, err, win, s_.klt_levels, term, flags);
    std::vector<cv::Point2f> p0_back = p0;
    cv::calcOpticalFlowPyrLK(pyr, prev_pyr_, p1, p0_back, st_back, err, win, s_.klt_levels, term,
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    std::vector<cv::Point2f> a, b;
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < p0.size(); ++i) {
      if (st[i] && st_back[i] && inside(p1[i], left.size(), s_.border_px) && dist(p0[i], p0_back[i]) <= s_.fb_max_px) {
        a.push_back(p0[i]);
        b.push_back(p1[i]);
        idx.push_back(i);
      } else {
        ++out.stats.lost;
      }
    }
    std::vector<unsigned char> inl(a.size(), 1);
    if (a.size() >= 12) {
      const cv::Mat fm = cv::findFundamentalMat(a, b, cv::FM_RANSAC, s_.ransac_px, 0.999, inl);
      if (fm.empty()) std::fill(inl.begin(), inl.end(), 1);
    }
    for (std::size_t j = 0; j < a.size(); ++j) {
      if (!inl[j]) {
        ++out.stats.rejected;
        continue;
      }
      Feature f = prev_[idx[j]];
      f.left = Eigen::Vector2d(b[j].x, b[j].y);
      f.right_u.reset();
      ++f.age;
      feats.push_back(f);
    }
    out.stats.tracked = feats.size();
  }
  out.stats.ms_temporal = ms_since(clock);
  detect(left, feats, out.stats.added);
  out.stats.ms_detect = ms_since(clock);
  match_stereo(pyr, right, feats);
  out.stats.ms_stereo = ms_since(clock);
  for (const auto& f : feats) out.stats.stereo += f.right_u ? 1U : 0U;
  out.stats.tracks = feats.size();
  out.features = feats;
  prev_ = std::move(feats);
  prev_pyr_ = std::move(pyr);
  return out;
}

void StereoTracker::detect(const cv::Mat& left, std::vector<Feature>& feats, std::size_t& added) {
  const int want = s_.max_features - static_cast<int>(feats.size());
  if (want <= 0) return;
  cv::Mat mask(left.size(), CV_8UC1, cv::Scalar(255));
  for (const auto& f : feats) {
    cv::circle(mask, cv::Point(static_cast<int>(std::lround(f.left.x())), static_cast<int>(std::lround(f.left.y()))),
               static_cast<int>(s_.min_distance_px), cv::Scalar(0), cv::FILLED);
  }
  // Per grid cell, so that corners spread over the image (a textured corner of the scene does not
  // take them all): each cell may hold an equal share of max_features.
  const int cells = s_.grid_cols * s_.grid_rows;
  const int per_cell = std::max(1, (s_.max_features + cells - 1) / cells);
  const int cw = left.cols / s_.grid_cols, ch = left.rows / s_.grid_rows;
  std::vector<int> have(static_cast<std::size_t>(cells), 0);
  for (const auto& f : feats) {
    const int cx = std::clamp(static_cast<int>(f.left.x()) / std::max(1, cw), 0, s_.grid_cols - 1);
    const int cy = std::clamp(static_cast<int>(f.left.y()) / std::max(1, ch), 0, s_.grid_rows - 1);
    ++have[static_cast<std::size_t>(cy * s_.grid_cols + cx)];
  }
  int budget = want;
  for (int gy = 0; gy < s_.grid_rows && budget > 0; ++gy) {
    for (int gx = 0; gx < s_.grid_cols && budget > 0; ++gx) {
      const int n = std::min(budget, per_cell - have[static_cast<std::size_t>(gy * s_.grid_cols + gx)]);
      if (n <= 0) continue;
      const cv::Rect cell(gx * cw, gy * ch, gx == s_.grid_cols - 1 ? left.cols - gx * cw : cw,
                          gy == s_.grid_rows - 1 ? left.rows - gy * ch : ch);
      std::vector<cv::Point2f> corners;
      cv::goodFeaturesToTrack(left(cell), corners, n, s_.quality, s_.min_distance_px, mask(cell), 3);
      for (const auto& c : corners) {
        const cv::Point2f p(c.x + static_cast<float>(cell.x), c.y + static_cast<float>(cell.y));
        if (!inside(p, left.size(), s_.border_px)) continue;
        Feature f;
        f.id = next_id_++;
        f.left = Eigen::Vector2d(p.x, p.y);
        feats.push_back(f);
        ++added;
        --budget;
      }
    }
  }
}

void StereoTracker::match_stereo(const std::vector<cv::Mat>& left_pyr, const cv::Mat& right,
                                 std::vector<Feature>& feats) const {
  if (feats.empty()) return;
  const cv::Size win(s_.klt_window, s_.klt_window);
  std::vector<cv::Mat> rpyr;
  cv::buildOpticalFlowPyramid(right, rpyr, win, s_.klt_levels);
  const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  const std::vector<cv::Point2f> pl = to_cv(feats);
  std::vector<cv::Point2f> pr = pl, pl_back;
  std::vector<unsigned char> st, st_back;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(left_pyr, rpyr, pl, pr, st, err, win, s_.klt_levels, term);
  pl_back = pl;
  cv::calcOpticalFlowPyrLK(rpyr, left_pyr, pr, pl_back, st_back, err, win, s_.klt_levels, term,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  for (std::size_t i = 0; i < feats.size(); ++i) {
    if (!st[i] || !st_back[i] || !inside(pr[i], right.size(), 1)) continue;
    if (dist(pl[i], pl_back[i]) > s_.fb_max_px) continue;
    if (static_cast<double>(std::abs(pr[i].y - pl[i].y)) > s_.epipolar_max_px) continue;
    const double d = static_cast<double>(pl[i].x - pr[i].x);
    if (d < s_.min_disparity_px) continue;
    feats[i].right_u = static_cast<double>(pr[i].x);
  }
}

}  // namespace nav4d::vio
