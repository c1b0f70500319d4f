#include "ffrig/study/mimo_outputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ffrig/errors.hpp"

namespace ffrig::study {
namespace {

using Json = nlohmann::ordered_json;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error("cannot write " + path);
  f << text;
  f.close();
  if (!f) throw Error("error writing " + path);
}

Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

std::string g3(double v) { return std::isfinite(v) ? fmt::format("{:.3g}", v) : "-"; }

double rms(const std::vector<double>& e) {
  double s = 0.0;
  for (double x : e) s += x * x;
  return e.empty() ? 0.0 : std::sqrt(s / static_cast<double>(e.size()));
}

// The coverage range over the parameters of one update: (lowest, its index, highest, its index).
struct Range {
  double lo = NAN, hi = NAN;
  std::size_t at_lo = 0, at_hi = 0;
};
Range coverage_range(const IterationStats& it) {
  Range r;
  for (Eigen::Index i = 0; i < it.coverage.size(); ++i) {
    const double c = it.coverage[i];
    if (!std::isfinite(c)) continue;
    if (!(c >= r.lo)) r.lo = c, r.at_lo = static_cast<std::size_t>(i);
    if (!(c <= r.hi)) r.hi = c, r.at_hi = static_cast<std::size_t>(i);
  }
  return r;
}

// One iteration of one method: its counts and, per parameter by name, its statistics.
Json iteration_json(const IterationStats& it, const StudySummary& s) {
  Json entries;
  for (std::size_t p = 0; p < s.names.size(); ++p) {
    const auto q = static_cast<Eigen::Index>(p);
    Json e = {{"mean", number(it.mean[q])},
              {"std", number(it.std[q])},
              {"bias", number(it.updates > 0 ? it.mean[q] - s.theta0[q] : NAN)},
              {"bias_z", number(it.bias_z[q])},
              {"coverage", number(it.coverage[q])},
              {"data_std_mean", number(it.data_std_mean[q])}};
    if (it.theory_std)
      e["theory_std"] = number((*it.theory_std)[q]);
    else if (!it.theory_note.empty())
      e["theory_std"] = it.theory_note;
    entries[s.names[p]] = e;
  }
  return {{"iteration", it.iteration},
          {"updates", it.updates},
          {"tasks", it.tasks},
          {"failures", it.failures},
          {"entries", entries}};
}

Json summary_json(const StudyRecord& rec, const MimoStudySummary& ms) {
  const StudySummary& s = ms.summary;
  const StudySettings& st = rec.settings;
  std::vector<std::string> methods;
  for (Method m : st.methods) methods.emplace_back(method_name(m));
  Json study = {{"methods", methods},
                {"realizations",
                 {{"begin", st.realization_begin},
                  {"end", st.realization_end},
                  {"count", st.realization_end - st.realization_begin}}},
                {"iterations", st.iterations},
                {"iteration_unit", st.count_tasks ? "task" : "update"}};
  study["samples"] = rec.samples;
  study["seed"] = rec.seed;
  study["Ts"] = s.Ts;
  study["axes"] = ms.axis_names;
  study["lambda"] = ms.lambda;
  if (!rec.config_text.empty()) study["config"] = "config.toml";
  Json j;
  j["study"] = study;
  j["names"] = s.names;
  Json theta0 = Json::array(), init = Json::array();
  for (Eigen::Index i = 0; i < s.theta0.size(); ++i) {
    theta0.push_back(s.theta0[i]);
    init.push_back(s.theta_init[i]);
  }
  j["theta0"] = theta0;
  j["theta_init"] = init;
  j["notes"] = {
      "theta stacks the entries of Cff in the order they are listed; a[x,y] is the function a "
      "of the entry feeding drive x from reference y",
      "std: sample std over realizations (m - 1); bias = mean - theta0; bias_z = bias / (std / "
      "sqrt(m))",
      "coverage: fraction of realizations whose data-based 95% interval (theta -+ 1.96 std of "
      "the update) holds theta0",
      "theory_std: Table I's analogue (mimo_asymptotic_covariance), the std of theta-hat itself "
      "at the mean iterates (the update's task at the mean theta it started from, the "
      "instrument at the iteration's mean, the limit theta0); a string \"n/a: <reason>\" where "
      "it does not apply"};
  Json jm;
  for (const MethodStats& m : s.methods) {
    std::vector<Json> its;
    for (const IterationStats& it : m.iterations) its.push_back(iteration_json(it, s));
    jm[method_name(m.method)] = {{"tasks_per_update", m.tasks_per_update}, {"iterations", its}};
  }
  j["methods"] = jm;
  Json jw;
  for (const MimoWorstCase& w : ms.worst_cases) {
    const WorstCase& c = w.common;
    Json theta_wc = Json::array(), theta_mean = Json::array();
    for (Eigen::Index i = 0; i < c.theta_wc.size(); ++i) {
      theta_wc.push_back(number(c.theta_wc[i]));
      theta_mean.push_back(number(c.theta_mean[i]));
    }
    Json axes;
    for (std::size_t a = 0; a < ms.axis_names.size(); ++a)
      axes[ms.axis_names[a]] = {{"rms_e_wc", rms(w.e_wc[a])},
                                {"rms_e_mean", rms(w.e_mean[a])},
                                {"rms_e_wc_reference", rms(w.e_wc_reference[a])}};
    jw[method_name(c.method)] = {{"realization", c.realization},
                                 {"distance", c.distance},
                                 {"iteration", c.iteration},
                                 {"task", c.task},
                                 {"theta_wc", theta_wc},
                                 {"theta_mean", theta_mean},
                                 {"axes", axes}};
  }
  j["worst_case"] = jw;
  return j;
}

std::string report_md(const StudyRecord& rec, const MimoStudySummary& ms) {
  const StudySummary& s = ms.summary;
  const StudySettings& st = rec.settings;
  const std::size_t m = st.realization_end - st.realization_begin;
  std::vector<std::string> lambda;
  for (std::size_t a = 0; a < ms.lambda.size(); ++a)
    lambda.push_back(fmt::format("{} {:g} m", ms.axis_names[a], ms.lambda[a]));
  std::string o = "# ffrig study: a multi-axis stage\n\n";
  o += fmt::format(
      "{} axes ({}), m = {} realizations ({}..{}), N = {} samples a task, {} iterations (one "
      "iteration = one {}), seed {}, lambda: {}.\n\n",
      ms.axis_names.size(), fmt::join(ms.axis_names, ", "), m, st.realization_begin,
      st.realization_end - 1, rec.samples, st.iterations, st.count_tasks ? "task" : "update",
      rec.seed, fmt::join(lambda, ", "));
  o += "| parameter | theta0 | theta_init |\n|---|---|---|\n";
  for (std::size_t p = 0; p < s.names.size(); ++p)
    o += fmt::format("| {} | {:g} | {:g} |\n", s.names[p], s.theta0[static_cast<Eigen::Index>(p)],
                     s.theta_init[static_cast<Eigen::Index>(p)]);
  const double tol = 1.959963984540054 * std::sqrt(0.95 * 0.05 / static_cast<double>(m));
  o += fmt::format(
      "\n## Coverage of the 95 % intervals, every update\n\nThe range over the parameters of "
      "the fraction of realizations whose interval holds theta0 (one binomial standard error "
      "at 0.95: {:.4f}; a single coverage within 0.95 -+ {:.4f} at 95 %).\n\n",
      std::sqrt(0.95 * 0.05 / static_cast<double>(m)), tol);
  o += mimo_coverage_table(ms);
  o += "\n## Table I's analogue against the Monte Carlo, last update\n\n";
  for (const MethodStats& me : s.methods) {
    const IterationStats& it = me.iterations.back();
    if (!it.theory_note.empty())
      o += fmt::format("- {}: theory {}\n", method_name(me.method), it.theory_note);
  }
  o += "\n| method | parameter | mean | bias | bias_z | MC std | theory std | MC / theory | "
       "mean data std | coverage |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const MethodStats& me : s.methods) {
    const IterationStats& it = me.iterations.back();
    for (std::size_t p = 0; p < s.names.size(); ++p) {
      const auto q = static_cast<Eigen::Index>(p);
      const double th = it.theory_std ? (*it.theory_std)[q] : NAN;
      o += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                       method_name(me.method), s.names[p], g3(it.mean[q]),
                       g3(it.mean[q] - s.theta0[q]), g3(it.bias_z[q]), g3(it.std[q]), g3(th),
                       g3(it.std[q] / th), g3(it.data_std_mean[q]), g3(it.coverage[q]));
    }
  }
  o += "\n## Failed updates\n\n";
  bool any = false;
  for (const MethodStats& me : s.methods)
    for (const IterationStats& it : me.iterations)
      if (it.failures > 0) {
        any = true;
        o += fmt::format("- {} at iteration {}: {} of {}\n", method_name(me.method), it.iteration,
                         it.failures, it.realizations);
      }
  if (!any) o += "none\n";
  return o;
}

}  // namespace

