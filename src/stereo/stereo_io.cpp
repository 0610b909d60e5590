/// @file
/// @brief Stereo file formats.
#include "nav4d/stereo/stereo_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/parse.hpp"
#include "nav4d/image/png.hpp"

namespace nav4d::stereo {
namespace fs = std::filesystem;

namespace {

/// Parses "[f 0 cx; 0 f cy; 0 0 1]" with any whitespace.
cv::Matx33d parse_cam(const std::string& text, const std::string& file, std::size_t line, const std::string& key) {
  std::string t = text;
  for (char& ch : t) {
    if (ch == '[' || ch == ']' || ch == ';') ch = ' ';
  }
  const auto f = split_whitespace(t);
  if (f.size() != 9) {
    throw ParseError(file, line, key,
                     "expected a 3x3 matrix [f 0 cx; 0 f cy; 0 0 1], got " + std::to_string(f.size()) + " numbers");
  }
  cv::Matx33d m;
  for (int i = 0; i < 9; ++i) {
    const auto v = parse_double(f[static_cast<std::size_t>(i)]);
    if (!v) throw ParseError(file, line, key, "'" + std::string(f[static_cast<std::size_t>(i)]) + "' is not a number");
    m(i / 3, i % 3) = *v;
  }
  return m;
}

}  // namespace

StereoCalib read_middlebury_calib(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError("cannot open calibration '" + file.string() + "'");
  StereoCalib c;
  bool have_cam0 = false, have_doffs = false, have_baseline = false;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key(trim(std::string_view(line).substr(0, eq)));
    const std::string val(trim(std::string_view(line).substr(eq + 1)));
    const auto number = [&]() {
      const auto v = parse_double(val);
      if (!v) throw ParseError(file.string(), n, key, "'" + val + "' is not a number");
      return *v;
    };
    if (key == "cam0") {
      const auto m = parse_cam(val, file.string(), n, key);
      c.f = m(0, 0);
      c.cx0 = m(0, 2);
      c.cy = m(1, 2);
      have_cam0 = true;
    } else if (key == "doffs") {
      c.doffs = number();
      have_doffs = true;
    } else if (key == "baseline") {
      c.baseline_m = number() / 1000.0;
      have_baseline = true;
    } else if (key == "ndisp") {
      const double nd = number();
      if (!(nd >= 0 && nd <= 65536) || nd != std::floor(nd)) {
        throw ParseError(file.string(), 0, "ndisp", "expected a whole number of disparities in [0, 65536]");
      }
      c.ndisp = static_cast<int>(nd);
    }
  }
  if (!have_cam0) throw ParseError(file.string(), 0, "cam0", "missing");
  if (!have_baseline) throw ParseError(file.string(), 0, "baseline", "missing");
  if (!have_doffs) throw ParseError(file.string(), 0, "doffs", "missing");
  if (!(c.f > 0) || !(c.baseline_m > 0)) {
    throw ParseError(file.string(), 0, "cam0/baseline", "focal length and baseline must be > 0");
  }
  return c;
}

StereoPair read_pair(const fs::path& left, const fs::path& right, const std::optional<fs::path>& calib) {
  StereoPair p;
  for (const auto& [path, img] : {std::pair{left, &p.left}, std::pair{right, &p.right}}) {
    *img = image::read_png(path, image::PngPixels::kBgr8);
  }
  if (p.left.size() != p.right.size()) {
    throw IoError("left image " + left.string() + " is " + std::to_string(p.left.cols) + "x" +
                  std::to_string(p.left.rows) + " but right image " + right.string() + " is " +
                  std::to_string(p.right.cols) + "x" + std::to_string(p.right.rows));
  }
  if (calib) p.calib = read_middlebury_calib(*calib);
  return p;
}

void write_pfm(const fs::path& file, const cv::Mat& disparity) {
  CV_Assert(disparity.type() == CV_32F);
  write_file_atomically(
      file,
      [&](std::ostream& os) {
        os << "Pf\n" << disparity.cols << ' ' << disparity.rows << "\n-1.0\n";
        for (int y = disparity.rows - 1; y >= 0; --y) {
          os.write(reinterpret_cast<const char*>(disparity.ptr<float>(y)),
                   static_cast<std::streamsize>(disparity.cols * 4));
        }
      },
      true);
}

