/// @file
/// @brief nav4d.stereo: the semi-global matcher on NumPy images (views, no copies), depth and the
/// stereo file formats.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <opencv2/core.hpp>

#include "bindings.hpp"
#include "nav4d/stereo/sgm_matcher.hpp"
#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::python {

namespace {

/// A cv::Mat header on a NumPy image: uint8 (H, W) or (H, W, 3) (BGR), rows may be padded but
/// each row's pixels must be contiguous. No copy: the array must outlive the header's use.
cv::Mat image_view(const py::handle& obj, const std::string& name) {
  const std::string expected = "a uint8 image array of shape (H, W) or (H, W, 3)";
  if (!py::isinstance<py::array>(obj))
    throw InvalidArgument(name + ": is a " + describe(obj) + ": expected " + expected);
  const auto a = py::reinterpret_borrow<py::array>(obj);
  if (!a.dtype().is(py::dtype::of<std::uint8_t>()) || (a.ndim() != 2 && a.ndim() != 3) ||
      (a.ndim() == 3 && a.shape(2) != 3)) {
    throw InvalidArgument(name + ": is a " + describe(obj) + ": expected " + expected);
  }
  const int channels = a.ndim() == 3 ? 3 : 1;
  const bool rows_contiguous =
      a.strides(a.ndim() - 1) == 1 && (channels == 1 || a.strides(1) == 3) && a.strides(0) >= a.shape(1) * channels;
  if (!rows_contiguous) {
    throw InvalidArgument(name + ": its rows are not contiguous (a transposed or strided view): expected " + expected +
                          " with contiguous rows (np.ascontiguousarray makes one)");
  }
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), channels == 3 ? CV_8UC3 : CV_8UC1,
                 const_cast<void*>(a.data()), static_cast<std::size_t>(a.strides(0)));
}

/// A float32 map (H, W), C-contiguous, as a cv::Mat header.
cv::Mat float_view(const py::handle& obj, const std::string& name) {
  const auto a = require_array<float>(obj, name, {-1, -1});
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_32F, const_cast<float*>(a.data()));
}

/// A NumPy array sharing a cv::Mat's pixels (the capsule holds a reference to them).
py::array to_array(const cv::Mat& mat) {
  NAV4D_ASSERT(mat.depth() == CV_32F || mat.depth() == CV_8U || mat.depth() == CV_16U, "unexpected image depth");
  auto* keep = new cv::Mat(mat);
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  const py::dtype dt = mat.depth() == CV_32F  ? py::dtype::of<float>()
                       : mat.depth() == CV_8U ? py::dtype::of<std::uint8_t>()
                                              : py::dtype::of<std::uint16_t>();
  std::vector<py::ssize_t> shape{mat.rows, mat.cols};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(mat.step[0]), static_cast<py::ssize_t>(mat.elemSize())};
  if (mat.channels() > 1) {
    shape.push_back(mat.channels());
    strides.push_back(static_cast<py::ssize_t>(mat.elemSize1()));
  }
  return py::array(dt, shape, strides, keep->data, owner);
}

stereo::SgmSettings sgm_settings(py::dict& k) {
  stereo::SgmSettings s;
  const auto set_int = [&](const char* key, int& out) {
    if (const auto v = take<int>(k, key)) out = *v;
  };
  const auto set_bool = [&](const char* key, bool& out) {
    if (const auto v = take<bool>(k, key)) out = *v;
  };
  set_int("min_disparity", s.min_disparity);
  set_int("num_disparities", s.num_disparities);
  set_int("paths", s.paths);
  set_int("p1", s.p1);
  set_int("p2", s.p2);
  set_bool("adaptive_p2", s.adaptive_p2);
  set_int("uniqueness_percent", s.uniqueness_percent);
  set_int("lr_max_diff", s.lr_max_diff);
  take_enum(k, "right_view", stereo::kRightViewNames, s.right_view);
  set_int("median", s.median);
  set_int("speckle_window", s.speckle_window);
  if (const auto v = take<double>(k, "speckle_range")) s.speckle_range = *v;
  set_int("threads", s.threads);
  set_bool("fill", s.fill);
  set_int("levels", s.levels);
  set_int("band", s.band);
  set_int("coarse_paths", s.coarse_paths);
  set_bool("reject_band_edges", s.reject_band_edges);
  set_bool("reject_range_ends", s.reject_range_ends);
  return s;
}

constexpr const char* kSgmKeys =
    "min_disparity, num_disparities, paths, p1, p2, adaptive_p2, uniqueness_percent, lr_max_diff, right_view, median, "
    "speckle_window, speckle_range, threads, fill, levels, band, coarse_paths, reject_band_edges, reject_range_ends";

class Matcher {
 public:
  explicit Matcher(stereo::SgmSettings s) : m_(s) {}
  py::array match(const py::handle& left, const py::handle& right) {
    const cv::Mat l = image_view(left, "left"), r = image_view(right, "right");
    {
      py::gil_scoped_release release;
      last_ = m_.match(l, r);
    }
    return to_array(last_.disparity);
  }
  py::dict last() const {
    py::dict d;
    d["valid_share"] = last_.valid_share;
    d["compute_ms"] = last_.compute_ms;
    d["cost_ms"] = last_.cost_ms;
    d["aggregate_ms"] = last_.aggregate_ms;
    d["select_ms"] = last_.select_ms;
    d["filter_ms"] = last_.filter_ms;
    return d;
  }
  const stereo::SgmSettings& settings() const { return m_.settings(); }

