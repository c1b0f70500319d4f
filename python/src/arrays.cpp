// NumPy arrays in and out. In: the core's TaskData holds std::vector<double>, so task signals
// are copied once into it (unavoidable without changing the core); theta goes into an
// Eigen::VectorXd (a few numbers). Out: results the C++ object keeps (Update, Task) are
// read-only views of its memory, kept alive by the array's base; only assembled arrays
// (per-task tables, ci95) are new.
#include <string>

#include "bindings.hpp"
#include "ffrig/errors.hpp"

namespace ffrig::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Array as_1d(const py::handle& x, const char* what) {
  Array a = x.is_none() ? Array() : Array::ensure(x);
  if (x.is_none() || !a) {
    PyErr_Clear();
    throw py::type_error(std::string(what) + ": expected an array of numbers, got " +
                         std::string(py::str(py::type::handle_of(x).attr("__name__"))));
  }
  if (a.ndim() != 1)
    throw LengthMismatchError(std::string(what) + ": expected a 1-D array, got " +
                              std::to_string(a.ndim()) + " dimensions");
  return a;
}

}  // namespace

std::vector<double> to_vector(const py::handle& x, const char* what) {
  const Array a = as_1d(x, what);
  return std::vector<double>(a.data(), a.data() + a.size());
}

Eigen::VectorXd to_eigen(const py::handle& x, const char* what) {
  const Array a = as_1d(x, what);
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.size());
}

TaskData task_from_arrays(std::int64_t task, const py::handle& theta, const py::handle& r,
                          const py::handle& y, const py::handle& e, const py::handle& u) {
  TaskData t;
  t.task = task;
  t.theta = to_eigen(theta, "theta");
  t.r = to_vector(r, "r");
  t.y = to_vector(y, "y");
  t.e = to_vector(e, "e");
  if (!u.is_none()) t.u = to_vector(u, "u");
  return t;
}

py::array_t<double> copy_array(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array_t<double> copy_array(const Eigen::VectorXd& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

py::array_t<double> view_array(const double* data, py::ssize_t n, py::handle owner) {
  py::array_t<double> a({n}, {static_cast<py::ssize_t>(sizeof(double))}, data, owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

py::array_t<double> view_array(const double* data, py::ssize_t rows, py::ssize_t cols,
                               bool column_major, py::handle owner) {
  const auto d = static_cast<py::ssize_t>(sizeof(double));
  const std::vector<py::ssize_t> strides =
      column_major ? std::vector<py::ssize_t>{d, d * rows} : std::vector<py::ssize_t>{d * cols, d};
  py::array_t<double> a({rows, cols}, strides, data, owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

}  // namespace ffrig::python