std::string mimo_summary_json(const StudyRecord& record, const MimoStudySummary& summary) {
  return summary_json(record, summary).dump(2) + "\n";
}

std::string mimo_coverage_table(const MimoStudySummary& ms) {
  const StudySummary& s = ms.summary;
  std::string o =
      "| method | update | coverage (lowest, parameter) | coverage (highest, "
      "parameter) | failed |\n|---|---|---|---|---|\n";
  for (const MethodStats& me : s.methods)
    for (const IterationStats& it : me.iterations) {
      if (it.updates == 0) continue;
      const Range r = coverage_range(it);
      o += fmt::format("| {} | {} | {:.3f} ({}) | {:.3f} ({}) | {} |\n", method_name(me.method),
                       it.updates, r.lo, s.names[r.at_lo], r.hi, s.names[r.at_hi], it.failures);
    }
  return o;
}

std::string mimo_final_table(const MimoStudySummary& ms) {
  const StudySummary& s = ms.summary;
  std::string o = fmt::format("{:<6} {:<10} {:>12} {:>11} {:>11} {:>15}\n", "method", "parameter",
                              "mean", "std", "theory", "coverage range");
  for (const MethodStats& me : s.methods) {
    const IterationStats& it = me.iterations.back();
    for (std::size_t p = 0; p < s.names.size(); ++p) {
      const auto q = static_cast<Eigen::Index>(p);
      double lo = NAN, hi = NAN;
      for (const IterationStats& k : me.iterations) {
        const double c = k.coverage[q];
        if (!std::isfinite(c)) continue;
        if (!(c >= lo)) lo = c;
        if (!(c <= hi)) hi = c;
      }
      o += fmt::format("{:<6} {:<10} {:>12.6g} {:>11.3g} {:>11} {:>7.3f}-{:.3f}\n",
                       method_name(me.method), s.names[p], it.mean[q], it.std[q],
                       it.theory_std ? g3((*it.theory_std)[q]) : std::string("n/a"), lo, hi);
    }
  }
  return o;
}

void write_mimo_outputs(const std::string& dir, const StudyRecord& record,
                        const MimoStudySetup& setup, const std::vector<ThetaRow>& rows,
                        const MimoStudySummary& summary) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create " + dir + ": " + ec.message());
  const std::string d = dir + "/";
  write_theta_csv(d + "theta.csv", summary.summary.names, rows);
  write_text(d + "summary.json", mimo_summary_json(record, summary));
  std::string ref = "t";
  for (const std::string& a : summary.axis_names) ref += ",r_" + a;
  ref += "\n";
  for (std::size_t k = 0; k < setup.samples(); ++k) {
    ref += fmt::format("{}", static_cast<double>(k) * setup.Ts);
    for (const auto& r : setup.reference) ref += fmt::format(",{}", r[k]);
    ref += "\n";
  }
  write_text(d + "reference.csv", ref);
  write_text(d + "report.md", report_md(record, summary));
  if (!record.config_text.empty()) write_text(d + "config.toml", record.config_text);
}

}  // namespace ffrig::study
