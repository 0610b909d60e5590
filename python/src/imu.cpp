/// @file
/// @brief nav4d.imu: the streaming 4D positioner (push samples one at a time or as arrays, read
/// the poses as a structured array) and the settings every positioning call takes as keywords.
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>

#include "bindings.hpp"
#include "nav4d/core/enum_names.hpp"
#include "nav4d/core/frames.hpp"
#include "nav4d/spacetime/translation4.hpp"

namespace nav4d::python {

const char* const kPositionerKeys =
    "c_mps, mode, tau, superluminal, frame, preset, align_s, use_mag, zupt, zupt_window_s, zupt_threshold, "
    "zupt_force_s, cov_block, ins_gravity_after_unaided_s";

namespace {

/// The streaming positioner with its output drained into Python.
class Positioner {
 public:
  Positioner(double rate_hz, const imu::PositionerSettings& s, std::optional<imu::ImuNoise> noise)
      : p_(s, rate_hz, noise) {}

  void push(std::int64_t t_ns, double gx, double gy, double gz, double ax, double ay, double az) {
    imu::ImuSample s;
    s.t_ns = t_ns;
    s.gyro_radps = {gx, gy, gz};
    s.accel_mps2 = {ax, ay, az};
    p_.push_imu(s);
  }

  void push_mag(std::int64_t t_ns, double mx, double my, double mz) {
    imu::MagSample s;
    s.t_ns = t_ns;
    s.field_ut = {mx, my, mz};
    p_.push_mag(s);
  }

  /// Arrays of samples (and of magnetometer samples, merged by time): checked whole first, so a
  /// bad row leaves the positioner as it was.
  void push_arrays(const py::handle& t_ns, const py::handle& gyro, const py::handle& accel, const py::handle& mag_t_ns,
                   const py::handle& mag_ut) {
    const auto t = require_rows<std::int64_t>(t_ns, "t_ns", -1, 1);
    const auto g = require_rows<double>(gyro, "gyro_radps", t.n, 3);
    const auto a = require_rows<double>(accel, "accel_mps2", t.n, 3);
    check_rows(t, g, "gyro_radps");
    check_rows(t, a, "accel_mps2");
    Rows<std::int64_t> mt;
    Rows<double> mf;
    if (!mag_t_ns.is_none() || !mag_ut.is_none()) {
      if (mag_t_ns.is_none() || mag_ut.is_none()) throw InvalidArgument("mag_t_ns and mag_ut: give both or neither");
      mt = require_rows<std::int64_t>(mag_t_ns, "mag_t_ns", -1, 1);
      mf = require_rows<double>(mag_ut, "mag_ut", mt.n, 3);
      check_rows(mt, mf, "mag_ut");
    }
    py::gil_scoped_release release;
    p_.reserve_output(static_cast<std::size_t>(t.n));  // as the batch run does: no regrowth of the output
    py::ssize_t j = 0;
    const auto mag = [&](py::ssize_t k) { push_mag(*mt.row(k), mf.row(k)[0], mf.row(k)[1], mf.row(k)[2]); };
    for (py::ssize_t i = 0; i < t.n; ++i) {
      const std::int64_t ti = *t.row(i);
      for (; j < mt.n && *mt.row(j) <= ti; ++j) mag(j);
      const double* gi = g.row(i);
      const double* ai = a.row(i);
      push(ti, gi[0], gi[1], gi[2], ai[0], ai[1], ai[2]);
    }
    for (; j < mt.n; ++j) mag(j);
  }

  py::array poses() {
    p_.drain(buf_);
    py::array a = poses_to_array(buf_);
    buf_.clear();
    return a;
  }

  imu::Positioner4D& get() { return p_; }

