#include "ffrig/study/outputs.hpp"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ffrig/error_stats_fast.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/lab/feedback_report.hpp"
#include "ffrig/mimo_config.hpp"
#include "ffrig/regular_file.hpp"
#include "ffrig/session.hpp"

namespace ffrig::study {
namespace {

// statistics.cpp's relative_distance, in words.
std::string worst_case_definition(const Eigen::VectorXd& theta0) {
  std::string d = "max_i |theta_i - theta0_i| / |theta0_i|";
  if ((theta0.array() == 0.0).any())
    d += "; where theta0_i = 0: |theta_i| / (Monte Carlo std of theta_i)";
  return d;
}

using Json = nlohmann::ordered_json;

std::ofstream open_out(const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error("cannot write " + path);
  return f;
}

void close_out(std::ofstream& f, const std::string& path) {
  f.close();
  if (!f) throw Error("error writing " + path);
}

// A CSV file's text: each number formatted straight into a buffer (no std::string and no
// stream formatting per number: ~10^5 numbers a study) and written in pieces of 64 KiB, so the
// buffer stays the same few pages (a 2 MB text grown in memory paid for fresh pages). The bytes
// are those of fmt::format("{}") and of the stream's integers, which are the same.
class Text {
 public:
  explicit Text(const std::string& path) : path_(path), f_(open_out(path)) {
    b_.reserve(kPiece + 4096);
  }
  fmt::memory_buffer& buffer() { return b_; }
  // Ends a line, and writes the text so far once a piece is full.
  void end_line() {
    b_.push_back('\n');
    if (b_.size() >= kPiece) write();
  }
  void close() {
    write();
    close_out(f_, path_);
  }

 private:
  static constexpr std::size_t kPiece = 1 << 16;
  void write() {
    f_.write(b_.data(), static_cast<std::streamsize>(b_.size()));
    b_.clear();
  }
  std::string path_;
  std::ofstream f_;
  fmt::memory_buffer b_;
};

// "{}" compiled (fmt/compile.h): the same formatter without parsing the format each time.
template <typename T>
void put(Text& t, const T& v) {
  fmt::format_to(fmt::appender(t.buffer()), FMT_COMPILE("{}"), v);
}
void put(Text& t, char c) { t.buffer().push_back(c); }
void put(Text& t, std::string_view s) { t.buffer().append(s); }
void put(Text& t, const char* s) { put(t, std::string_view(s)); }
void put(Text& t, const std::string& s) { put(t, std::string_view(s)); }

std::string read_text(const std::string& path) {
  // regular_file.hpp: no FIFO, folder or device; a study's JSON of a few MB, bounded anyway.
  return read_regular_file(path, std::int64_t{1} << 30);
}

// Shortest round-trip form (fmt's "{}"); NaN as "nan" (CSV) or null (JSON).
void put_num(Text& t, double v) {
  if (std::isnan(v))
    put(t, "nan");
  else
    put(t, v);
}
// ",v_0,v_1,..." in put_num's form.
void put_nums(Text& t, const Eigen::VectorXd& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    put(t, ',');
    put_num(t, v[i]);
  }
}
// A row's "method,realization,iteration".
void put_row_key(Text& t, const ThetaRow& r) {
  put(t, method_name(r.method));
  put(t, ',');
  put(t, r.realization);
  put(t, ',');
  put(t, r.iteration);
}

Json vec_json(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i)
    a.push_back(std::isfinite(v[i]) ? Json(v[i]) : Json(nullptr));
  return a;
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream ss(line);
  while (std::getline(ss, cur, sep)) out.push_back(cur);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

double rms(const std::vector<double>& e) { return error_stats_fast(e).rms; }

std::string iteration_unit(const StudySettings& s) { return s.count_tasks ? "task" : "update"; }

const IterationStats& last(const MethodStats& m) { return m.iterations.back(); }

const MethodStats* find(const StudySummary& s, Method method) {
  for (const auto& m : s.methods)
    if (m.method == method) return &m;
  return nullptr;
}

std::string m2_note(const StudySettings& s) {
  return s.count_tasks
             ? "m2 spends two tasks per update; iterations count tasks, so m2 updates only at "
               "even iterations (its rows at odd iterations repeat the last update)"
             : "m2 spends two tasks per update; iterations count updates, so m2 has run twice "
               "as many tasks as the other methods at every iteration (--count-tasks compares "
               "at equal experimental cost)";
}

bool any_failures(const StudySummary& s) {
  for (const MethodStats& ms : s.methods)
    for (const IterationStats& it : ms.iterations)
      if (it.failures > 0) return true;
  return false;
}

// Written only where an update failed or was refused (a study without any keeps its bytes).
std::string applied_note() {
  return "mean, std, bias_z and coverage at an iteration run over the applied updates "
         "(\"applied\" of the m): an update that failed, or that the guard or [limits] refused, "
         "left theta at theta^j and is left out (\"failures\"; \"refused\" of them were computed, "
         "their theta^{j+1} and std in refused.csv); theta.csv keeps every session's theta";
}

// The updates computed and refused (ThetaRow::refused_theta), the rows of theta.csv's shape.
void write_refused_csv(const std::string& path, const std::vector<std::string>& names,
                       const std::vector<ThetaRow>& rows) {
  Text f(path);
  put(f, "method,realization,iteration");
  for (const auto& n : names) put(f, ",theta_" + n);
  for (const auto& n : names) put(f, ",data_std_" + n);
  f.end_line();
  for (const ThetaRow& r : rows) {
    if (r.refused_theta.size() == 0) continue;
    put_row_key(f, r);
    put_nums(f, r.refused_theta);
    put_nums(f, r.refused_std);
    f.end_line();
  }
  f.close();
}
}  // namespace

