/// @file
/// @brief Stereo sequences of ASL folders.
#include "nav4d/stereo/stereo_sequence.hpp"

#include <iomanip>
#include <memory>
#include <ostream>
#include <utility>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/image/png.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/stereo/rectification.hpp"

namespace nav4d::stereo {

StereoSequence asl_sequence(const std::filesystem::path& stereo_root, std::shared_ptr<SharedPairs> shared, int side) {
  const io::CameraFolder cam0 = io::read_camera_folder(stereo_root / "cam0");
  const io::CameraFolder cam1 = io::read_camera_folder(stereo_root / "cam1");
  // What the reader needs lives as long as the sequence (and its copies).
  struct Source {
    Rectifier rect;
    std::vector<PairReader::Frame> frames;
    std::shared_ptr<PairReader> reader;
    std::size_t expect = 0;
    std::shared_ptr<SharedPairs> shared;
    int side = 0;
  };
  auto src =
      std::make_shared<Source>(Source{asl_rectifier(stereo_root, cam0, cam1), {}, nullptr, 0, std::move(shared), side});
  StereoSequence seq;
  seq.calib = src->rect.calib();
  seq.t_body_cam = src->rect.t_body_rectified();
  seq.name = stereo_root.string();
  src->frames = matched_frames(cam0, cam1, &seq.unmatched);
  seq.missing = cam0.missing_images + cam1.missing_images;
  for (const auto& f : src->frames) seq.stamps_ns.push_back(f.t_ns);
  seq.read = [src](std::size_t i) {
    if (!src->reader || i != src->expect) {
      src->reader = std::make_shared<PairReader>(
          src->rect,
          std::vector<PairReader::Frame>(src->frames.begin() + static_cast<std::ptrdiff_t>(i), src->frames.end()),
          src->shared, src->side);
    }
    src->expect = i + 1;
    auto pair = src->reader->next();
    if (!pair || !pair->unreadable.empty()) return StereoPair{};
    return std::move(pair->rectified);
  };
  return seq;
}

namespace {

void write_sensor_yaml(const std::filesystem::path& file, const StereoCalib& c, const Eigen::Isometry3d& t_bs,
                       const cv::Size& size, double rate_hz, const std::string& comment) {
  write_file_atomically(file, [&](std::ostream& os) {
    os << "%YAML:1.0\nsensor_type: camera\ncomment: " << comment << "\nT_BS:\n  cols: 4\n  rows: 4\n  data: ["
       << std::setprecision(17);
    const Eigen::Matrix4d m = t_bs.matrix();
    for (int r = 0; r < 4; ++r) {
      for (int k = 0; k < 4; ++k) os << m(r, k) << (r == 3 && k == 3 ? "]\n" : ", ");
    }
    os << "rate_hz: " << rate_hz << "\nresolution: [" << size.width << ", " << size.height << "]\n"
       << "camera_model: pinhole\nintrinsics: [" << c.f << ", " << c.f << ", " << c.cx0 << ", " << c.cy << "]\n"
       << "distortion_model: radial-tangential\ndistortion_coefficients: [0.0, 0.0, 0.0, 0.0]\n";
  });
}

}  // namespace

void write_asl_cameras(const StereoSequence& seq, const std::filesystem::path& root) {
  if (!seq.read) throw InvalidArgument("stereo sequence '" + seq.name + "' has no frame reader");
  std::string rows;
  cv::Size size;
  for (std::size_t i = 0; i < seq.stamps_ns.size(); ++i) {
    const StereoPair p = seq.read(i);
    if (p.left.empty() || p.right.empty()) {
      throw InvalidArgument("stereo sequence '" + seq.name + "': frame " + std::to_string(i) + " is unreadable");
    }
    size = p.left.size();
    const std::string name = std::to_string(seq.stamps_ns[i]) + ".png";
    for (const auto& [cam, image] : {std::pair{"cam0", &p.left}, std::pair{"cam1", &p.right}}) {
      ensure_directory(root / cam / "data");
      image::write_png(root / cam / "data" / name, *image);
    }
    rows += std::to_string(seq.stamps_ns[i]) + "," + name + "\n";
  }
  const double span_s = seq.stamps_ns.size() > 1
                            ? static_cast<double>(seq.stamps_ns[seq.stamps_ns.size() - 1] - seq.stamps_ns[0]) * 1e-9
                            : 0.0;
  const double rate_hz = span_s > 0 ? static_cast<double>(seq.stamps_ns.size() - 1) / span_s : 0.0;
  Eigen::Isometry3d t_left_right = Eigen::Isometry3d::Identity();
  t_left_right.translation().x() = seq.calib.baseline_m;
  for (const auto& [cam, t_bs] :
       {std::pair{"cam0", seq.t_body_cam}, std::pair{"cam1", seq.t_body_cam * t_left_right}}) {
    ensure_directory(root / cam);
    write_sensor_yaml(root / cam / "sensor.yaml", seq.calib, t_bs, size, rate_hz, seq.name + " " + cam);
    write_file_atomically(root / cam / "data.csv", [&](std::ostream& os) {
      os << "#timestamp [ns],filename\n" << rows;
    });
  }
}

}  // namespace nav4d::stereo