 private:
  static void check_rows(const Rows<std::int64_t>& t, const Rows<double>& v, const char* name) {
    for (py::ssize_t i = 0; i < t.n; ++i) {
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(v.row(i)[k])) {
          throw InvalidArgument(std::string(name) + "[" + std::to_string(i) + ", " + std::to_string(k) + "] is " +
                                std::to_string(v.row(i)[k]) + " (t_ns = " + std::to_string(*t.row(i)) +
                                "): expected a finite number");
        }
      }
      if (i > 0 && *t.row(i) <= *t.row(i - 1)) {
        throw InvalidArgument(std::string(name) + " row " + std::to_string(i) + ": t_ns " + std::to_string(*t.row(i)) +
                              " after " + std::to_string(*t.row(i - 1)) + ": stamps must increase strictly");
      }
    }
  }

  imu::Positioner4D p_;
  std::vector<imu::Pose4D> buf_;
};

py::dict stats_dict(const imu::PositionerStats& s) {
  py::dict d;
  d["imu_rate_hz"] = s.imu_rate_hz;
  d["imu_samples"] = s.imu_samples;
  d["mag_samples"] = s.mag_samples;
  d["rest_samples"] = s.rest_samples;
  d["zupt_updates"] = s.zupt_updates;
  d["zupt_rejected"] = s.zupt_rejected;
  d["gravity_updates"] = s.gravity_updates;
  d["mag_used"] = s.mag_used;
  d["mag_rejected"] = s.mag_rejected;
  d["superluminal_clamped"] = s.superluminal_clamped;
  d["align_stationary"] = s.align_stationary;
  d["noise_source"] = s.noise_source;
  return d;
}

/// Positioner.push without pybind11's dispatch (METH_FASTCALL: seven positional arguments read
/// straight from the argument vector): the one-sample-per-call path, where the dispatch would cost
/// more than the sample's processing (docs/benchmarks.md, "Python").
PyObject* push_fast(PyObject* self, PyObject* const* args, Py_ssize_t nargs) {
  static constexpr const char* kNames[] = {"t_ns", "gx", "gy", "gz", "ax", "ay", "az"};
  if (nargs != 7) {
    PyErr_Format(PyExc_TypeError, "push(t_ns, gx, gy, gz, ax, ay, az) takes 7 positional arguments (%zd given)", nargs);
    return nullptr;
  }
  const long long t = PyLong_AsLongLong(args[0]);
  if (t == -1 && PyErr_Occurred()) {
    PyErr_Format(PyExc_TypeError, "push(): t_ns must be an integer (nanoseconds), not %s", Py_TYPE(args[0])->tp_name);
    return nullptr;
  }
  double v[6];
  for (int i = 0; i < 6; ++i) {
    v[i] = PyFloat_AsDouble(args[i + 1]);
    if (v[i] == -1.0 && PyErr_Occurred()) {
      PyErr_Format(PyExc_TypeError, "push(): %s must be a real number, not %s", kNames[i + 1],
                   Py_TYPE(args[i + 1])->tp_name);
      return nullptr;
    }
  }
  try {
    Positioner& p = py::handle(self).cast<Positioner&>();
    p.push(t, v[0], v[1], v[2], v[3], v[4], v[5]);
  } catch (py::error_already_set& e) {
    e.restore();
    return nullptr;
  } catch (const py::cast_error& e) {
    PyErr_SetString(PyExc_TypeError, e.what());
    return nullptr;
  } catch (...) {
    if (!set_python_error(std::current_exception())) PyErr_SetString(PyExc_RuntimeError, "push(): internal error");
    return nullptr;
  }
  Py_RETURN_NONE;
}

}  // namespace

