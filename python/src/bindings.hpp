/// @file
/// @brief The Python module's shared pieces: one bind function per nav4d module, the checks of
/// NumPy arguments (dtype, shape, memory order, named in the error) and views of C++ buffers.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <cstdint>
#include <exception>
#include <initializer_list>
#include <optional>
#include <string>
#include <type_traits>

#include "nav4d/core/enum_names.hpp"

#include "nav4d/core/error.hpp"
#include "nav4d/imu/pose4d.hpp"
#include "nav4d/imu/positioner4d.hpp"

namespace nav4d::python {

namespace py = pybind11;

/// "(N, 3)": a shape for messages.
std::string shape_text(std::initializer_list<py::ssize_t> shape);
/// "float32 array of shape (480, 640)", "list": what an argument is, for messages.
std::string describe(const py::handle& obj);

void bind_errors(py::module_& m);
void bind_spacetime(py::module_& m);
void bind_imu(py::module_& m);
void bind_io(py::module_& m);
void bind_sim(py::module_& m);
void bind_stereo(py::module_& m);
void bind_planning(py::module_& m);
void bind_run(py::module_& m);

/// A NumPy array argument of dtype T and the given shape (-1: any extent), C-contiguous. Throws
/// nav4d::InvalidArgument naming `name`, what it is and what was expected; no conversion, no copy.
template <class T>
py::array_t<T> require_array(const py::handle& obj, const std::string& name, std::initializer_list<py::ssize_t> shape);

/// `obj` as a NumPy array of dtype T (no conversion); the error names `name`, what it is and
/// `expected` (the whole expectation: dtype and shape).
template <class T>
py::array require_dtype(const py::handle& obj, const std::string& name, const std::string& expected) {
  if (!py::isinstance<py::array>(obj)) {
    throw InvalidArgument(name + ": is a " + describe(obj) + ": expected a NumPy " + expected);
  }
  auto a = py::reinterpret_borrow<py::array>(obj);
  if (!a.dtype().is(py::dtype::of<T>())) {
    throw InvalidArgument(name + ": is a " + describe(obj) + ": expected a " + expected + " (convert with .astype(np." +
                          std::string(py::str(py::dtype::of<T>())) + "))");
  }
  return a;
}

/// Rows of a NumPy array argument: dtype T, shape (n, columns) (n < 0: any), each row's values
/// contiguous, rows at any stride (a view into records, such as Recording.gyro_radps). Throws
/// InvalidArgument naming `name` otherwise (a transposed, Fortran-ordered or column-strided array).
template <class T>
struct Rows {
  const T* data = nullptr;
  py::ssize_t n = 0;
  py::ssize_t stride = 0;  ///< between rows, in elements
  [[nodiscard]] const T* row(py::ssize_t i) const { return data + i * stride; }
};
template <class T>
Rows<T> require_rows(const py::handle& obj, const std::string& name, py::ssize_t n, py::ssize_t columns) {
  const std::string expected = std::string(py::str(py::dtype::of<T>())) + " array of shape " +
                               (columns == 1 ? shape_text({n}) : shape_text({n, columns}));
  const py::array a = require_dtype<T>(obj, name, expected);
  const py::ssize_t want_ndim = columns == 1 ? 1 : 2;
  if (a.ndim() != want_ndim || (n >= 0 && a.shape(0) != n) || (want_ndim == 2 && a.shape(1) != columns)) {
    throw InvalidArgument(name + ": is a " + describe(obj) + ": expected a " + expected);
  }
  const auto item = static_cast<py::ssize_t>(sizeof(T));
  const bool empty = a.shape(0) == 0 || (want_ndim == 2 && columns == 0);  // NumPy gives them stride 0
  if (!empty &&
      ((want_ndim == 2 && a.strides(1) != item) || a.strides(0) % item != 0 || a.strides(0) < columns * item)) {
    throw InvalidArgument(name + ": its rows are not contiguous (a transposed or Fortran-ordered array): expected a " +
                          expected + " in C order (np.ascontiguousarray makes one)");
  }
  return {static_cast<const T*>(a.data()), a.shape(0), a.strides(0) / item};
}

/// A fixed-size vector from any sequence of N numbers (list, tuple, array of any real dtype).
template <int N>
Eigen::Matrix<double, N, 1> fixed_vector(const py::handle& obj, const std::string& name);

/// One output pose as a NumPy record (the dtype of `pose_dtype()`): flat fields, units in names
/// where they are not radians or metres.
struct PoseRecord {
  std::int64_t t_ns;
  double x, y, z, vx, vy, vz, qw, qx, qy, qz;
  double speed, gamma, tau, t_zeta, zeta, zeta_temporal;
  double psi, theta, phi, psi_p, theta_p, phi_p;
  std::uint32_t flags;
  double rest_statistic;
};

/// Sets the Python error of a nav4d exception (its class, message and attributes); false for an
/// exception that is not nav4d's (left to pybind11). For calls that bypass pybind11's dispatch.
bool set_python_error(std::exception_ptr p);

/// The structured array of a trajectory (one PoseRecord per pose).
py::array poses_to_array(const std::vector<imu::Pose4D>& poses);
/// Its inverse; throws InvalidArgument naming `name` unless `obj` has the pose dtype.
std::vector<imu::Pose4D> poses_from_array(const py::handle& obj, const std::string& name);

/// Positioner settings from keyword arguments (c_mps, mode, tau, superluminal, frame, preset,
/// align_s, use_mag, zupt, zupt_window_s, zupt_threshold, cov_block, zupt_force_s,
/// ins_gravity_after_unaided_s). Each key it uses is removed from `kwargs`.
imu::PositionerSettings positioner_settings(py::dict& kwargs);
/// The IMU noise model from a dict of its fields (None: nullopt), and back.
std::optional<imu::ImuNoise> noise_from(const py::object& obj);
py::object noise_dict(const std::optional<imu::ImuNoise>& n);
/// Throws InvalidArgument naming `function` and the first key left in `kwargs` (a misspelt or
/// unknown setting), with the keys it knows.
void reject_unknown(const py::dict& kwargs, const std::string& function, const std::string& known);
/// The positioner's setting names, for reject_unknown's messages.
extern const char* const kPositionerKeys;

template <class T>
py::array_t<T> require_array(const py::handle& obj, const std::string& name, std::initializer_list<py::ssize_t> shape) {
  const std::string expected = std::string(py::str(py::dtype::of<T>())) + " array of shape " + shape_text(shape);
  const py::array a = require_dtype<T>(obj, name, expected);
  bool shape_ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t i = 0; shape_ok && i < shape.size(); ++i) {
    const py::ssize_t want = shape.begin()[i];
    shape_ok = want < 0 || a.shape(static_cast<py::ssize_t>(i)) == want;
  }
  if (!shape_ok) throw InvalidArgument(name + ": is a " + describe(obj) + ": expected a " + expected);
  if ((a.flags() & py::array::c_style) == 0) {
    throw InvalidArgument(name + ": is not C-contiguous (a slice or a transpose): expected a C-contiguous " + expected +
                          " (np.ascontiguousarray makes one)");
  }
  return py::reinterpret_borrow<py::array_t<T>>(obj);
}