void write_theta_csv(const std::string& path, const std::vector<std::string>& names,
                     const std::vector<ThetaRow>& rows) {
  Text f(path);
  // A multi-axis name has a comma (a[x,y]): that column's name is quoted (RFC 4180).
  auto column = [](const std::string& n) {
    return n.find(',') == std::string::npos ? n : '"' + n + '"';
  };
  put(f, "method,realization,iteration");
  for (const auto& n : names) put(f, ',' + column("theta_" + n));
  put(f, ",tasks,updates");
  for (const auto& n : names) put(f, ',' + column("data_std_" + n));
  put(f, ",failed,converged_after\n");
  for (const ThetaRow& r : rows) {
    put_row_key(f, r);
    put_nums(f, r.theta);
    put(f, ',');
    put(f, r.tasks);
    put(f, ',');
    put(f, r.updates);
    put_nums(f, r.data_std);
    put(f, r.failed ? ",1," : ",0,");
    put(f, r.converged_after);
    f.end_line();
  }
  f.close();
}

namespace {

// {method: {"realizations", "updates", "updates_with_warnings", "warnings": [{"kind",
// "updates", "worst", ...}]}}: how many of the diagnosed updates raised each warning.
Json warnings_json(const std::vector<MethodWarnings>& warnings) {
  Json out = Json::object();
  for (const MethodWarnings& mw : warnings) {
    Json kinds = Json::array();
    for (const WarningKind& k : mw.kinds) {
      Json jk = {{"kind", k.kind},
                 {"updates", k.updates},
                 {"worst", k.worst},
                 {"worst_realization", k.worst_realization},
                 {"worst_task", k.worst_task}};
      if (std::isfinite(k.worst_value)) jk[k.worst_value_name] = k.worst_value;
      kinds.push_back(jk);
    }
    out[method_name(mw.method)] = {{"realizations", mw.realizations},
                                   {"updates", mw.updates},
                                   {"updates_with_warnings", mw.updates_with_warnings},
                                   {"warnings", kinds}};
  }
  return out;
}

// {name: {"title", "colour"}} of each method from the instrument table: what the Python figures
// draw them with (study_plots.py, flexibility_plots.py), so that they hard-code none.
Json instruments_json(const std::vector<Method>& methods) {
  Json j = Json::object();
  for (Method m : methods)
    j[method_name(m)] = {{"title", instrument_title(m)}, {"colour", instrument_colour(m)}};
  return j;
}

Json summary_json(const StudyRecord& rec, const StudySummary& s) {
  const StudySettings& st = rec.settings;
  Json j;
  Json study;
  Json methods = Json::array();
  for (Method m : st.methods) methods.push_back(method_name(m));
  study["methods"] = methods;
  study["realizations"] = {{"begin", st.realization_begin},
                           {"end", st.realization_end},
                           {"count", st.realization_end - st.realization_begin}};
  study["iterations"] = st.iterations;
  study["iteration_unit"] = iteration_unit(st);
  study["loop"] = st.loop == LoopSource::kSimulated ? "simulated" : "superposed";
  study["samples"] = rec.samples;
  study["seed"] = rec.seed;
  study["Ts"] = s.Ts;
  study["lambda"] = s.lambda;
  study["config"] = "config.toml";
  j["study"] = study;
  j["names"] = s.names;
  j["theta0"] = vec_json(s.theta0);
  j["theta_init"] = vec_json(s.theta_init);
  j["notes"] = {
      m2_note(st),
      "std: sample std over realizations (m - 1); bias_z = (mean - theta0) / (std / sqrt(m)); "
      "relative sampling error of a std ~ 1/sqrt(2 (m - 1))",
      "theory_std = sqrt(diag(P_IV / N)), Table I generalised to every update (theory.hpp): "
      "the instrument at the iteration's mean iterate (prop's at it, m2's instrument noise at "
      "the mean theta its tasks ran with), the residual filter L (Cfb + Cff(theta_limit)) / "
      "(Cfb + Cff(theta^j)) of the update (theta_limit = theta0 for the exact plant, else the "
      "mean iterate) and the noise model's S H; none for ls, which Table I does not cover, and "
      "where theory_note says why",
      "coverage: fraction of realizations whose data-based 95% interval (theta -+ 1.96 std of "
      "the update) holds theta0",
      "worst_case: realization with the largest max_i |theta_i - theta0_i| / |theta0_i| after "
      "the first update; e of the next task with theta_wc and with the mean theta, both with "
      "that realization's noise"};
  if (any_failures(s)) j["notes"].push_back(applied_note());
  Json jm;
  for (const MethodStats& m : s.methods) {
    Json its = Json::array();
    for (const IterationStats& it : m.iterations) {
      Json i;
      i["iteration"] = it.iteration;
      i["updates"] = it.updates;
      i["tasks"] = it.tasks;
      i["mean"] = vec_json(it.mean);
      i["std"] = vec_json(it.std);
      if (it.theory_std) i["theory_std"] = vec_json(*it.theory_std);
      if (!it.theory_note.empty()) i["theory_note"] = it.theory_note;
      i["bias_z"] = vec_json(it.bias_z);
      i["coverage"] = vec_json(it.coverage);
      i["data_std_mean"] = vec_json(it.data_std_mean);
      i["failures"] = it.failures;
      if (it.failures > 0) {  // what mean, std, bias_z and coverage ran over (applied_note)
        i["refused"] = it.refused;
        i["applied"] = it.applied;
      }
      its.push_back(i);
    }
    const StopStats& sp = m.stop;
    Json hist = Json::object();
    for (const auto& [task, count] : sp.histogram) hist[std::to_string(task)] = count;
    Json stop = {{"level", sp.level},
                 {"stopped", sp.stopped},
                 {"never_stopped", sp.never_stopped},
                 {"stop_task_histogram", hist},
                 {"stop_task_mean", sp.stop_task_mean},
                 {"stop_task_median", sp.stop_task_median},
                 {"theta_at_stop_mean", vec_json(sp.theta_mean)},
                 {"theta_at_stop_std", vec_json(sp.theta_std)}};
    jm[method_name(m.method)] = {
        {"tasks_per_update", m.tasks_per_update}, {"iterations", its}, {"stop", stop}};
  }
  j["methods"] = jm;
  if (!s.disagreements.empty()) j["disagreements"] = s.disagreements;  // only when there are
  Json jw;
  for (const WorstCase& w : s.worst_cases) {
    jw[method_name(w.method)] = {{"realization", w.realization},
                                 {"distance", w.distance},
                                 {"distance_definition", worst_case_definition(s.theta0)},
                                 {"iteration", w.iteration},
                                 {"task", w.task},
                                 {"theta_wc", vec_json(w.theta_wc)},
                                 {"theta_mean", vec_json(w.theta_mean)},
                                 {"rms_e_wc", rms(w.e_wc)},
                                 {"rms_e_mean", rms(w.e_mean)},
                                 {"rms_e_wc_reference", rms(w.e_wc_reference)}};
  }
  j["worst_case"] = jw;
  j["feedback"] = lab::feedback_checks_json(s.feedback);
  j["model_set_warnings"] = warnings_json(s.model_set);
  return j;
}

void write_worst_case_csv(const std::string& path, const StudySummary& s) {
  Text f(path);
  put(f, 't');
  for (const WorstCase& w : s.worst_cases) {
    const std::string m = method_name(w.method);
    put(f, ',' + m + "_wc," + m + "_mean," + m + "_wc_reference");
  }
  f.end_line();
  for (std::size_t k = 0; k < s.samples; ++k) {
    put_num(f, static_cast<double>(k) * s.Ts);
    for (const WorstCase& w : s.worst_cases)
      for (double v : {w.e_wc[k], w.e_mean[k], w.e_wc_reference[k]}) {
        put(f, ',');
        put_num(f, v);
      }
    f.end_line();
  }
  f.close();
}

void write_reference_csv(const std::string& path, const StudySummary& s) {
  Text f(path);
  put(f, "t,r\n");
  for (std::size_t k = 0; k < s.reference.size(); ++k) {
    put_num(f, static_cast<double>(k) * s.Ts);
    put(f, ',');
    put_num(f, s.reference[k]);
    f.end_line();
  }
  f.close();
}

std::string g3(double v) { return std::isfinite(v) ? fmt::format("{:.3g}", v) : "-"; }
std::string g4(double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : "-"; }

std::string report_md(const StudyRecord& rec, const StudySummary& s) {
  const StudySettings& st = rec.settings;
  const std::size_t m = st.realization_end - st.realization_begin;
  const double rel_se = m > 1 ? 1.0 / std::sqrt(2.0 * static_cast<double>(m - 1)) : NAN;
  const MethodStats* opt = find(s, Method::kOptimal);
  std::string o;
  o += "# ffrig study: the paper's simulation study (Sect. VI, Fig. 4-6, Table I)\n\n";
  o += fmt::format(
      "m = {} realizations ({}..{}), N = {} samples a task, {} iterations (one iteration = one "
      "{}), seed {}, lambda = {:g} m, theta0 = [{}], theta_init = [{}].\n\n",
      m, st.realization_begin, st.realization_end - 1, rec.samples, st.iterations,
      iteration_unit(st), rec.seed, s.lambda,
      fmt::join(std::vector<double>(s.theta0.data(), s.theta0.data() + s.theta0.size()), ", "),
      fmt::join(std::vector<double>(s.theta_init.data(), s.theta_init.data() + s.theta_init.size()),
                ", "));
  o += "Note: " + m2_note(st) + ".\n\n";
  o += "## Table I: theory vs Monte Carlo std\n\n";
  o += fmt::format(
      "theory = sqrt(diag(P_IV / N)) at the mean iterates, generalised to every update: the "
      "first update's coloured residual L (Cfb + Cff(theta0)) / (Cfb + Cff(theta^j)) eps and "
      "the noise model's S H are included (docs/mathematics.md). MC = sample std over the m "
      "realizations, whose relative sampling error is 1/sqrt(2(m-1)) = {:.3f}. \"converged\" = "
      "mean of MC/theory over iterations with >= 2 updates.\n\n",
      rel_se);
  if (any_failures(s)) {
    o += "Some updates failed or were refused: " + applied_note() +
         ". Per method, the updates "
         "refused / failed without an estimate, summed over the iterations:";
    for (const MethodStats& ms : s.methods) {
      std::size_t refused = 0, failed = 0;
      for (const auto& k : ms.iterations) {
        refused += k.refused;
        failed += k.failures - k.refused;
      }
      o += fmt::format(" {} {} / {};", method_name(ms.method), refused, failed);
    }
    o += "\n\n";
  }
  for (const MethodStats& ms : s.methods)
    for (const auto& k : ms.iterations)
      if (!k.theory_note.empty())
        o += fmt::format("- {} at iteration {}: theory {}\n", method_name(ms.method), k.iteration,
                         k.theory_note);
  o += "\n| method | parameter | mean | theory std at 1st | MC std at 1st | MC / theory at 1st | "
       "theory std | MC std | MC / theory | MC / theory (converged) | std / opt std |\n";
  o += "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const MethodStats& ms : s.methods) {
    const IterationStats& it = last(ms);
    for (std::size_t i = 0; i < s.names.size(); ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      const double th = it.theory_std ? (*it.theory_std)[ii] : NAN;
      double sum = 0.0;
      int n = 0;
      for (const auto& k : ms.iterations)
        if (k.updates >= 2 && k.theory_std) {
          sum += k.std[ii] / (*k.theory_std)[ii];
          ++n;
        }
      const double conv = n ? sum / n : NAN;
      const double ratio_opt = opt ? it.std[ii] / last(*opt).std[ii] : NAN;
      const IterationStats* first = nullptr;
      for (const auto& k : ms.iterations)
        if (k.updates == 1) {
          first = &k;
          break;
        }
      const double th1 = first && first->theory_std ? (*first->theory_std)[ii] : NAN;
      const double mc1 = first ? first->std[ii] : NAN;
      o += fmt::format("| {} | theta_{} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                       method_name(ms.method), s.names[i], g4(it.mean[ii]), g3(th1), g3(mc1),
                       g3(mc1 / th1), g3(th), g3(it.std[ii]), g3(it.std[ii] / th), g3(conv),
                       g3(ratio_opt));
    }
  }
  o += "\n## Bias and coverage\n\n";
  o += "bias_z = (mean - theta0) / (std / sqrt(m)) is ~ N(0, 1) for an unbiased method; coverage "
       "is the fraction of data-based 95% intervals that hold theta0 (ideal 0.95, sampling "
       "error ~ 0.22/sqrt(m)).\n\n";
  o += "| method | parameter | rel. bias (mean/theta0 - 1) at last | bias_z at 1st | bias_z at "
       "last | coverage at 1st | coverage at last |\n";
  o += "|---|---|---|---|---|---|---|\n";
  for (const MethodStats& ms : s.methods) {
    const IterationStats* first = nullptr;
    for (const auto& k : ms.iterations)
      if (k.updates == 1) {
        first = &k;
        break;
      }
    const IterationStats& it = last(ms);
    for (std::size_t i = 0; i < s.names.size(); ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      o += fmt::format("| {} | theta_{} | {} | {} | {} | {} | {} |\n", method_name(ms.method),
                       s.names[i], g3(it.mean[ii] / s.theta0[ii] - 1.0),
                       first ? g3(first->bias_z[ii]) : "-", g3(it.bias_z[ii]),
                       first ? g3(first->coverage[ii]) : "-", g3(it.coverage[ii]));
    }
  }
  if (!s.disagreements.empty()) {
    o += "\n## Instruments that disagree\n\n";
    for (const std::string& d : s.disagreements) o += "- warning: " + d + "\n";
  }
  o += "\n## When tuning is done (stop rule)\n\n";
  o += "A session's tuning has converged after task j when the update from task j is the "
       "first statistically insignificant one: its Wald statistic delta^T cov^-1 delta lies "
       "below the chi^2(n_theta) quantile at 1 - level ([tuning] stop_level). theta at stop is "
       "theta^j, the one the test could not tell from theta^{j+1} (what stop = \"keep\" keeps). "
       "Spread at stop: sample std over the realizations that stopped.\n\n";
  o += "| method | level | stopped | never | stop task: mean | median | histogram (task: count) | "
       "theta at stop: mean | std |\n";
  o += "|---|---|---|---|---|---|---|---|---|\n";
  for (const MethodStats& ms : s.methods) {
    const StopStats& sp = ms.stop;
    std::string hist;
    for (const auto& [task, count] : sp.histogram)
      hist += fmt::format("{}{}: {}", hist.empty() ? "" : ", ", task, count);
    std::vector<std::string> mean, sd;
    for (Eigen::Index i = 0; i < sp.theta_mean.size(); ++i) {
      mean.push_back(g4(sp.theta_mean[i]));
      sd.push_back(g3(sp.theta_std[i]));
    }
    o += fmt::format("| {} | {} | {} | {} | {} | {} | {} | [{}] | [{}] |\n", method_name(ms.method),
                     sp.level, sp.stopped, sp.never_stopped, g3(sp.stop_task_mean),
                     g3(sp.stop_task_median), hist, fmt::join(mean, ", "), fmt::join(sd, ", "));
  }
  o += "\n## Worst case after the first update (Fig. 5-6)\n\n";
  o += "| method | realization | max rel. deviation | rms e (worst case) | rms e (mean theta) | "
       "rms of its reference-induced part |\n";
  o += "|---|---|---|---|---|---|\n";
  for (const WorstCase& w : s.worst_cases)
    o +=
        fmt::format("| {} | {} | {} | {} m | {} m | {} m |\n", method_name(w.method), w.realization,
                    g3(w.distance), g3(rms(w.e_wc)), g3(rms(w.e_mean)), g3(rms(w.e_wc_reference)));
  o += "\n## Figures\n\n";
  o += "![Fig. 4: theta per iteration](fig4_theta.png)\n\n";
  o += "![Fig. 5: worst-case servo error after the first update](fig5_worst_case_error.png)\n\n";
  o += "![Fig. 6: cumulative power spectrum of e](fig6_cumulative_spectrum.png)\n";
  return o;
}

}  // namespace