std::optional<imu::ImuNoise> noise_from(const py::object& obj) {
  if (obj.is_none()) return std::nullopt;
  if (!py::isinstance<py::dict>(obj))
    throw InvalidArgument("noise: is a " + describe(obj) + ": expected a dict or None");
  py::dict k = py::reinterpret_borrow<py::dict>(obj).attr("copy")();
  imu::ImuNoise n;
  if (const auto v = take<double>(k, "gyro_noise_density")) n.gyro_noise_density = *v;
  if (const auto v = take<double>(k, "gyro_random_walk")) n.gyro_random_walk = *v;
  if (const auto v = take<double>(k, "accel_noise_density")) n.accel_noise_density = *v;
  if (const auto v = take<double>(k, "accel_random_walk")) n.accel_random_walk = *v;
  if (const auto v = take<double>(k, "mag_noise_ut")) n.mag_noise_ut = *v;
  reject_unknown(k, "noise",
                 "gyro_noise_density, gyro_random_walk, accel_noise_density, accel_random_walk, mag_noise_ut");
  n.validate();
  return n;
}

py::object noise_dict(const std::optional<imu::ImuNoise>& n) {
  if (!n) return py::none();
  py::dict d;
  d["gyro_noise_density"] = n->gyro_noise_density;
  d["gyro_random_walk"] = n->gyro_random_walk;
  d["accel_noise_density"] = n->accel_noise_density;
  d["accel_random_walk"] = n->accel_random_walk;
  d["mag_noise_ut"] = n->mag_noise_ut;
  return d;
}

imu::PositionerSettings positioner_settings(py::dict& kwargs) {
  imu::PositionerSettings s;
  if (const auto preset = take<std::string>(kwargs, "preset")) {
    if (*preset == "foot") {
      s = imu::foot_mounted_settings(s);
    } else if (*preset != "default") {
      throw InvalidArgument("preset: is '" + *preset + "': expected default or foot");
    }
  }
  if (const auto v = take<double>(kwargs, "c_mps")) s.c = *v;
  take_enum(kwargs, "mode", imu::kEstimatorModeNames, s.mode);
  take_enum(kwargs, "tau", spacetime::kTauReadingNames, s.tau);
  take_enum(kwargs, "superluminal", imu::kSuperluminalPolicyNames, s.superluminal);
  take_enum(kwargs, "frame", kWorldFrameNames, s.frame);
  if (const auto v = take<double>(kwargs, "align_s")) s.align_s = *v;
  if (const auto v = take<bool>(kwargs, "use_mag")) s.use_mag = *v;
  if (const auto v = take<bool>(kwargs, "zupt")) s.zupt = *v;
  if (const auto v = take<double>(kwargs, "zupt_window_s")) s.stationary.window_s = *v;
  if (const auto v = take<double>(kwargs, "zupt_threshold")) s.stationary.threshold = *v;
  if (const auto v = take<double>(kwargs, "zupt_force_s")) s.zupt_force_s = *v;
  if (const auto v = take<int>(kwargs, "cov_block")) s.cov_block = *v;
  if (const auto v = take<double>(kwargs, "ins_gravity_after_unaided_s")) s.ins_gravity_after_unaided_s = *v;
  s.validate();
  return s;
}

