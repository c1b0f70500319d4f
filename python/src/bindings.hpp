// The pieces of the Python module `ffrig`: one bind_* per file, and what they share (the
// config as Python sees it, array conversions). Only public headers of the libraries are used.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "ffrig/rig/settings.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig {
class MimoSession;
}  // namespace ffrig

namespace ffrig::python {

namespace py = pybind11;

/// A config as Python holds it: the TOML table it was read from (so it can be shown, changed
/// and written again), the rig's values and the process sections (bus bounds, key file), read by
/// the same readers the programs use.
struct Config {
  toml::table table;
  std::string source;  ///< file path, or "<dict>" / "<string>"
  RigConfig rig;
  rig::ProcessSettings process;
  /// The config's text as ffrig-study records it (config.toml), set by Config.load(path,
  /// overrides): the file's text, or with overrides the table written by the programs' own
  /// writer, so that a study run from Python equals `ffrig-study --set ...` byte for byte.
  /// Empty otherwise: run_study records the table's text.
  std::string study_text;
};
using ConfigPtr = std::shared_ptr<Config>;

/// From a file (the programs' loader), from TOML text, from a parsed table.
/// @throws ConfigError
ConfigPtr load_config_file(const std::string& path);
/// The file with `--set`-style overrides ("section.key=value") applied, as ffrig-study reads
/// it (study_text set). @throws ConfigError naming the override or the file.
ConfigPtr load_config_with_overrides(const std::string& path,
                                     const std::vector<std::string>& overrides);
ConfigPtr config_from_table(toml::table table, const std::string& source);
/// The table as TOML text (doubles in 17 digits: exact).
std::string toml_text(const toml::table& table);
/// `config` or, if None, the shipped default (share/ffrig/paper.toml next to the module).
ConfigPtr config_or_default(const py::object& config);

/// The data folder: $FFRIG_DATA_DIR, else share/ffrig relative to the module's own file (the
/// same relative path in the build tree and in an installed tree).
std::string module_data_dir();

// Arrays in: a 1-D float64 array (any array-like; int arrays are converted) copied into the
// std::vector the core's TaskData holds. `what` names the argument in errors.
std::vector<double> to_vector(const py::handle& x, const char* what);
Eigen::VectorXd to_eigen(const py::handle& x, const char* what);
/// A task from Python's arrays (u optional: None), as Task(...) and estimate_update take them.
TaskData task_from_arrays(std::int64_t task, const py::handle& theta, const py::handle& r,
                          const py::handle& y, const py::handle& e, const py::handle& u);
// Arrays out. A copy into a new NumPy array (for data the core does not keep).
py::array_t<double> copy_array(const std::vector<double>& v);
py::array_t<double> copy_array(const Eigen::VectorXd& v);
/// A read-only NumPy view of memory owned by `owner` (kept alive by the array): no copy.
py::array_t<double> view_array(const double* data, py::ssize_t n, py::handle owner);
py::array_t<double> view_array(const double* data, py::ssize_t rows, py::ssize_t cols,
                               bool column_major, py::handle owner);

void bind_errors(py::module_& m);
void bind_config(py::module_& m);
void bind_models(py::module_& m);
void bind_estimator(py::module_& m);
void bind_task_log(py::module_& m);
void bind_session(py::module_& m);
void bind_mimo_session(py::module_& m);
/// Session.run on a multi-axis config (mimo_session.cpp).
py::dict run_mimo(MimoSession& s, std::int64_t tasks);
void bind_study(py::module_& m);
void bind_sweep(py::module_& m);

}  // namespace ffrig::python