void write_instruments_json(const std::string& path, const std::vector<Method>& methods) {
  auto f = open_out(path);
  f << instruments_json(methods).dump(2) << '\n';
  close_out(f, path);
}

void write_outputs(const std::string& dir, const StudyRecord& record, const RigConfig& rig,
                   const std::vector<ThetaRow>& rows, const StudySummary& summary) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create " + dir + ": " + ec.message());
  const std::string d = dir + "/";
  // Most of the numbers are in theta.csv and worst_case.csv (a few ms of formatting each): the
  // first on a second thread beside the others (files of their own, the same bytes).
  auto theta_csv = std::async(std::launch::async, [&] {
    write_theta_csv(d + "theta.csv", rig.basis.names(), rows);
    if (std::any_of(rows.begin(), rows.end(),
                    [](const ThetaRow& r) { return r.refused_theta.size() > 0; }))
      write_refused_csv(d + "refused.csv", rig.basis.names(), rows);
    write_reference_csv(d + "reference.csv", summary);
  });
  {
    auto f = open_out(d + "summary.json");
    Json j = summary_json(record, summary);
    j["units"] = rig.basis.units();  // theta's unit per name, for the figures (study_plots.py)
    j["instruments"] = instruments_json(record.settings.methods);  // for study_plots.py
    f << j.dump(2) << '\n';
    close_out(f, d + "summary.json");
  }
  write_worst_case_csv(d + "worst_case.csv", summary);
  {
    auto f = open_out(d + "report.md");
    f << report_md(record, summary);
    close_out(f, d + "report.md");
  }
  {
    auto f = open_out(d + "config.toml");
    f << record.config_text;
    close_out(f, d + "config.toml");
  }
  theta_csv.get();  // its error, if any
}

