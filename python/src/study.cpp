// ffrig.run_study: the paper's Monte Carlo study (the study library ffrig-study runs), with the
// theta iterates as one NumPy array and the summary as a dict of the same structure as
// ffrig-study's summary.json; with out=DIR it also writes ffrig-study's data files there.
#include <pybind11/stl.h>

#include <limits>

#include "bindings.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/study/mimo_study_config.hpp"
#include "ffrig/study/monte_carlo.hpp"
#include "ffrig/study/outputs.hpp"
#include "ffrig/study/statistics.hpp"
#include "study_results.hpp"

namespace ffrig::python {
namespace {

using namespace ffrig::study;

py::object vec(const Eigen::VectorXd& v) { return copy_array(v); }

double rms(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v * v;
  return x.empty() ? 0.0 : std::sqrt(s / static_cast<double>(x.size()));
}

py::dict summary_dict(const StudySummary& s, const StudySettings& st) {
  py::dict d;
  py::list methods;
  for (Method m : st.methods) methods.append(method_name(m));
  d["study"] =
      py::dict(py::arg("methods") = methods,
               py::arg("realizations") = py::dict(
                   py::arg("begin") = st.realization_begin, py::arg("end") = st.realization_end,
                   py::arg("count") = st.realization_end - st.realization_begin),
               py::arg("iterations") = st.iterations,
               py::arg("iteration_unit") = st.count_tasks ? "task" : "update",
               py::arg("loop") = st.loop == LoopSource::kSimulated ? "simulated" : "superposed",
               py::arg("samples") = s.samples, py::arg("Ts") = s.Ts, py::arg("lambda") = s.lambda);
  d["names"] = s.names;
  d["theta0"] = vec(s.theta0);
  d["theta_init"] = vec(s.theta_init);
  py::dict jm;
  for (const MethodStats& m : s.methods) {
    py::list its;
    for (const IterationStats& it : m.iterations) {
      py::dict i;
      i["iteration"] = it.iteration;
      i["updates"] = it.updates;
      i["tasks"] = it.tasks;
      i["realizations"] = it.realizations;
      i["mean"] = vec(it.mean);
      i["std"] = vec(it.std);
      i["theory_std"] = it.theory_std ? vec(*it.theory_std) : py::none();
      i["theory_note"] = it.theory_note;
      i["bias_z"] = vec(it.bias_z);
      i["coverage"] = vec(it.coverage);
      i["data_std_mean"] = vec(it.data_std_mean);
      i["failures"] = it.failures;
      its.append(i);
    }
    const StopStats& sp = m.stop;
    py::dict hist;
    for (const auto& [task, count] : sp.histogram) hist[py::int_(task)] = count;
    py::dict stop(py::arg("level") = sp.level, py::arg("stopped") = sp.stopped,
                  py::arg("never_stopped") = sp.never_stopped,
                  py::arg("stop_task_histogram") = hist,
                  py::arg("stop_task_mean") = sp.stop_task_mean,
                  py::arg("stop_task_median") = sp.stop_task_median,
                  py::arg("theta_at_stop_mean") = vec(sp.theta_mean),
                  py::arg("theta_at_stop_std") = vec(sp.theta_std));
    jm[method_name(m.method)] = py::dict(py::arg("tasks_per_update") = m.tasks_per_update,
                                         py::arg("iterations") = its, py::arg("stop") = stop);
  }
  d["methods"] = jm;
  py::dict jw;
  for (const WorstCase& w : s.worst_cases)
    jw[method_name(w.method)] =
        py::dict(py::arg("realization") = w.realization, py::arg("distance") = w.distance,
                 py::arg("iteration") = w.iteration, py::arg("task") = w.task,
                 py::arg("theta_wc") = vec(w.theta_wc), py::arg("theta_mean") = vec(w.theta_mean),
                 py::arg("rms_e_wc") = rms(w.e_wc), py::arg("rms_e_mean") = rms(w.e_mean),
                 py::arg("rms_e_wc_reference") = rms(w.e_wc_reference));
  d["worst_case"] = jw;
  return d;
}

}  // namespace

py::dict study_rows_dict(const std::vector<ThetaRow>& rows, const StudySettings& s,
                         const std::vector<std::string>& names_of_theta) {
  // Every row at [method, realization - begin, iteration].
  const auto n_m = static_cast<py::ssize_t>(s.methods.size());
  const auto n_r = static_cast<py::ssize_t>(s.realization_end - s.realization_begin);
  const auto n_i = static_cast<py::ssize_t>(s.iterations + 1);
  const auto n_t = static_cast<py::ssize_t>(names_of_theta.size());
  py::array_t<double> theta({n_m, n_r, n_i, n_t}), data_std({n_m, n_r, n_i, n_t});
  py::array_t<std::int64_t> tasks({n_m, n_r, n_i}), converged({n_m, n_r, n_i});
  py::array_t<std::int32_t> updates({n_m, n_r, n_i});
  py::array_t<bool> failed({n_m, n_r, n_i});
  std::fill_n(theta.mutable_data(), theta.size(), std::numeric_limits<double>::quiet_NaN());
  std::fill_n(data_std.mutable_data(), data_std.size(), std::numeric_limits<double>::quiet_NaN());
  auto th = theta.mutable_unchecked<4>();
  auto sd = data_std.mutable_unchecked<4>();
  auto ta = tasks.mutable_unchecked<3>();
  auto up = updates.mutable_unchecked<3>();
  auto fa = failed.mutable_unchecked<3>();
  auto co = converged.mutable_unchecked<3>();
  for (const ThetaRow& row : rows) {
    py::ssize_t mi = 0;
    while (mi < n_m && s.methods[static_cast<std::size_t>(mi)] != row.method) ++mi;
    const auto ri = static_cast<py::ssize_t>(row.realization - s.realization_begin);
    const auto ii = static_cast<py::ssize_t>(row.iteration);
    if (mi == n_m || ri < 0 || ri >= n_r || ii < 0 || ii >= n_i)
      throw Error("run_study: a row outside the study's methods, realizations or iterations");
    for (py::ssize_t k = 0; k < n_t && k < row.theta.size(); ++k) th(mi, ri, ii, k) = row.theta[k];
    for (py::ssize_t k = 0; k < n_t && k < row.data_std.size(); ++k)
      sd(mi, ri, ii, k) = row.data_std[k];
    ta(mi, ri, ii) = row.tasks;
    up(mi, ri, ii) = row.updates;
    fa(mi, ri, ii) = row.failed;
    co(mi, ri, ii) = row.converged_after;
  }
  py::list names;
  for (Method method : s.methods) names.append(method_name(method));
  py::dict r;
  r["methods"] = names;
  r["names"] = names_of_theta;
  r["realizations"] = py::make_tuple(s.realization_begin, s.realization_end);
  r["theta"] = theta;
  r["data_std"] = data_std;
  r["tasks"] = tasks;
  r["updates"] = updates;
  r["failed"] = failed;
  r["converged_after"] = converged;
  return r;
}

void bind_study(py::module_& m) {
  const StudySettings defaults;
  m.def(
      "run_study",
      [](const py::object& config, const py::object& methods, std::uint64_t realizations,
         int iterations, bool count_tasks, int threads, const std::string& loop, int lockstep,
         std::uint64_t realization_begin, const py::object& samples, const py::object& seed,
         const py::object& out) {
        const ConfigPtr c = config_or_default(config);
        StudyRecord record;
        record.config_text = c->study_text.empty() ? toml_text(c->table) : c->study_text;
        RigConfig rig = c->rig;
        if (!samples.is_none()) rig.samples = samples.cast<std::size_t>();
        if (!seed.is_none()) rig.seed = seed.cast<std::uint64_t>();
        record.samples = rig.samples;
        record.seed = rig.seed;
        StudySettings& s = record.settings;
        if (!methods.is_none()) {
          s.methods.clear();
          for (auto name : methods) s.methods.push_back(parse_method(name.cast<std::string>()));
        }
        s.realization_begin = realization_begin;
        s.realization_end = realization_begin + realizations;
        s.iterations = iterations;
        s.count_tasks = count_tasks;
        s.threads = threads;
        if (loop != "superposed" && loop != "simulated")
          throw ConfigError("loop must be 'superposed' or 'simulated', got '" + loop + "'");
        s.loop = loop == "simulated" ? LoopSource::kSimulated : LoopSource::kSuperposed;
        // As ffrig-study: superposition needs the loop affine in theta, which B/A is not in
        // theta_a (superposed_loop.hpp), so a rational basis simulates the tasks.
        if (rig.basis.rational()) s.loop = LoopSource::kSimulated;
        s.lockstep = lockstep;

        const std::string dir = out.is_none() ? "" : py::str(out).cast<std::string>();
        // A stage of several axes runs the multi-axis study (the one-axis path is untouched).
        if (is_multi_axis(rig)) return mimo_study_dict(rig, record, dir);
        std::vector<ThetaRow> rows;
        StudySummary summary;
        {
          py::gil_scoped_release unlocked;
          rows = run_study(rig, s);
          summary = dir.empty() ? summarize(rig, s, rows) : finish_study(dir, record, rows);
        }
        py::dict r = study_rows_dict(rows, s, rig.basis.names());
        r["summary"] = summary_dict(summary, s);
        return r;
      },
      py::arg("config") = py::none(), py::kw_only(), py::arg("methods") = py::none(),
      py::arg("realizations") = defaults.realization_end - defaults.realization_begin,
      py::arg("iterations") = defaults.iterations, py::arg("count_tasks") = defaults.count_tasks,
      py::arg("threads") = defaults.threads, py::arg("loop") = "superposed",
      py::arg("lockstep") = defaults.lockstep, py::arg("realization_begin") = 0,
      py::arg("samples") = py::none(), py::arg("seed") = py::none(), py::arg("out") = py::none(),
      R"(The Monte Carlo study (as ffrig-study runs it; the same options). Returns a dict:
theta (methods x realizations x (iterations + 1) x n_theta: every iterate, iteration 0 =
theta_init), data_std (the same shape: the data-based std of the update behind each iterate,
NaN where none), tasks, updates, failed, converged_after (methods x realizations x
(iterations + 1)), methods, names, realizations (begin, end) and summary (summary.json's
structure: per method and iteration mean, std, theory_std, bias_z, coverage, ...; the stop
rule; the worst case). methods: names (default: every instrument). out: also write
ffrig-study's data files (theta.csv, summary.json, report.md, ...) into that folder. A rational
basis (Cff = B/A) is not affine in theta: its tasks are simulated (loop 'simulated'), as
ffrig-study does.)");
}

}  // namespace ffrig::python
