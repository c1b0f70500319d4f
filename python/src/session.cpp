// ffrig.Session: the in-process tuning session (the core's InProcessSession, which
// ffrig-session runs): task after task the controller and plant objects run the loop, the
// estimator computes theta^{j+1} and the update limits and stop rule decide. run() returns theta
// per task and every task's servo error as arrays; the same numbers as ffrig-session for the
// same config and seed. A multi-axis config ([[axes]], two axes or more) runs MimoSession
// (mimo_session.cpp); one axis of [[axes]] runs as the one-axis config it is.
#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/mimo_session.hpp"
#include "ffrig/session.hpp"

namespace ffrig::python {
namespace {

struct Session {
  RigConfig rig;
  std::unique_ptr<InProcessSession> engine;  // one axis
  std::unique_ptr<MimoSession> mimo;         // else
};

py::object wald_dict(const std::optional<WaldTest>& w) {
  if (!w) return py::none();
  return py::dict(py::arg("statistic") = w->statistic, py::arg("critical") = w->critical,
                  py::arg("p_value") = w->p_value, py::arg("significant") = w->significant);
}

// theta of every outcome as rows of an n x n_theta array.
py::array_t<double> theta_rows(const std::vector<TaskOutcome>& out, Eigen::VectorXd TaskOutcome::*f,
                               Eigen::Index n_theta) {
  py::array_t<double> a({static_cast<py::ssize_t>(out.size()), static_cast<py::ssize_t>(n_theta)});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t j = 0; j < out.size(); ++j)
    for (Eigen::Index i = 0; i < n_theta; ++i)
      w(static_cast<py::ssize_t>(j), i) = (out[j].*f).size() > i ? (out[j].*f)[i] : NAN;
  return a;
}

}  // namespace