namespace {

// The text of a CSV file past its header line, which must be `expected`.
std::istringstream csv_body(const std::string& path, const std::string& expected) {
  std::istringstream f(read_text(path));
  std::string line;
  std::getline(f, line);
  if (line != expected)
    throw Error(fmt::format("{}:1: header '{}' is not the expected '{}'", path, line, expected));
  return f;
}

}  // namespace

std::vector<ThetaRow> read_theta_csv(const std::string& path,
                                     const std::vector<std::string>& names) {
  const std::size_t n = names.size();
  std::string expected = "method,realization,iteration";
  for (const auto& nm : names) expected += ",theta_" + nm;
  expected += ",tasks,updates";
  for (const auto& nm : names) expected += ",data_std_" + nm;
  expected += ",failed,converged_after";
  std::istringstream f = csv_body(path, expected);
  std::string line;
  std::vector<ThetaRow> rows;
  for (long ln = 2; std::getline(f, line); ++ln) {
    if (line.empty()) continue;
    const auto c = split(line, ',');
    if (c.size() != 7 + 2 * n)
      throw Error(fmt::format("{}:{}: {} fields, expected {}", path, ln, c.size(), 7 + 2 * n));
    try {
      ThetaRow r;
      r.method = parse_method(c[0]);
      r.realization = std::stoull(c[1]);
      r.iteration = std::stoi(c[2]);
      r.theta.resize(static_cast<Eigen::Index>(n));
      r.data_std.resize(static_cast<Eigen::Index>(n));
      for (std::size_t i = 0; i < n; ++i)
        r.theta[static_cast<Eigen::Index>(i)] = std::stod(c[3 + i]);
      r.tasks = std::stoll(c[3 + n]);
      r.updates = std::stoi(c[4 + n]);
      for (std::size_t i = 0; i < n; ++i)
        r.data_std[static_cast<Eigen::Index>(i)] = std::stod(c[5 + n + i]);
      r.failed = c[5 + 2 * n] == "1";
      r.converged_after = std::stoll(c[6 + 2 * n]);
      rows.push_back(std::move(r));
    } catch (const std::exception& e) {
      throw Error(fmt::format("{}:{}: {}", path, ln, e.what()));
    }
  }
  return rows;
}

