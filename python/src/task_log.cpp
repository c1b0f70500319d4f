// ffrig.Task (a task's data: what the estimators consume) and read_task_log, the rig's strict
// task-log reader (the one ffrig-tuner --log uses): a logged task as arrays, refused by name if
// it is incomplete, corrupt, not authentic or ran with another basis than the config's.
#include <pybind11/stl.h>

#include <lcm/lcm-cpp.hpp>
#include "bindings.hpp"

#include "ffrig/errors.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/numbered_log.hpp"
#include "ffrig/rig/task_log.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig::python {
namespace {

template <std::vector<double> TaskData::*member>
py::array_t<double> signal_view(py::object self) {
  const std::vector<double>& v = self.cast<const TaskData&>().*member;
  return view_array(v.data(), static_cast<py::ssize_t>(v.size()), self);
}

// A task as the logger records it: task start, N servo samples, task end (LCM log format, the
// rig's own message builders), each event sealed with the key if one is given.
void write_task_file(const std::string& path, const TaskData& t, const RigConfig& config,
                     const rig::AuthSettings& auth) {
  const std::size_t n = t.samples();
  if (t.y.size() != n || t.e.size() != n || (!t.u.empty() && t.u.size() != n))
    throw LengthMismatchError("write_task_log: signal lengths differ");
  rig::Signer signer(auth);
  rig::NumberedLog log(path, &signer);
  auto put = [&](const char* channel, const auto& msg) { log.put(channel, msg); };
  put(rig::channel::kTaskStart, rig::make_task_start(config, "lockstep", t.task, t.theta, t.r));
  for (std::size_t k = 0; k < n; ++k) {
    ffrig_lcm::servo_sample_t s{};
    s.task = t.task;
    s.k = static_cast<std::int64_t>(k);
    s.r = t.r[k];
    s.u = t.u.empty() ? 0.0 : t.u[k];
    s.y = t.y[k];
    s.e = t.e[k];
    put(rig::channel::kServo, s);
  }
  ffrig_lcm::task_end_t end{};
  end.task = t.task;
  end.n_theta = static_cast<std::int32_t>(t.theta.size());
  end.theta = rig::to_std(t.theta);
  end.samples = end.samples_sent = end.samples_closed = static_cast<std::int64_t>(n);
  end.usable = 1;
  put(rig::channel::kTaskEnd, end);
}

}  // namespace

void bind_task_log(py::module_& m) {
  py::class_<TaskData>(m, "Task",
                       "The measured data of one task. The signals are read-only views of the "
                       "task's own vectors (no copies).")
      .def(py::init([](const py::object& r, const py::object& y, const py::object& e,
                       const py::object& theta, const py::object& u,
                       std::int64_t task) { return task_from_arrays(task, theta, r, y, e, u); }),
           py::arg("r"), py::arg("y"), py::arg("e"), py::arg("theta"), py::kw_only(),
           py::arg("u") = py::none(), py::arg("task") = 0)
      .def_readonly("task", &TaskData::task, "task id")
      .def_property_readonly(
          "theta", [](const TaskData& t) { return copy_array(t.theta); },
          "theta^j Cff ran with during the task")
      .def_property_readonly("r", &signal_view<&TaskData::r>, "[m] reference r(k)")
      .def_property_readonly("u", &signal_view<&TaskData::u>, "[N] plant input u(k)")
      .def_property_readonly("y", &signal_view<&TaskData::y>, "[m] measured output y_m(k)")
      .def_property_readonly("e", &signal_view<&TaskData::e>, "[m] servo error e_m(k)")
      .def_property_readonly("samples", &TaskData::samples)
      .def("__repr__", [](const TaskData& t) {
        return "<ffrig.Task " + std::to_string(t.task) + ": " + std::to_string(t.samples()) +
               " samples>";
      });

  m.def(
      "read_task_log",
      [](const std::string& path, const py::object& config, const std::string& key_file,
         const std::string& session_id, bool insecure) {
        const ConfigPtr c = config_or_default(config);
        const rig::AuthSettings auth =
            rig::auth_settings(c->process.lcm, {key_file, session_id, insecure}, c->source, {path});
        py::gil_scoped_release unlocked;
        return rig::read_task_file(path, c->rig, c->process.lcm.bounds, &auth);
      },
      py::arg("path"), py::arg("config") = py::none(), py::kw_only(), py::arg("key_file") = "",
      py::arg("session_id") = "", py::arg("insecure") = false,
      R"(One task from its log file (task_NNNN.lcmlog, as ffrig-logger writes it), read as
ffrig-tuner --log reads it: with the bus key (key_file, else the config's [lcm] key_file, else
the rig.toml beside the file, $FFRIG_KEY_FILE, ~/.config/ffrig/bus.key) every
event must be authentic and of one session (session_id, else the config's, else any one);
insecure=True reads without checking. Raises LogFileError, TaskRefused, AuthError.)");

  m.def(
      "write_task_log",
      [](const std::string& path, const TaskData& task, const py::object& config,
         const std::string& key_file, const std::string& session_id) {
        const ConfigPtr c = config_or_default(config);
        rig::AuthSettings auth;
        if (!key_file.empty()) auth.key = rig::load_key_file(key_file);
        auth.session = rig::parse_session_id(session_id);
        py::gil_scoped_release unlocked;
        write_task_file(path, task, c->rig, auth);
      },
      py::arg("path"), py::arg("task"), py::arg("config") = py::none(), py::kw_only(),
      py::arg("key_file") = "", py::arg("session_id") = "",
      R"(Writes a Task as a task log the way ffrig-logger records one (task start with the
config's basis and reference fingerprint, the servo samples, the task end), so that
ffrig-tuner --log and scripts/rig tune read data from Python. Each event is sealed with the
bus key if key_file is given; without one the file is unsigned (read it with insecure=True,
ffrig-tuner --insecure).)");
}

}  // namespace ffrig::python