cv::Mat read_pfm(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError("cannot open '" + file.string() + "'");
  std::string magic;
  int w = 0, h = 0;
  double scale = 0;
  in >> magic >> w >> h >> scale;
  if (!in || (magic != "Pf" && magic != "PF"))
    throw ParseError(file.string(), 1, "header", "not a PFM file (expected 'Pf')");
  if (magic == "PF") throw ParseError(file.string(), 1, "header", "colour PFM ('PF') is not a disparity map");
  if (w <= 0 || h <= 0 || w > 100000 || h > 100000) throw ParseError(file.string(), 2, "size", "invalid size");
  in.get();  // the single whitespace after the scale
  // The header's size against the file's before allocating (a corrupt header would ask for up
  // to 40 GB).
  const auto data_start = static_cast<std::uintmax_t>(in.tellg());
  std::error_code ec;
  const std::uintmax_t file_size = fs::file_size(file, ec);
  const std::uintmax_t need = static_cast<std::uintmax_t>(w) * static_cast<std::uintmax_t>(h) * 4u;
  if (!ec && file_size < data_start + need) {
    throw ParseError(file.string(), 0, "data",
                     "truncated: the header says " + std::to_string(w) + "x" + std::to_string(h) + ", " +
                         std::to_string(need) + " bytes of floats, the file holds " +
                         std::to_string(file_size - std::min(file_size, data_start)));
  }
  cv::Mat m(h, w, CV_32F);
  for (int y = h - 1; y >= 0; --y) {
    in.read(reinterpret_cast<char*>(m.ptr<float>(y)), static_cast<std::streamsize>(w) * 4);
    if (!in)
      throw ParseError(file.string(), 0, "data",
                       "truncated: expected " + std::to_string(w * h * 4) + " bytes of floats");
  }
  if (scale > 0) {  // big-endian
    for (int y = 0; y < h; ++y) {
      auto* p = reinterpret_cast<std::uint32_t*>(m.ptr<float>(y));
      for (int x = 0; x < w; ++x) p[x] = __builtin_bswap32(p[x]);
    }
  }
  return m;
}

cv::Mat read_disparity(const fs::path& file, double scale) {
  if (file.extension() == ".pfm") return read_pfm(file);
  const cv::Mat raw = image::read_png(file, image::PngPixels::kGrayAnyDepth, "disparity image");
  if (!(scale > 0)) throw InvalidArgument("ground-truth scale = " + fmt_num(scale) + " must be > 0");
  cv::Mat d;
  raw.convertTo(d, CV_32F, 1.0 / scale);
  d.setTo(std::numeric_limits<float>::infinity(), raw == 0);  // 0 = unknown in Middlebury PNGs
  return d;
}

cv::Mat depth_from_disparity(const cv::Mat& disparity, const StereoCalib& calib) {
  CV_Assert(disparity.type() == CV_32F);
  cv::Mat depth(disparity.size(), CV_32F);
  const float inf = std::numeric_limits<float>::infinity();
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    float* z = depth.ptr<float>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      const double den = static_cast<double>(d[x]) + calib.doffs;
      z[x] = std::isfinite(d[x]) && den > 0 ? static_cast<float>(calib.baseline_m * calib.f / den) : inf;
    }
  }
  return depth;
}

void write_depth_png(const fs::path& file, const cv::Mat& depth_m) {
  cv::Mat mm(depth_m.size(), CV_16U, cv::Scalar(0));
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* d = depth_m.ptr<float>(y);
    auto* o = mm.ptr<std::uint16_t>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      if (std::isfinite(d[x]) && d[x] > 0.0f && d[x] * 1000.0f < 65535.0f)
        o[x] = static_cast<std::uint16_t>(std::lround(d[x] * 1000.0f));
    }
  }
  image::write_png(file, mm);
}