namespace {

// Attaches refused.csv's estimates to the rows of theta.csv they belong to (merge_slices).
void read_refused_csv(const std::string& path, const std::vector<std::string>& names,
                      std::vector<ThetaRow>& rows) {
  const std::size_t n = names.size();
  std::string expected = "method,realization,iteration";
  for (const auto& nm : names) expected += ",theta_" + nm;
  for (const auto& nm : names) expected += ",data_std_" + nm;
  std::istringstream f = csv_body(path, expected);
  std::string line;
  for (long ln = 2; std::getline(f, line); ++ln) {
    if (line.empty()) continue;
    const auto c = split(line, ',');
    if (c.size() != 3 + 2 * n)
      throw Error(fmt::format("{}:{}: {} fields, expected {}", path, ln, c.size(), 3 + 2 * n));
    try {
      const Method method = parse_method(c[0]);
      const std::uint64_t realization = std::stoull(c[1]);
      const int iteration = std::stoi(c[2]);
      auto row = std::find_if(rows.begin(), rows.end(), [&](const ThetaRow& r) {
        return r.method == method && r.realization == realization && r.iteration == iteration;
      });
      if (row == rows.end() || !row->failed)
        throw Error("no refused update of this method, realization and iteration in theta.csv");
      row->refused_theta.resize(static_cast<Eigen::Index>(n));
      row->refused_std.resize(static_cast<Eigen::Index>(n));
      for (std::size_t i = 0; i < n; ++i) {
        row->refused_theta[static_cast<Eigen::Index>(i)] = std::stod(c[3 + i]);
        row->refused_std[static_cast<Eigen::Index>(i)] = std::stod(c[3 + n + i]);
      }
    } catch (const std::exception& e) {
      throw Error(fmt::format("{}:{}: {}", path, ln, e.what()));
    }
  }
}

}  // namespace

