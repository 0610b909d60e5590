/// @file
/// @brief Stereo rectification with OpenCV.
#include "nav4d/stereo/rectification.hpp"

#include <algorithm>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/image/png.hpp"
#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::stereo {
namespace {

cv::Mat camera_matrix(const io::CameraSensor& s) {
  const auto& k = s.intrinsics;
  return (cv::Mat_<double>(3, 3) << k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1);
}

cv::Mat distortion(const io::CameraSensor& s) {
  cv::Mat d = cv::Mat::zeros(1, 4, CV_64F);
  for (std::size_t i = 0; i < s.distortion.size() && i < 4; ++i) d.at<double>(0, static_cast<int>(i)) = s.distortion[i];
  return d;
}

}  // namespace

Rectifier::Rectifier(const io::CameraSensor& left, const io::CameraSensor& right) {
  if (left.width != right.width || left.height != right.height) {
    throw InvalidArgument("stereo cameras differ in resolution: " + std::to_string(left.width) + "x" +
                          std::to_string(left.height) + " vs " + std::to_string(right.width) + "x" +
                          std::to_string(right.height));
  }
  size_ = cv::Size(left.width, left.height);
  // x_cam1 = R x_cam0 + T.
  const Eigen::Isometry3d t_c1_c0 = right.t_body_sensor.inverse() * left.t_body_sensor;
  if (t_c1_c0.translation().norm() < 1e-4)
    throw InvalidArgument("stereo baseline is below 0.1 mm: check T_BS of both cameras");
  cv::Mat R(3, 3, CV_64F), T(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R.at<double>(i, j) = t_c1_c0.linear()(i, j);
    T.at<double>(i, 0) = t_c1_c0.translation()(i);
  }
  const cv::Mat k0 = camera_matrix(left), k1 = camera_matrix(right), d0 = distortion(left), d1 = distortion(right);
  cv::Mat r0, r1, p0, p1, q;
  cv::stereoRectify(k0, d0, k1, d1, size_, R, T, r0, r1, p0, p1, q, cv::CALIB_ZERO_DISPARITY, 0.0, size_);
  cv::initUndistortRectifyMap(k0, d0, r0, p0, size_, CV_32FC1, map0x_, map0y_);
  cv::initUndistortRectifyMap(k1, d1, r1, p1, size_, CV_32FC1, map1x_, map1y_);
  calib_.f = p0.at<double>(0, 0);
  calib_.cx0 = p0.at<double>(0, 2);
  calib_.cy = p0.at<double>(1, 2);
  calib_.doffs = p1.at<double>(0, 2) - p0.at<double>(0, 2);
  calib_.baseline_m = -p1.at<double>(0, 3) / p1.at<double>(0, 0);
  if (!(calib_.baseline_m > 0)) {
    throw InvalidArgument("cam1 is not to the right of cam0 after rectification (baseline " +
                          fmt_num(calib_.baseline_m, 4) + " m): swap the cameras");
  }
  Eigen::Matrix3d r0e;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r0e(i, j) = r0.at<double>(i, j);
  }
  t_body_rect_ = left.t_body_sensor;
  t_body_rect_.linear() = left.t_body_sensor.linear() * r0e.transpose();
}

StereoPair Rectifier::rectify(const cv::Mat& left_raw, const cv::Mat& right_raw) const {
  if (left_raw.size() != size_ || right_raw.size() != size_) {
    throw InvalidArgument("raw images are " + std::to_string(left_raw.cols) + "x" + std::to_string(left_raw.rows) +
                          " and " + std::to_string(right_raw.cols) + "x" + std::to_string(right_raw.rows) +
                          " but the calibration is for " + std::to_string(size_.width) + "x" +
                          std::to_string(size_.height));
  }
  StereoPair p;
  cv::remap(left_raw, p.left, map0x_, map0y_, cv::INTER_LINEAR);
  cv::remap(right_raw, p.right, map1x_, map1y_, cv::INTER_LINEAR);
  p.calib = calib_;
  return p;
}

Rectifier asl_rectifier(const std::filesystem::path& stereo_root, const io::CameraFolder& cam0,
                        const io::CameraFolder& cam1) {
  if (cam0.sensor.width != cam1.sensor.width || cam0.sensor.height != cam1.sensor.height) {
    throw DataError("'" + (stereo_root / "cam1" / "sensor.yaml").string() + "': resolution " +
                    std::to_string(cam1.sensor.width) + "x" + std::to_string(cam1.sensor.height) + ", but cam0's is " +
                    std::to_string(cam0.sensor.width) + "x" + std::to_string(cam0.sensor.height) +
                    ": a stereo pair needs two cameras of one size");
  }
  return {cam0.sensor, cam1.sensor};
}

