// ffrig's C++ errors as Python exceptions: one class per error type (ffrig.ConfigError, ...),
// all under ffrig.Error (a RuntimeError); the data errors are ValueErrors too, so
// `except ValueError` catches bad input. Every raised exception carries the C++ message
// (str(e)), the C++ type (e.cpp_type, e.g. "ffrig::NonFiniteDataError") and the error's own
// fields (NonFiniteDataError: signal, sample; IllConditionedError: condition_number;
// UnstableFilterError: max_pole_magnitude; TaskRefused: task). A C++ error type without a
// class of its own here (one added later) is raised as the class of its nearest base.
#include <cxxabi.h>

#include <cstdlib>
#include <memory>
#include <typeinfo>

#include "bindings.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::python {
namespace {

// The classes live as long as the interpreter (module attributes hold them too).
PyObject* g_error = nullptr;
PyObject* g_config = nullptr;
PyObject* g_length = nullptr;
PyObject* g_non_finite = nullptr;
PyObject* g_ill_conditioned = nullptr;
PyObject* g_unstable = nullptr;
PyObject* g_log_file = nullptr;
PyObject* g_task_refused = nullptr;
PyObject* g_auth = nullptr;

PyObject* new_class(py::module_& m, const char* name, const char* doc, py::tuple bases) {
  const std::string qualified = std::string("ffrig.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (!cls) throw py::error_already_set();
  m.add_object(name, py::handle(cls));  // the module holds a reference; so does g_*
  return cls;
}

std::string demangled(const std::type_info& t) {
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> s(abi::__cxa_demangle(t.name(), nullptr, nullptr, &status),
                                           std::free);
  return status == 0 && s ? s.get() : t.name();
}

// Raises an instance of `cls` with the message, the C++ type and `fields`.
void raise(PyObject* cls, const std::exception& e, const py::dict& fields = {}) {
  py::object exc = py::reinterpret_borrow<py::object>(cls)(e.what());
  exc.attr("cpp_type") = demangled(typeid(e));
  for (auto item : fields) exc.attr(item.first) = item.second;
  PyErr_SetObject(cls, exc.ptr());
}

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const NonFiniteDataError& e) {
    raise(g_non_finite, e,
          py::dict(py::arg("signal") = e.signal(), py::arg("sample") = e.sample()));
  } catch (const LengthMismatchError& e) {
    raise(g_length, e);
  } catch (const ConfigError& e) {
    raise(g_config, e);
  } catch (const IllConditionedError& e) {
    raise(g_ill_conditioned, e, py::dict(py::arg("condition_number") = e.condition_number()));
  } catch (const UnstableFilterError& e) {
    raise(g_unstable, e, py::dict(py::arg("max_pole_magnitude") = e.max_pole_magnitude()));
  } catch (const rig::TaskRefused& e) {
    raise(g_task_refused, e, py::dict(py::arg("task") = e.task()));
  } catch (const rig::LogFileError& e) {
    raise(g_log_file, e);
  } catch (const rig::AuthError& e) {
    raise(g_auth, e);
  } catch (const Error& e) {
    raise(g_error, e);
  }
}

}  // namespace

void bind_errors(py::module_& m) {
  const py::handle runtime(PyExc_RuntimeError), value(PyExc_ValueError);
  g_error = new_class(m, "Error", "Base of every error of ffrig's C++ core and rig (ffrig::Error).",
                      py::make_tuple(runtime));
  const py::handle error(g_error);
  g_config = new_class(m, "ConfigError",
                       "A configuration value is out of range or inconsistent, or an argument "
                       "(method, theta's length) does not fit the config.",
                       py::make_tuple(error, value));
  g_length = new_class(m, "LengthMismatchError", "Signals that must have equal length do not.",
                       py::make_tuple(error, value));
  g_non_finite = new_class(m, "NonFiniteDataError",
                           "A signal holds NaN or Inf; .signal and .sample name the first one.",
                           py::make_tuple(error, value));
  g_ill_conditioned = new_class(m, "IllConditionedError",
                                "R_N is singular or too ill-conditioned (.condition_number).",
                                py::make_tuple(error));
  g_unstable = new_class(m, "UnstableFilterError",
                         "A filter that must be stable is not (.max_pole_magnitude).",
                         py::make_tuple(error));
  g_log_file = new_class(m, "LogFileError",
                         "A task log cannot be read (missing, not an LCM log, truncated).",
                         py::make_tuple(error));
  g_task_refused =
      new_class(m, "TaskRefused", "A logged task cannot be used for an update (.task names it).",
                py::make_tuple(error));
  g_auth = new_class(m, "AuthError",
                     "The bus key is missing, malformed or readable by others, or a logged event "
                     "is not authentic.",
                     py::make_tuple(error));
  py::register_exception_translator(&translate);
}

}  // namespace ffrig::python