 private:
  stereo::SgmMatcher m_;
  stereo::DisparityResult last_;
};

}  // namespace

void bind_stereo(py::module_& m) {
  py::class_<stereo::StereoCalib>(m, "StereoCalib", "Pinhole calibration of a rectified pair (Middlebury convention).")
      .def(py::init([](double f, double cx0, double cy, double doffs, double baseline_m, int ndisp) {
             return stereo::StereoCalib{f, cx0, cy, doffs, baseline_m, ndisp};
           }),
           py::kw_only(), py::arg("f"), py::arg("cx0"), py::arg("cy"), py::arg("doffs") = 0.0, py::arg("baseline_m"),
           py::arg("ndisp") = 0)
      .def_readwrite("f", &stereo::StereoCalib::f, "focal length, px")
      .def_readwrite("cx0", &stereo::StereoCalib::cx0, "principal point x of the left camera, px")
      .def_readwrite("cy", &stereo::StereoCalib::cy, "principal point y, px")
      .def_readwrite("doffs", &stereo::StereoCalib::doffs, "cx1 - cx0, px")
      .def_readwrite("baseline_m", &stereo::StereoCalib::baseline_m)
      .def_readwrite("ndisp", &stereo::StereoCalib::ndisp, "search range suggested by the dataset (0: unknown)")
      .def("depth_of", &stereo::StereoCalib::depth_of, py::arg("d"),
           "Depth in metres of a disparity: B f / (d + doffs).")
      .def("__repr__", [](const stereo::StereoCalib& c) {
        return "StereoCalib(f=" + std::to_string(c.f) + ", cx0=" + std::to_string(c.cx0) +
               ", cy=" + std::to_string(c.cy) + ", doffs=" + std::to_string(c.doffs) +
               ", baseline_m=" + std::to_string(c.baseline_m) + ", ndisp=" + std::to_string(c.ndisp) + ")";
      });

  const std::string matcher_doc =
      std::string(
          "nav4d's semi-global matcher (census, Hamming cost, 8-path aggregation, coarse to fine). Settings as "
          "keywords: ") +
      kSgmKeys + ". Buffers are kept across pairs of one size.";
  py::class_<Matcher>(m, "Matcher", matcher_doc.c_str())
      .def(py::init([](py::kwargs kwargs) {
        py::dict k(kwargs);
        stereo::SgmSettings s = sgm_settings(k);
        reject_unknown(k, "Matcher()", kSgmKeys);
        return std::make_unique<Matcher>(s);
      }))
      .def("match", &Matcher::match, py::arg("left"), py::arg("right"),
           "Matches a rectified pair (uint8 (H, W) gray or (H, W, 3) BGR, same size; the arrays are read in place): "
           "the left view's disparity in pixels, float32 (H, W), inf where invalid.")
      .def_property_readonly("last", &Matcher::last, "Figures of the last match: valid_share and the stage times, ms.")
      .def_property_readonly("num_disparities", [](const Matcher& mm) { return mm.settings().num_disparities; })
      .def_static("uses_avx2", &stereo::SgmMatcher::uses_avx2, "Whether the AVX2 kernels run on this CPU.");

  m.def("read_middlebury_calib", &stereo::read_middlebury_calib, py::arg("file"), "Parses a MiddEval3 calib.txt.");
  m.def(
      "read_pair",
      [](const std::filesystem::path& left, const std::filesystem::path& right,
         const std::optional<std::filesystem::path>& calib) {
        stereo::StereoPair p = stereo::read_pair(left, right, calib);
        return py::make_tuple(to_array(p.left), to_array(p.right), p.calib ? py::cast(*p.calib) : py::none());
      },
      py::arg("left"), py::arg("right"), py::arg("calib") = py::none(),
      "Reads a pair of 8-bit images (and a calib.txt): (left, right, calib or None).");
  m.def(
      "depth_from_disparity",
      [](const py::handle& disparity, const stereo::StereoCalib& c) {
        return to_array(stereo::depth_from_disparity(float_view(disparity, "disparity"), c));
      },
      py::arg("disparity"), py::arg("calib"), "Depth in metres, float32, inf where the disparity is invalid.");
  m.def(
      "write_pfm",
      [](const std::filesystem::path& file, const py::handle& disparity) {
        stereo::write_pfm(file, float_view(disparity, "disparity"));
      },
      py::arg("file"), py::arg("disparity"), "PFM (Middlebury), inf = unknown, written atomically.");
  m.def(
      "read_pfm", [](const std::filesystem::path& file) { return to_array(stereo::read_pfm(file)); }, py::arg("file"),
      "Reads a single-channel PFM into float32 (H, W).");
  m.def(
      "write_depth_png",
      [](const std::filesystem::path& file, const py::handle& depth) {
        stereo::write_depth_png(file, float_view(depth, "depth_m"));
      },
      py::arg("file"), py::arg("depth_m"), "16-bit PNG depth in millimetres, 0 = invalid.");
  m.def(
      "write_ply",
      [](const std::filesystem::path& file, const py::handle& depth, const py::handle& color,
         const stereo::StereoCalib& c) {
        const cv::Mat d = float_view(depth, "depth_m");
        const cv::Mat col = image_view(color, "color");
        if (col.size() != d.size()) throw InvalidArgument("color: its size differs from depth_m's");
        return stereo::write_ply(file, d, col, c);
      },
      py::arg("file"), py::arg("depth_m"), py::arg("color"), py::arg("calib"),
      "Binary PLY (x y z, colour) of the valid pixels in the camera frame; returns the number of points.");
}

}  // namespace nav4d::python