template <int N>
Eigen::Matrix<double, N, 1> fixed_vector(const py::handle& obj, const std::string& name) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a || a.ndim() != 1 || a.shape(0) != N) {
    throw InvalidArgument(name + ": is a " + describe(obj) + ": expected " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = a.at(i);
  return v;
}

/// Takes `key` out of kwargs as T, if given.
template <class T>
std::optional<T> take(py::dict& kwargs, const char* key) {
  if (!kwargs.contains(key)) return std::nullopt;
  const py::object v = kwargs[key];
  PyDict_DelItemString(kwargs.ptr(), key);
  try {
    return v.cast<T>();
  } catch (const py::cast_error&) {
    throw InvalidArgument(std::string(key) + ": is a " + describe(v) + ": expected a " +
                          (std::is_same_v<T, bool>          ? "bool"
                           : std::is_same_v<T, std::string> ? "str"
                           : std::is_integral_v<T>          ? "int"
                                                            : "float"));
  }
}

/// Takes an enum setting spelt as its table spells it.
template <class E, std::size_t N>
void take_enum(py::dict& kwargs, const char* key, const EnumNames<E, N>& names, E& out) {
  if (const auto s = take<std::string>(kwargs, key)) {
    const auto v = value_of(names, *s);
    if (!v) throw InvalidArgument(std::string(key) + ": is '" + *s + "': expected " + names_list(names));
    out = *v;
  }
}

}  // namespace nav4d::python