void bind_imu(py::module_& m) {
  py::class_<Positioner> positioner(
      m, "Positioner",
      "The paper's sensor-based 4D positioning, streaming: push IMU (and magnetometer) samples in "
      "time order, read the 4D poses as they come (after the alignment window). Settings as "
      "keywords: c_mps (speed of light, m/s; default 1, the paper's unit reduction), mode ('ins' "
      "or 'ahrs'), tau ('gamma' or 'gamma-1'), superluminal ('error' or 'clamp'), frame ('enu', "
      "'ned', 'nwu'), preset ('default' or 'foot'), align_s, use_mag, zupt, zupt_window_s, "
      "zupt_threshold, zupt_force_s, cov_block, ins_gravity_after_unaided_s.");
  positioner
      .def(py::init([](double rate_hz, const py::object& noise, py::kwargs kwargs) {
             py::dict k(kwargs);
             const imu::PositionerSettings s = positioner_settings(k);
             reject_unknown(k, "Positioner()", kPositionerKeys);
             return std::make_unique<Positioner>(rate_hz, s, noise_from(noise));
           }),
           py::arg("rate_hz"), py::arg("noise") = py::none(),
           "rate_hz: the nominal IMU rate; noise: the sensor's noise model as a dict (gyro_noise_density, "
           "gyro_random_walk, accel_noise_density, accel_random_walk, mag_noise_ut; Recording.noise gives a "
           "recording's), None: estimated from the alignment window.")
      .def("push_mag", &Positioner::push_mag, py::arg("t_ns"), py::arg("mx"), py::arg("my"), py::arg("mz"),
           "One magnetometer sample in microtesla, in time order with the IMU samples.")
      .def("push_arrays", &Positioner::push_arrays, py::arg("t_ns"), py::arg("gyro_radps"), py::arg("accel_mps2"),
           py::arg("mag_t_ns") = py::none(), py::arg("mag_ut") = py::none(),
           "Arrays of samples: t_ns int64 (N,), gyro_radps and accel_mps2 float64 (N, 3) (rows contiguous, at any "
           "stride: a Recording's views are read in place); optionally "
           "magnetometer samples mag_t_ns (M,) and mag_ut (M, 3), merged by time. Checked whole before any is "
           "pushed.")
      .def(
          "finish", [](Positioner& p) { p.get().finish(); }, "Processes what is buffered (a short recording's end).")
      .def("poses", &Positioner::poses,
           "The poses produced since the last call, as a structured array of dtype POSE_DTYPE (t_ns; x, y, z; vx, vy, "
           "vz; qw, qx, qy, qz; speed, gamma, tau, t_zeta, zeta, zeta_temporal; psi, theta, phi, psi_p, theta_p, "
           "phi_p; flags, rest_statistic).")
      .def_property_readonly(
          "stats", [](Positioner& p) { return stats_dict(p.get().stats()); }, "Diagnostics of the run so far.")
      .def_property_readonly(
          "c_mps", [](Positioner& p) { return p.get().settings().c; }, "The speed of light in use, m/s.");
  static PyMethodDef push_def{"push", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&push_fast)),
                              METH_FASTCALL,
                              "push($self, t_ns, gx, gy, gz, ax, ay, az, /)\n--\n\nOne IMU sample: stamp in ns "
                              "(strictly increasing), angular rate in rad/s, "
                              "specific force in m/s^2 (positional arguments)."};
  positioner.attr("push") = py::reinterpret_steal<py::object>(
      PyDescr_NewMethod(reinterpret_cast<PyTypeObject*>(positioner.ptr()), &push_def));
  m.def(
      "run_positioning",
      [](const std::shared_ptr<imu::Recording>& rec, bool smooth, py::kwargs kwargs) {
        py::dict k(kwargs);
        const imu::PositionerSettings s = positioner_settings(k);
        reject_unknown(k, "run_positioning()", std::string(kPositionerKeys));
        imu::Trajectory4D t;
        {
          py::gil_scoped_release release;
          t = imu::run_positioning(*rec, s, smooth);
        }
        return py::make_tuple(poses_to_array(t.poses), stats_dict(t.stats));
      },
      py::arg("recording").none(false), py::kw_only(), py::arg("smooth") = false,
      "The positioner over a whole recording (IMU and magnetometer merged by time; smooth: an RTS pass after): "
      "(poses, stats). The same keywords as Positioner.");
  m.attr("FLAG_AT_REST") = static_cast<std::uint32_t>(imu::kFlagAtRest);
  m.attr("FLAG_ZUPT") = static_cast<std::uint32_t>(imu::kFlagZupt);
  m.attr("FLAG_SUPERLUMINAL") = static_cast<std::uint32_t>(imu::kFlagSuperluminal);
  m.attr("FLAG_VISION") = static_cast<std::uint32_t>(imu::kFlagVision);
  m.attr("FLAG_GNSS") = static_cast<std::uint32_t>(imu::kFlagGnss);
}

}  // namespace nav4d::python
