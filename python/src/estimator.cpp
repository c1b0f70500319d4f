// estimate_update: one update theta^{j+1} from a task's arrays (eq. (4), any instrument), by the
// core's estimate_update with the loop model of the config, exactly as ffrig-tuner computes it
// from a logged task. The method list comes from the code (the study's default methods: every
// instrument, in the core's order).
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/study/monte_carlo.hpp"

namespace ffrig::python {
namespace {

// A read-only view of one of the Update's vectors; the array keeps the Update alive.
template <Eigen::VectorXd Update::*member>
py::array_t<double> vector_view(py::object self) {
  const Eigen::VectorXd& v = self.cast<const Update&>().*member;
  return view_array(v.data(), v.size(), self);
}

EstimatorConfig estimator_for(const Config& c, const py::object& method) {
  EstimatorConfig e = c.rig.estimator;
  if (!method.is_none()) e.method = parse_method(method.cast<std::string>());
  return e;
}

Update estimate(const Config& c, const EstimatorConfig& e, const TaskData& task,
                const TaskData* second) {
  const LoopModel model = loop_model(c.rig);
  py::gil_scoped_release unlocked;
  return estimate_update(model, e, task, second);
}

}  // namespace

void bind_estimator(py::module_& m) {
  m.def(
      "methods",
      [] {
        std::vector<std::string> names;
        for (Method method : all_methods()) names.push_back(method_name(method));
        return names;
      },
      "The instruments of the core's table, in table order: ['ls', 'm1', 'm2', 'prop', 'opt'].");
  m.def(
      "tasks_per_update",
      [](const std::string& method) { return tasks_per_update(parse_method(method)); },
      py::arg("method"), "Tasks of data one update consumes (2 for m2, else 1).");

  py::class_<Update>(m, "Update",
                     "One update: theta^{j+1} = theta^j + delta, its data-based covariance and "
                     "diagnostics. Arrays are read-only views of the update (no copies), except "
                     "ci95 (an n_theta x 2 array [low, high], assembled).")
      .def_property_readonly("method",
                             [](const Update& u) { return std::string(method_name(u.method)); })
      .def_readonly("task", &Update::task)
      .def_readonly("second_task", &Update::second_task, "m2: the task of the instrument; else -1")
      .def_property_readonly("theta_prev", &vector_view<&Update::theta_prev>, "theta^j")
      .def_property_readonly("theta_next", &vector_view<&Update::theta_next>, "theta^{j+1}")
      .def_property_readonly("delta", &vector_view<&Update::delta>, "theta^Delta")
      .def_property_readonly("std", &vector_view<&Update::std>, "sqrt(diag(covariance))")
      .def_property_readonly("ci95_low", &vector_view<&Update::ci95_low>)
      .def_property_readonly("ci95_high", &vector_view<&Update::ci95_high>)
      .def_property_readonly(
          "ci95",
          [](const Update& u) {
            const auto n = static_cast<py::ssize_t>(u.theta_next.size());
            py::array_t<double> a({n, py::ssize_t{2}});
            auto w = a.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < n; ++i) w(i, 0) = u.ci95_low[i], w(i, 1) = u.ci95_high[i];
            return a;
          },
          "95% intervals of theta^{j+1}: row i = [low, high]")
      .def_property_readonly(
          "covariance",
          [](py::object self) {
            const Eigen::MatrixXd& c = self.cast<const Update&>().covariance;
            return view_array(c.data(), c.rows(), c.cols(), true, self);
          },
          "data-based covariance of delta (and of theta_next)")
      .def_readonly("cond", &Update::condition_number, "condition number of the scaled R_N")
      .def_readonly("residual_rms", &Update::residual_rms, "[m] RMS of L e - L phi delta")
      .def_readonly("lambda_hat", &Update::lambda_hat, "[m] estimate of lambda_eps")
      .def_readonly("samples", &Update::samples, "N used")
      .def_readonly("steps", &Update::bootstrap_steps,
                    "prop: solves of (4) until it settled; else 1")
      .def_readonly("bootstrap_converged", &Update::bootstrap_converged)
      .def_readonly("warnings", &Update::warnings)
      .def("__repr__", [](const Update& u) {
        std::string s = "<ffrig.Update " + std::string(method_name(u.method)) + " task " +
                        std::to_string(u.task) + " theta_next [";
        for (Eigen::Index i = 0; i < u.theta_next.size(); ++i)
          s += (i ? ", " : "") + py::repr(py::float_(u.theta_next[i])).cast<std::string>();
        return s + "]>";
      });

  m.def(
      "estimate_update",
      [](const py::object& r, const py::object& y, const py::object& e, const py::object& theta,
         const py::object& method, const py::object& config, const py::object& u,
         const py::object& second_y, const py::object& second_e, std::int64_t task,
         std::int64_t second_task) {
        const ConfigPtr c = config_or_default(config);
        const EstimatorConfig est = estimator_for(*c, method);
        const TaskData t = task_from_arrays(task, theta, r, y, e, u);
        if (second_y.is_none() != second_e.is_none())
          throw ConfigError("m2: give both second_y and second_e (or neither)");
        if (second_y.is_none()) return estimate(*c, est, t, nullptr);
        TaskData t2;
        t2.task = second_task >= 0 ? second_task : task + 1;
        t2.theta = t.theta;
        t2.r = t.r;
        t2.y = to_vector(second_y, "second_y");
        t2.e = to_vector(second_e, "second_e");
        return estimate(*c, est, t, &t2);
      },
      py::arg("r"), py::arg("y"), py::arg("e"), py::arg("theta"), py::arg("method") = py::none(),
      py::arg("config") = py::none(), py::kw_only(), py::arg("u") = py::none(),
      py::arg("second_y") = py::none(), py::arg("second_e") = py::none(), py::arg("task") = 0,
      py::arg("second_task") = -1,
      R"(One update theta^{j+1} from the arrays of one task run with `theta`.

r, y, e: reference, measured output and servo error [m], 1-D, equal length (copied once into
the core's task data). method: 'ls', 'm1', 'm2', 'prop', 'opt' (default: the config's).
config: a Config, a dict (Config.from_dict), a path, or None (the shipped paper.toml); its
loop model (Cfb, basis, true plant for 'opt') and [tuning] settings are used. m2 takes the
second task run with the same theta as second_y, second_e.
Raises NonFiniteDataError, LengthMismatchError (lengths differ, theta's length is not the
basis's), ConfigError, IllConditionedError, UnstableFilterError.)");

  m.def(
      "estimate_task",
      [](const TaskData& task, const TaskData* second, const py::object& method,
         const py::object& config) {
        const ConfigPtr c = config_or_default(config);
        return estimate(*c, estimator_for(*c, method), task, second);
      },
      py::arg("task"), py::arg("second") = py::none(), py::arg("method") = py::none(),
      py::arg("config") = py::none(),
      "The update from a Task (read_task_log, Session.last_task); m2: the pair's second task.");
}

}  // namespace ffrig::python