void bind_session(py::module_& m) {
  py::class_<TaskOutcome>(m, "TaskOutcome", "What one task of a session did.")
      .def_readonly("task", &TaskOutcome::task)
      .def_property_readonly(
          "theta", [](const TaskOutcome& t) { return copy_array(t.theta); },
          "theta the task ran with")
      .def_property_readonly(
          "rms_e", [](const TaskOutcome& t) { return t.error.rms; }, "[m] RMS of e_m over the task")
      .def_property_readonly(
          "max_abs_e", [](const TaskOutcome& t) { return t.error.max_abs; }, "[m] largest |e_m|")
      .def_readonly("update_due", &TaskOutcome::update_due,
                    "an update was computed or attempted after this task (m2: every second)")
      .def_readonly("update", &TaskOutcome::update, "the Update, or None")
      .def_readonly("estimator_error", &TaskOutcome::estimator_error,
                    "why no update could be computed ('' if none)")
      .def_property_readonly(
          "accepted", [](const TaskOutcome& t) { return t.decision.accepted; },
          "the update limits applied update.theta_next")
      .def_property_readonly(
          "reason", [](const TaskOutcome& t) { return t.decision.reason; },
          "why it was not applied ('' if it was)")
      .def_property_readonly(
          "theta_after", [](const TaskOutcome& t) { return copy_array(t.theta_after); },
          "theta for the next task")
      .def_property_readonly(
          "wald", [](const TaskOutcome& t) { return wald_dict(t.wald); },
          "the stop rule's Wald test of the update (a dict), or None")
      .def_readonly("converged", &TaskOutcome::converged)
      .def_readonly("session_ends", &TaskOutcome::session_ends)
      .def_readonly("theta_kept", &TaskOutcome::theta_kept);

  py::class_<Session>(m, "Session",
                      "The in-process tuning session of a config (what ffrig-session runs).")
      .def(py::init([](const py::object& config, const py::object& method, const py::object& seed,
                       std::uint64_t realization) {
             Session s;
             s.rig = config_or_default(config)->rig;
             if (!method.is_none())
               s.rig.estimator.method = parse_method(method.cast<std::string>());
             if (!seed.is_none()) s.rig.seed = seed.cast<std::uint64_t>();
             if (s.rig.mimo && s.rig.mimo->size() == 1) s.rig = single_axis_config(s.rig);
             if (s.rig.mimo)
               s.mimo = std::make_unique<MimoSession>(s.rig, realization);
             else
               s.engine = std::make_unique<InProcessSession>(s.rig, realization);
             return s;
           }),
           py::arg("config") = py::none(), py::kw_only(), py::arg("method") = py::none(),
           py::arg("seed") = py::none(), py::arg("realization") = 0,
           "config: a Config, dict, path or None (paper.toml); method and seed override the "
           "config's, as ffrig-session --method and --seed do. A multi-axis config ([[axes]]) "
           "runs every axis at once: run_next_task gives a MimoTaskOutcome, run's arrays have "
           "an axis dimension.")
      .def(
          "run_next_task",
          [](Session& s) -> py::object {
            if (s.mimo) {
              MimoTaskOutcome t;
              {
                py::gil_scoped_release unlocked;
                t = s.mimo->run_next_task();
              }
              return py::cast(std::move(t));
            }
            TaskOutcome t;
            {
              py::gil_scoped_release unlocked;
              t = s.engine->run_next_task();
            }
            return py::cast(std::move(t));
          },
          "Runs the next task with the current theta, then the update if one is due.")
      .def(
          "run",
          [](Session& s, const py::object& tasks_arg) {
            const std::int64_t tasks =
                tasks_arg.is_none() ? s.rig.tasks : tasks_arg.cast<std::int64_t>();
            if (tasks < 0) throw ConfigError("tasks must be >= 0");
            if (s.mimo) return run_mimo(*s.mimo, tasks);
            const auto n_samples = static_cast<py::ssize_t>(s.rig.samples);
            // The servo error of each task is copied out of the session's reused buffer
            // straight into the result (one copy, unavoidable: the next task overwrites it).
            py::array_t<double> e({static_cast<py::ssize_t>(tasks), n_samples});
            double* e_out = e.mutable_data();
            std::vector<TaskOutcome> out;
            {
              py::gil_scoped_release unlocked;
              for (std::int64_t j = 0; j < tasks; ++j) {
                out.push_back(s.engine->run_next_task());
                const std::vector<double>& ej = s.engine->last_task().e;
                std::copy(ej.begin(), ej.end(), e_out + j * n_samples);
                if (out.back().session_ends) break;  // stop = "end", as ffrig-session ends
              }
            }
            const Eigen::Index n_theta = s.rig.theta_init.size();
            const auto n = static_cast<py::ssize_t>(out.size());
            py::array_t<std::int64_t> task(n);
            py::array_t<double> rms(n), max_abs(n);
            py::array_t<bool> accepted(n), due(n);
            for (py::ssize_t j = 0; j < n; ++j) {
              const TaskOutcome& t = out[static_cast<std::size_t>(j)];
              task.mutable_at(j) = t.task;
              rms.mutable_at(j) = t.error.rms;
              max_abs.mutable_at(j) = t.error.max_abs;
              accepted.mutable_at(j) = t.decision.accepted;
              due.mutable_at(j) = t.update_due;
            }
            py::dict r;
            r["task"] = task;
            r["theta"] = theta_rows(out, &TaskOutcome::theta, n_theta);
            r["theta_after"] = theta_rows(out, &TaskOutcome::theta_after, n_theta);
            r["rms_e"] = rms;
            r["max_abs_e"] = max_abs;
            r["e"] = py::object(e[py::slice(0, n, 1)]);
            r["update_due"] = due;
            r["accepted"] = accepted;
            r["final_theta"] = copy_array(s.engine->theta());
            r["converged_after"] = s.engine->converged_after();
            r["outcomes"] = py::cast(std::move(out));
            return r;
          },
          py::arg("tasks") = py::none(),
          R"(Runs `tasks` tasks (default: the config's [rig] tasks; fewer if the stop rule ends
the session) and returns a dict of arrays: task (n), theta (n x n_theta, the theta each
task ran with), theta_after, rms_e, max_abs_e (n), e (n x N, every task's servo error),
update_due, accepted (n, bool), final_theta, converged_after (-1: not converged) and
outcomes (the TaskOutcome of every task). A multi-axis config: rms_e and max_abs_e
(n x axes), e (n x axes x N), accepted (n x axes, each axis's guard), and axes, theta_names,
lambda (per axis) and theta0 besides.)")
      .def_property_readonly(
          "theta",
          [](const Session& s) { return copy_array(s.mimo ? s.mimo->theta() : s.engine->theta()); },
          "theta for the next task")
      .def_property_readonly(
          "next_task",
          [](const Session& s) { return s.mimo ? s.mimo->next_task() : s.engine->next_task(); })
      .def_property_readonly("converged_after",
                             [](const Session& s) {
                               return s.mimo ? s.mimo->converged_after()
                                             : s.engine->converged_after();
                             })
      .def_property_readonly(
          "finished",
          [](const Session& s) { return s.mimo ? s.mimo->finished() : s.engine->finished(); })
      .def_property_readonly(
          "axes",
          [](const Session& s) {
            return s.mimo ? s.mimo->model().axis_names : std::vector<std::string>{};
          },
          "the axes' names of a multi-axis config ([] for one axis)")
      .def_property_readonly(
          "theta_names",
          [](const Session& s) { return s.mimo ? s.mimo->names() : s.rig.basis.names(); },
          "every parameter's name, in theta's order (\"a[x,y]\": function a of the entry that "
          "feeds drive x from reference y)")
      .def_property_readonly(
          "last_task",
          [](const Session& s) -> py::object {
            if (!s.mimo) return py::cast(s.engine->last_task());
            const MimoTaskData& d = s.mimo->last_task();
            py::dict out;
            out["task"] = d.task;
            out["theta"] = copy_array(d.theta);
            for (const auto& [key, signal] :
                 {std::pair{"r", &d.r}, {"u", &d.u}, {"y", &d.y}, {"e", &d.e}}) {
              py::list rows;
              for (const std::vector<double>& x : *signal) rows.append(copy_array(x));
              out[key] = rows;
            }
            return out;
          },
          "a copy of the data of the task run last (the session reuses its buffer); a "
          "multi-axis config: a dict of task, theta and r, u, y, e (a list of arrays, one per "
          "axis)");
}

}  // namespace ffrig::python
