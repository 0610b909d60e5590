/// @file
/// @brief The colour-wheel picture of a 3-D flow field (perception's sensor maps).
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/image/png.hpp"
#include "nav4d/perception/perceiver.hpp"

namespace nav4d::perception {

void write_flow_picture(const std::filesystem::path& file, const cv::Mat& flow, double max_mps,
                        const std::string& title) {
  const int W = flow.cols, H = flow.rows;
  const double vmax = max_mps > 0 ? max_mps : 1.0;
  cv::Mat hsv(H, W, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const cv::Vec3f f = flow.at<cv::Vec3f>(v, u);
      if (!std::isfinite(f[0])) continue;
      const double ang =
          std::atan2(static_cast<double>(f[1]), static_cast<double>(f[0]));  // image plane: x right, y down
      const double mag = std::sqrt(static_cast<double>(f.dot(f)));
      hsv.at<cv::Vec3b>(v, u) =
          cv::Vec3b(static_cast<std::uint8_t>(std::lround((ang + M_PI) / (2 * M_PI) * 179.0)),
                    static_cast<std::uint8_t>(std::lround(255.0 * std::min(1.0, mag / vmax))), 255);
    }
  }
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  // Legend: the colour wheel and the scale, below the map.
  const int leg = 90;
  cv::Mat canvas(H + leg, W, CV_8UC3, cv::Scalar(255, 255, 255));
  bgr.copyTo(canvas(cv::Rect(0, 0, W, H)));
  const int R = 36, cxw = 45, cyw = H + leg / 2;
  for (int y = -R; y <= R; ++y) {
    for (int x = -R; x <= R; ++x) {
      const double rr = std::hypot(x, y);
      if (rr > R) continue;
      const double ang = std::atan2(static_cast<double>(y), static_cast<double>(x));
      cv::Mat px(1, 1, CV_8UC3,
                 cv::Scalar(std::round((ang + M_PI) / (2 * M_PI) * 179.0), std::round(255.0 * rr / R), 255));
      cv::cvtColor(px, px, cv::COLOR_HSV2BGR);
      canvas.at<cv::Vec3b>(cyw + y, cxw + x) = px.at<cv::Vec3b>(0, 0);
    }
  }
  std::ostringstream os;
  os.precision(3);
  os << title << "   hue: direction (x right, y down), saturation: |change| up to " << vmax
     << " m/s, black: no estimate";
  cv::putText(canvas, os.str(), cv::Point(95, H + 40), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::putText(canvas, "wheel edge = " + fmt_num(vmax, 2) + " m/s", cv::Point(95, H + 62), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  image::write_png(file, canvas, image::PngFilter::kNone);
}

}  // namespace nav4d::perception