StudyRecord read_record(const std::string& dir) {
  const std::string path = dir + "/summary.json";
  Json j;
  try {
    j = Json::parse(read_text(path));
    StudyRecord r;
    const Json& s = j.at("study");
    r.settings.methods.clear();
    for (const auto& m : s.at("methods"))
      r.settings.methods.push_back(parse_method(m.get<std::string>()));
    r.settings.realization_begin = s.at("realizations").at("begin").get<std::uint64_t>();
    r.settings.realization_end = s.at("realizations").at("end").get<std::uint64_t>();
    r.settings.iterations = s.at("iterations").get<int>();
    r.settings.count_tasks = s.at("iteration_unit").get<std::string>() == "task";
    // Older outputs predate the superposed loop: their tasks were simulated.
    r.settings.loop = s.value("loop", std::string("simulated")) == "superposed"
                          ? LoopSource::kSuperposed
                          : LoopSource::kSimulated;
    r.samples = s.at("samples").get<std::size_t>();
    r.seed = s.at("seed").get<std::uint64_t>();
    r.config_text = read_text(dir + "/" + s.at("config").get<std::string>());
    return r;
  } catch (const Json::exception& e) {
    throw Error(path + ": " + e.what());
  }
}

std::string final_table(const StudySummary& s, const StudySettings& st) {
  const MethodStats* opt = find(s, Method::kOptimal);
  std::string o = fmt::format("theta at the last iteration ({} {}s), m = {}:\n", st.iterations,
                              iteration_unit(st), st.realization_end - st.realization_begin);
  o += fmt::format("{:<6}{:<10}{:>28}{:>12}{:>10}\n", "method", "param", "mean +- std",
                   "theory std", "std/opt");
  for (const MethodStats& ms : s.methods) {
    const IterationStats& it = last(ms);
    for (std::size_t i = 0; i < s.names.size(); ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      const double th = it.theory_std ? (*it.theory_std)[ii] : NAN;
      const double r = opt ? it.std[ii] / last(*opt).std[ii] : NAN;
      o += fmt::format("{:<6}{:<10}{:>28}{:>12}{:>10}\n", i == 0 ? method_name(ms.method) : "",
                       "theta_" + s.names[i],
                       fmt::format("{:.7g} +- {:.3g}", it.mean[ii], it.std[ii]), g3(th), g3(r));
    }
  }
  for (const MethodStats& ms : s.methods)
    if (ms.method == Method::kMethod2) o += "note: " + m2_note(st) + "\n";
  return o;
}

}  // namespace ffrig::study

