/// @file
/// @brief Rectification of a calibrated stereo rig (ASL/EuRoC cam0 + cam1) with OpenCV's
/// stereoRectify and initUndistortRectifyMap; the rectified focal length and baseline carry the
/// disparity to metric depth.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/io/camera_io.hpp"
#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::stereo {

/// Precomputed rectification of one rig; built once, applied to every frame pair.
class Rectifier {
 public:
  /// Throws InvalidArgument if the cameras' resolutions differ or the baseline is ~0.
  Rectifier(const io::CameraSensor& left, const io::CameraSensor& right);
  /// Undistorts and rectifies a raw pair (8-bit, the calibrated size).
  [[nodiscard]] StereoPair rectify(const cv::Mat& left_raw, const cv::Mat& right_raw) const;
  /// The rectified pair's calibration (doffs = 0, baseline in metres).
  [[nodiscard]] const StereoCalib& calib() const { return calib_; }
  /// Pose of the rectified left camera in the body (IMU) frame: T_BS of cam0 times the
  /// rectifying rotation.
  [[nodiscard]] const Eigen::Isometry3d& t_body_rectified() const { return t_body_rect_; }
  [[nodiscard]] cv::Size size() const { return size_; }

 private:
  cv::Size size_;
  cv::Mat map0x_, map0y_, map1x_, map1y_;
  StereoCalib calib_;
  Eigen::Isometry3d t_body_rect_ = Eigen::Isometry3d::Identity();
};

/// The rectifier of an ASL rig's cam0/ and cam1/ under `stereo_root` (read with
/// io::read_camera_folder); cameras of different sizes: DataError naming cam1/sensor.yaml.
[[nodiscard]] Rectifier asl_rectifier(const std::filesystem::path& stereo_root, const io::CameraFolder& cam0,
                                      const io::CameraFolder& cam1);

/// Rectified pairs handed from one reader of a sequence to another: two readers of the same
/// frames (in `nav4d run`, the VIO's and the perception's), sides 0 and 1, that share one decode
/// each pair once as long as the one behind is at most `capacity` pairs behind (each pair two
/// images: 722 KB at 752x480). Whoever reads a pair first offers it; the other side takes it.
/// The images are shared, not copied: neither reader may write into them. Thread-safe.
class SharedPairs {
 public:
  explicit SharedPairs(std::size_t capacity) : capacity_(capacity) {}
  /// The pair of `t_ns` if the other side offered it; what it offered before `t_ns` is dropped
  /// (this side has passed it). `side` 0 or 1, else InvalidArgument.
  [[nodiscard]] std::optional<StereoPair> take(int side, std::int64_t t_ns);
  /// Kept for the other side unless it is full or the other side has passed `t_ns` already.
  void offer(int side, std::int64_t t_ns, const StereoPair& pair);
  /// Pairs handed over so far (each one decode saved).
  [[nodiscard]] std::size_t handed() const;

 private:
  struct Kept {
    StereoPair pair;
    int side = 0;  ///< who offered it
  };
  std::size_t capacity_;
  mutable std::mutex m_;
  std::map<std::int64_t, Kept> kept_;
  std::array<std::int64_t, 2> passed_{std::numeric_limits<std::int64_t>::min(),
                                      std::numeric_limits<std::int64_t>::min()};
  std::size_t handed_ = 0;
};

/// The rectified pairs of a list of frames, each decoded and rectified one pair ahead of the
/// caller on a background thread: pair k + 1 is read while the caller works on pair k (the
/// decoding of two PNGs and their rectification then overlap the caller's serial work). The
/// rectifier must outlive the reader.
class PairReader {
 public:
  struct Frame {
    std::int64_t t_ns = 0;
    std::filesystem::path left, right;
  };
  struct Pair {
    std::int64_t t_ns = 0;
    StereoPair rectified;              ///< empty images when `unreadable` is set
    std::filesystem::path unreadable;  ///< the image that could not be decoded or has the wrong size, if any
    std::string problem;               ///< what is wrong with it, a sentence naming it
  };
  /// With `shared`, the pairs another reader of the same frames offered are taken rather than
  /// decoded, and those decoded here are offered to it.
  PairReader(const Rectifier& rect, std::vector<Frame> frames, std::shared_ptr<SharedPairs> shared = nullptr,
             int side = 0);
  /// Waits for the pair being read.
  ~PairReader();
  PairReader(const PairReader&) = delete;
  PairReader& operator=(const PairReader&) = delete;
  /// The next pair in the order of the frames; nullopt after the last. Rethrows what reading it
  /// threw (a raw image of the wrong size: InvalidArgument).
  [[nodiscard]] std::optional<Pair> next();
  /// The number of frames, read or not.
  [[nodiscard]] std::size_t size() const { return frames_.size(); }

 private:
  [[nodiscard]] Pair read(std::size_t i) const;
  const Rectifier& rect_;
  std::vector<Frame> frames_;
  std::shared_ptr<SharedPairs> shared_;
  int side_ = 0;
  std::size_t next_ = 0;
  std::future<Pair> pending_;
};

/// The stereo frames of an ASL recording, in time order: each cam0 image with the cam1 image of
/// the same timestamp. `unmatched` (if given) counts the cam0 images without one.
[[nodiscard]] std::vector<PairReader::Frame> matched_frames(const io::CameraFolder& cam0, const io::CameraFolder& cam1,
                                                            std::size_t* unmatched = nullptr);
/// The frames whose time t_ns + offset_ns lies in [t0_ns, t1_ns] (say, on the IMU's clock within a
/// trajectory); `outside`, if given, counts the others.
[[nodiscard]] std::vector<PairReader::Frame> frames_within(std::vector<PairReader::Frame> frames,
                                                           std::int64_t offset_ns, std::int64_t t0_ns,
                                                           std::int64_t t1_ns, std::size_t* outside = nullptr);

}  // namespace nav4d::stereo