void write_preview(const fs::path& file, const cv::Mat& values, double vmin, double vmax, const std::string& unit) {
  cv::Mat norm(values.size(), CV_8U, cv::Scalar(0));
  cv::Mat valid(values.size(), CV_8U, cv::Scalar(0));
  const double span = vmax > vmin ? vmax - vmin : 1.0;
  for (int y = 0; y < values.rows; ++y) {
    const float* v = values.ptr<float>(y);
    for (int x = 0; x < values.cols; ++x) {
      if (std::isfinite(v[x])) {
        norm.at<uchar>(y, x) = cv::saturate_cast<uchar>(255.0 * (static_cast<double>(v[x]) - vmin) / span);
        valid.at<uchar>(y, x) = 255;
      }
    }
  }
  cv::Mat color;
  cv::applyColorMap(norm, color, cv::COLORMAP_TURBO);
  color.setTo(cv::Scalar(0, 0, 0), valid == 0);
  // Colour bar with labels below the image.
  const int bar_h = 40;
  cv::Mat canvas(color.rows + bar_h, color.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  color.copyTo(canvas(cv::Rect(0, 0, color.cols, color.rows)));
  cv::Mat ramp(1, 256, CV_8U);
  for (int i = 0; i < 256; ++i) ramp.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::Mat ramp_c;
  cv::applyColorMap(ramp, ramp_c, cv::COLORMAP_TURBO);
  // The bar spans the image less 60 px each side; a narrow image (below 130 px) gets a bar
  // within it (the fixed margins were an OpenCV ROI assertion on images up to 129 px wide).
  const int margin = color.cols >= 130 ? 60 : color.cols / 8;
  const int bw = std::max(1, color.cols - 2 * margin);
  cv::Mat bar;
  cv::resize(ramp_c, bar, cv::Size(bw, 12), 0, 0, cv::INTER_LINEAR);
  bar.copyTo(canvas(cv::Rect(margin, color.rows + 4, bw, 12)));
  const auto label = [&](double v) {
    std::ostringstream os;
    os.precision(3);
    os << v << ' ' << unit;
    return os.str();
  };
  cv::putText(canvas, label(vmin), cv::Point(2, color.rows + 34), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  const std::string hi = label(vmax);
  cv::putText(canvas, hi, cv::Point(std::max(0, color.cols - 8 * static_cast<int>(hi.size())), color.rows + 34),
              cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  image::write_png(file, canvas, image::PngFilter::kNone);
}

std::size_t write_ply(const fs::path& file, const cv::Mat& depth_m, const cv::Mat& color, const StereoCalib& calib) {
  std::vector<char> body;
  std::size_t n = 0;
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* d = depth_m.ptr<float>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      if (!std::isfinite(d[x]) || d[x] <= 0.0f) continue;
      const double z = static_cast<double>(d[x]);
      const float pt[3] = {static_cast<float>((x - calib.cx0) * z / calib.f),
                           static_cast<float>((y - calib.cy) * z / calib.f), d[x]};
      cv::Vec3b c(128, 128, 128);
      if (!color.empty()) c = color.channels() == 3 ? color.at<cv::Vec3b>(y, x) : cv::Vec3b::all(color.at<uchar>(y, x));
      const unsigned char rgb[3] = {c[2], c[1], c[0]};
      const std::size_t off = body.size();
      body.resize(off + 15);
      std::memcpy(body.data() + off, pt, 12);
      std::memcpy(body.data() + off + 12, rgb, 3);
      ++n;
    }
  }
  write_file_atomically(
      file,
      [&](std::ostream& os) {
        os << "ply\nformat binary_little_endian 1.0\ncomment nav4d stereo point cloud, camera frame, metres\n"
           << "element vertex " << n << "\nproperty float x\nproperty float y\nproperty float z\n"
           << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
        os.write(body.data(), static_cast<std::streamsize>(body.size()));
      },
      true);
  return n;
}

std::pair<double, double> preview_range(const cv::Mat& m) {
  std::vector<float> v;
  v.reserve(m.total());
  for (int y = 0; y < m.rows; ++y) {
    const float* p = m.ptr<float>(y);
    for (int x = 0; x < m.cols; ++x) {
      if (std::isfinite(p[x])) v.push_back(p[x]);
    }
  }
  if (v.empty()) return {0.0, 1.0};
  const auto hi = v.begin() + static_cast<std::ptrdiff_t>(static_cast<double>(v.size() - 1) * 0.99);
  std::nth_element(v.begin(), hi, v.end());
  const double vmax = *hi;
  const double vmin = *std::min_element(v.begin(), v.end());
  return {vmin, vmax > vmin ? vmax : vmin + 1.0};
}

}  // namespace nav4d::stereo