namespace {

std::size_t side_index(int side) {
  if (side != 0 && side != 1)
    throw InvalidArgument("shared stereo pairs: side " + std::to_string(side) + ", not 0 or 1");
  return static_cast<std::size_t>(side);
}

}  // namespace

std::optional<StereoPair> SharedPairs::take(int side, std::int64_t t_ns) {
  const std::size_t me = side_index(side);
  const std::lock_guard<std::mutex> lock(m_);
  passed_[me] = std::max(passed_[me], t_ns);
  for (auto it = kept_.begin(); it != kept_.end() && it->first < t_ns;) {
    it = it->second.side != side ? kept_.erase(it) : std::next(it);
  }
  const auto it = kept_.find(t_ns);
  if (it == kept_.end() || it->second.side == side) return std::nullopt;
  StereoPair p = std::move(it->second.pair);
  kept_.erase(it);
  ++handed_;
  return p;
}

void SharedPairs::offer(int side, std::int64_t t_ns, const StereoPair& pair) {
  const std::size_t other = 1 - side_index(side);
  const std::lock_guard<std::mutex> lock(m_);
  // The other side has been there (and decoded it itself), or it lags too far: not kept.
  if (t_ns <= passed_[other] || kept_.size() >= capacity_) return;
  kept_.insert_or_assign(t_ns, Kept{pair, side});
}

std::size_t SharedPairs::handed() const {
  const std::lock_guard<std::mutex> lock(m_);
  return handed_;
}

PairReader::PairReader(const Rectifier& rect, std::vector<Frame> frames, std::shared_ptr<SharedPairs> shared, int side)
    : rect_(rect), frames_(std::move(frames)), shared_(std::move(shared)), side_(side) {
  if (shared_) (void)side_index(side);
}

PairReader::~PairReader() {
  if (!pending_.valid()) return;
  try {
    pending_.wait();
  } catch (...) {
    // A destructor does not throw; the pair is not wanted.
  }
}

PairReader::Pair PairReader::read(std::size_t i) const {
  const Frame& f = frames_[i];
  Pair p;
  p.t_ns = f.t_ns;
  if (shared_) {
    if (auto pair = shared_->take(side_, f.t_ns)) {
      p.rectified = std::move(*pair);
      return p;
    }
  }
  cv::Mat l, r;
  for (const auto& [img, path] : {std::pair{&l, &f.left}, std::pair{&r, &f.right}}) {
    try {
      *img = image::read_png(*path, image::PngPixels::kGray8);
    } catch (const IoError& e) {
      p.unreadable = *path;
      p.problem = e.what();
      return p;
    }
  }
  // A frame of another size (a camera swapped or re-configured mid-recording) is skipped like an
  // unreadable one rather than stopping the run.
  for (const auto& [img, path] : {std::pair{&l, &f.left}, std::pair{&r, &f.right}}) {
    if (img->size() != rect_.size()) {
      p.unreadable = *path;
      p.problem = "image '" + path->string() + "' is " + std::to_string(img->cols) + "x" + std::to_string(img->rows) +
                  " but the calibration is for " + std::to_string(rect_.size().width) + "x" +
                  std::to_string(rect_.size().height);
      return p;
    }
  }
  p.rectified = rect_.rectify(l, r);
  if (shared_) shared_->offer(side_, f.t_ns, p.rectified);
  return p;
}

std::optional<PairReader::Pair> PairReader::next() {
  if (next_ >= frames_.size()) return std::nullopt;
  Pair p = pending_.valid() ? pending_.get() : read(next_);
  ++next_;
  if (next_ < frames_.size()) pending_ = std::async(std::launch::async, [this, i = next_] { return read(i); });
  return p;
}

std::vector<PairReader::Frame> matched_frames(const io::CameraFolder& cam0, const io::CameraFolder& cam1,
                                              std::size_t* unmatched) {
  std::map<std::int64_t, std::filesystem::path> right;
  for (const auto& f : cam1.frames) right[f.t_ns] = f.image;
  std::vector<PairReader::Frame> out;
  std::size_t missing = 0;
  for (const auto& f : cam0.frames) {
    const auto it = right.find(f.t_ns);
    if (it == right.end()) {
      ++missing;
      continue;
    }
    out.push_back({f.t_ns, f.image, it->second});
  }
  if (unmatched != nullptr) *unmatched = missing;
  return out;
}

std::vector<PairReader::Frame> frames_within(std::vector<PairReader::Frame> frames, std::int64_t offset_ns,
                                             std::int64_t t0_ns, std::int64_t t1_ns, std::size_t* outside) {
  const auto out = std::remove_if(frames.begin(), frames.end(), [&](const PairReader::Frame& f) {
    return f.t_ns + offset_ns < t0_ns || f.t_ns + offset_ns > t1_ns;
  });
  if (outside) *outside = static_cast<std::size_t>(frames.end() - out);
  frames.erase(out, frames.end());
  return frames;
}

}  // namespace nav4d::stereo