#include "ffrig/config_file.hpp"

namespace ffrig::study {

RigConfig rig_from_record(const StudyRecord& record) {
  RigConfig rig = parse_rig_config(record.config_text, "config.toml");
  // A one-axis [[axes]] file is the one-axis config it stands for (mimo_config.hpp).
  if (rig.mimo) rig = single_axis_config(rig);
  rig.samples = record.samples;
  rig.seed = record.seed;
  validate(rig);
  return rig;
}

std::future<std::vector<UpdateWarnings>> start_diagnosis(const StudyRecord& record) {
  return std::async(std::launch::async, [record] {
    const StudySettings& st = record.settings;
    const std::size_t diagnosed =
        std::min<std::size_t>(static_cast<std::size_t>(std::max(st.diagnose, 0)),
                              st.realization_end - st.realization_begin);
    return diagnose_realizations(rig_from_record(record), st, st.realization_begin, diagnosed);
  });
}

StudySummary finish_study(const std::string& dir, const StudyRecord& record,
                          const std::vector<ThetaRow>& rows,
                          std::future<std::vector<UpdateWarnings>>* diagnosis,
                          const FeedbackChecks* feedback) {
  const RigConfig rig = rig_from_record(record);
  const StudySettings& st = record.settings;
  // The diagnosed realizations (~5% of the default study's CPU) on a second thread beside the
  // summary, which is single-threaded, if the caller has not started them already: on two
  // cores they add little to the wall time.
  std::future<std::vector<UpdateWarnings>> here;
  if (!diagnosis) {
    here = start_diagnosis(record);
    diagnosis = &here;
  }
  StudySummary summary = summarize(rig, st, rows);
  summary.feedback = feedback ? *feedback : lab::config_feedback_checks(rig);
  summary.model_set = count_warnings(diagnosis->get(), st.methods);
  write_outputs(dir, record, rig, rows, summary);
  // A rational basis: |Cff| at theta0 and at each method's mean last iterate against |P^-1|,
  // with the best polynomial beside it (cff_response.png, by scripts/cff_plots.py).
  if (rig.basis.rational()) {
    std::vector<NamedTheta> thetas = {{"theta0", rig.theta0}};
    for (const MethodStats& m : summary.methods)
      if (!m.iterations.empty() && m.iterations.back().updates > 0)
        thetas.emplace_back(method_name(m.method), m.iterations.back().mean);
    write_cff_response_csv(dir, cff_response(rig, thetas));
  }
  return summary;
}

MergedStudy merge_slices(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw Error("merge: no slices given");
  std::vector<StudyRecord> recs;
  for (const auto& d : dirs) recs.push_back(read_record(d));
  std::vector<std::size_t> order(dirs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return recs[a].settings.realization_begin < recs[b].settings.realization_begin;
  });
  MergedStudy out;
  out.record = recs[order.front()];
  const StudyRecord& ref = out.record;
  std::uint64_t end = ref.settings.realization_begin;
  for (std::size_t i : order) {
    const StudyRecord& r = recs[i];
    auto differs = [&](const char* what) {
      throw Error(
          fmt::format("merge: {} differs in {} from {}", dirs[i], what, dirs[order.front()]));
    };
    if (r.settings.methods != ref.settings.methods) differs("methods");
    if (r.settings.iterations != ref.settings.iterations) differs("iterations");
    if (r.settings.count_tasks != ref.settings.count_tasks) differs("iteration unit");
    if (r.settings.loop != ref.settings.loop) differs("loop (superposed or simulated)");
    if (r.samples != ref.samples) differs("samples");
    if (r.seed != ref.seed) differs("seed");
    if (r.config_text != ref.config_text) differs("config.toml");
    if (r.settings.realization_begin != end)
      throw Error(
          fmt::format("merge: {} starts at realization {}, expected {} (slices must "
                      "tile one range without gaps or overlaps)",
                      dirs[i], r.settings.realization_begin, end));
    end = r.settings.realization_end;
  }
  out.record.settings.realization_end = end;
  const RigConfig rig = rig_from_record(out.record);
  for (std::size_t i : order) {
    auto rows = read_theta_csv(dirs[i] + "/theta.csv", rig.basis.names());
    const std::string refused = dirs[i] + "/refused.csv";
    if (std::filesystem::exists(refused)) read_refused_csv(refused, rig.basis.names(), rows);
    for (auto& row : rows) out.rows.push_back(std::move(row));
  }
  sort_rows(out.rows, out.record.settings.methods);
  return out;
}

}  // namespace ffrig::study
