// ffrig.Session on a multi-axis config ([[axes]], issue 26): the engine is MimoSession
// (engine/mimo_session.hpp), what ffrig-session runs on it. Its outcomes (MimoTaskOutcome) and
// run()'s arrays carry an axis dimension: rms_e (tasks x axes), e (tasks x axes x N), accepted
// (tasks x axes: each axis's guard).
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/mimo_session.hpp"

namespace ffrig::python {
namespace {

py::array_t<double> per_axis(const std::vector<MimoTaskOutcome>& out, std::size_t axes,
                             double ErrorStats::*f) {
  py::array_t<double> a({static_cast<py::ssize_t>(out.size()), static_cast<py::ssize_t>(axes)});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t j = 0; j < out.size(); ++j)
    for (std::size_t c = 0; c < axes; ++c)
      w(static_cast<py::ssize_t>(j), static_cast<py::ssize_t>(c)) = out[j].error[c].*f;
  return a;
}

py::array_t<double> theta_rows(const std::vector<MimoTaskOutcome>& out,
                               Eigen::VectorXd MimoTaskOutcome::*f, Eigen::Index n_theta) {
  py::array_t<double> a({static_cast<py::ssize_t>(out.size()), static_cast<py::ssize_t>(n_theta)});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t j = 0; j < out.size(); ++j)
    for (Eigen::Index i = 0; i < n_theta; ++i) w(static_cast<py::ssize_t>(j), i) = (out[j].*f)[i];
  return a;
}

// One statistic of the task's error, per axis.
py::array_t<double> axis_stat(const MimoTaskOutcome& t, double ErrorStats::*f) {
  std::vector<double> v;
  for (const ErrorStats& e : t.error) v.push_back(e.*f);
  return copy_array(v);
}

}  // namespace

py::dict run_mimo(MimoSession& s, std::int64_t tasks) {
  if (tasks < 0) throw ConfigError("tasks must be >= 0");
  const std::size_t axes = s.model().axes();
  const auto n_samples = static_cast<py::ssize_t>(s.config().samples);
  py::array_t<double> e(
      {static_cast<py::ssize_t>(tasks), static_cast<py::ssize_t>(axes), n_samples});
  double* e_out = e.mutable_data();
  std::vector<MimoTaskOutcome> out;
  {
    py::gil_scoped_release unlocked;
    for (std::int64_t j = 0; j < tasks; ++j) {
      out.push_back(s.run_next_task());
      const MimoTaskData& d = s.last_task();
      for (std::size_t c = 0; c < axes; ++c)
        std::copy(
            d.e[c].begin(), d.e[c].end(),
            e_out + (j * static_cast<py::ssize_t>(axes) + static_cast<py::ssize_t>(c)) * n_samples);
      if (out.back().session_ends) break;
    }
  }
  const auto n = static_cast<py::ssize_t>(out.size());
  py::array_t<std::int64_t> task(n);
  py::array_t<bool> due(n);
  py::array_t<bool> accepted({n, static_cast<py::ssize_t>(axes)});
  auto acc = accepted.mutable_unchecked<2>();
  for (py::ssize_t j = 0; j < n; ++j) {
    const MimoTaskOutcome& t = out[static_cast<std::size_t>(j)];
    task.mutable_at(j) = t.task;
    due.mutable_at(j) = t.update_due;
    for (std::size_t c = 0; c < axes; ++c)
      acc(j, static_cast<py::ssize_t>(c)) = c < t.decisions.size() && t.decisions[c].accepted;
  }
  const Eigen::Index n_theta = s.theta().size();
  py::dict r;
  r["axes"] = s.model().axis_names;
  r["theta_names"] = s.names();
  r["task"] = task;
  r["theta"] = theta_rows(out, &MimoTaskOutcome::theta, n_theta);
  r["theta_after"] = theta_rows(out, &MimoTaskOutcome::theta_after, n_theta);
  r["rms_e"] = per_axis(out, axes, &ErrorStats::rms);
  r["max_abs_e"] = per_axis(out, axes, &ErrorStats::max_abs);
  r["e"] = py::object(e[py::slice(0, n, 1)]);
  r["update_due"] = due;
  r["accepted"] = accepted;
  std::vector<double> lambda;
  for (const AxisConfig& a : s.config().mimo->axes) lambda.push_back(a.lambda);
  r["lambda"] = copy_array(lambda);
  r["final_theta"] = copy_array(s.theta());
  r["theta0"] = copy_array(s.theta0());
  r["converged_after"] = s.converged_after();
  r["outcomes"] = py::cast(std::move(out));
  return r;
}

void bind_mimo_session(py::module_& m) {
  py::class_<MimoTaskOutcome>(m, "MimoTaskOutcome",
                              "What one task of a multi-axis session did (every axis at once).")
      .def_readonly("task", &MimoTaskOutcome::task)
      .def_property_readonly(
          "theta", [](const MimoTaskOutcome& t) { return copy_array(t.theta); },
          "the stacked theta the task ran with (Session.theta_names)")
      .def_property_readonly(
          "rms_e", [](const MimoTaskOutcome& t) { return axis_stat(t, &ErrorStats::rms); },
          "[m] RMS of e over the task, per axis")
      .def_property_readonly(
          "max_abs_e", [](const MimoTaskOutcome& t) { return axis_stat(t, &ErrorStats::max_abs); },
          "[m] largest |e|, per axis")
      .def_readonly("update_due", &MimoTaskOutcome::update_due)
      .def_property_readonly(
          "update",
          [](const MimoTaskOutcome& t) -> py::object {
            if (!t.update) return py::none();
            return py::cast(t.update->update);
          },
          "the Update of the stacked theta, or None")
      .def_property_readonly(
          "lambda_hat",
          [](const MimoTaskOutcome& t) -> py::object {
            if (!t.update) return py::none();
            return copy_array(t.update->lambda_hat);
          },
          "[m] the update's lambda per axis, or None")
      .def_readonly("estimator_error", &MimoTaskOutcome::estimator_error)
      .def_property_readonly(
          "accepted",
          [](const MimoTaskOutcome& t) {
            std::vector<bool> v;
            for (const UpdateDecision& d : t.decisions) v.push_back(d.accepted);
            return v;
          },
          "per axis: its guard applied the entries that feed its drive")
      .def_property_readonly(
          "reasons",
          [](const MimoTaskOutcome& t) {
            std::vector<std::string> v;
            for (const UpdateDecision& d : t.decisions) v.push_back(d.reason);
            return v;
          },
          "per axis: why it was not applied ('' if it was)")
      .def_property_readonly("theta_after",
                             [](const MimoTaskOutcome& t) { return copy_array(t.theta_after); })
      .def_readonly("converged", &MimoTaskOutcome::converged)
      .def_readonly("session_ends", &MimoTaskOutcome::session_ends)
      .def_readonly("theta_kept", &MimoTaskOutcome::theta_kept);
}

}  // namespace ffrig::python
