#include "ffrig/study/flexibility_outputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/study/outputs.hpp"

namespace ffrig::study {

namespace {

// Methods and references in the rows' order, and the row of (method, reference, tasks).
struct Index {
  explicit Index(const std::vector<FlexibilityRow>& rows) {
    for (const FlexibilityRow& r : rows) {
      if (methods.empty() || methods.back() != r.method) methods.push_back(r.method);
      if (std::find(references.begin(), references.end(), r.reference) == references.end())
        references.push_back(r.reference);
      at[{r.method, r.reference, r.tasks}] = &r;
    }
  }
  const FlexibilityRow* find(const std::string& m, const std::string& ref, int j) const {
    auto it = at.find({m, ref, j});
    return it == at.end() ? nullptr : it->second;
  }
  std::vector<std::string> methods, references;
  std::map<std::tuple<std::string, std::string, int>, const FlexibilityRow*> at;
};

std::string describe(const ReferenceConfig& r) {
  std::string moves;
  for (double d : r.moves) moves += fmt::format("{}{:g}", moves.empty() ? "" : ", ", d);
  return fmt::format(
      "moves [{}] m, v_max {:g} m/s, a_max {:g} m/s^2, j_max {:g} m/s^3, dwell {:g} s", moves,
      r.v_max, r.a_max, r.j_max, r.dwell);
}

std::string method_label(const std::string& m) {
  if (m.rfind("ilc_no", 0) == 0)
    return "norm-optimal ILC" +
           (m.size() > 6 ? ", model mass " + m.substr(8) + " %" : ", true model");
  if (m.rfind("ilc_bf", 0) == 0)
    return "basis-function ILC" +
           (m.size() > 6 ? ", model mass " + m.substr(8) + " %" : ", true model");
  return "IV " + m + " (no model)";
}

}  // namespace

void write_flexibility_csv(const std::string& out, const std::vector<FlexibilityRow>& rows) {
  const std::string path = out + "/flexibility.csv";
  std::ofstream f(path);
  if (!f) throw Error("cannot write " + path);
  f << "method,reference,tasks,rms_e,max_e,rms_e_ref,max_e_ref\n";
  for (const FlexibilityRow& r : rows)
    f << fmt::format("{},{},{},{:.9e},{:.9e},{:.9e},{:.9e}\n", r.method, r.reference, r.tasks,
                     r.rms, r.max_abs, r.rms_ref, r.max_abs_ref);
  if (!f) throw Error("cannot write " + path);
}

std::string flexibility_markdown(const std::vector<FlexibilityRow>& rows,
                                 const std::vector<ReferenceSource>& references,
                                 const FlexibilitySettings& settings, std::size_t samples,
                                 double lambda) {
  const Index idx(rows);
  const int last = settings.tasks;
  std::string s = "\n## Task flexibility, against ILC\n\n";
  s += fmt::format(
      "Each method learns on the training reference A for {} tasks; after j tasks what it has "
      "learned (theta^j, or ILC's signal f^j) runs frozen on A and on every other reference, on "
      "the same plant, Cfb, noise (lambda = {:g} m) and task length (N = {} samples). Numbers "
      "are means over {} noise realizations. e: the task's error with noise; e_r: its "
      "reference-induced part (the same task noise-free), what feedforward can remove. On A, "
      "\"after j tasks\" is training task j itself. ILC baselines: norm-optimal ILC in lifted "
      "form (a free signal f of N samples, wf = {:g}, wdf = {:g}, ilc.hpp) and ILC with the "
      "same basis functions (van de Wijdeven and Bosgra), each with the true model of S P and "
      "with models whose masses are {:g} % off (P / (1 +- {:g})); the IV methods use no model. "
      "Figure: flexibility.png; all rows: flexibility.csv.\n\n",
      last, lambda, samples, settings.realizations, settings.weights.wf, settings.weights.wdf,
      100.0 * settings.mass_error, settings.mass_error);
  s += "| reference | from | setpoint |\n|---|---|---|\n";
  for (const ReferenceSource& r : references)
    s += fmt::format("| {} | {} | {} |\n", r.reference.name,
                     r.file.empty() ? "the study's config" : r.file,
                     describe(r.reference.reference));
  for (const std::string& ref : idx.references) {
    s += fmt::format(
        "\n### On {}{}\n\n| method | rms e_r after 1 task | rms e_r after {} | max e_r after {} | "
        "rms e after {} | max e after {} |\n|---|---|---|---|---|---|\n",
        ref, ref == "A" ? " (training)" : " (learned on A)", last, last, last, last);
    for (const std::string& m : idx.methods) {
      const FlexibilityRow* one = idx.find(m, ref, 1);
      const FlexibilityRow* end = idx.find(m, ref, last);
      if (!one || !end) continue;
      s += fmt::format("| {} | {:.3g} | {:.3g} | {:.3g} | {:.3g} | {:.3g} |\n", method_label(m),
                       one->rms_ref, end->rms_ref, end->max_abs_ref, end->rms, end->max_abs);
    }
  }
  return s;
}

std::string run_flexibility_study(const RigConfig& rig, const std::vector<std::string>& files,
                                  const FlexibilitySettings& settings, const std::string& out) {
  std::vector<ReferenceSource> sources = {{{"A", rig.reference}, ""}};
  std::vector<NamedReference> others;
  for (const std::string& file : files) {
    std::string name = std::filesystem::path(file).stem().string();
    // Names are the table's column heads: unique, and never A (the training reference).
    std::string unique = name;
    for (int k = 2;
         std::any_of(sources.begin(), sources.end(),
                     [&](const ReferenceSource& r) { return r.reference.name == unique; });
         ++k)
      unique = fmt::format("{}_{}", name, k);
    const NamedReference r{unique, load_rig_config(file).reference};
    others.push_back(r);
    sources.push_back({r, file});
  }
  const std::vector<FlexibilityRow> rows = run_flexibility(rig, others, settings);
  write_flexibility_csv(out, rows);
  write_instruments_json(out + "/instruments.json", settings.methods);
  const std::string report = out + "/report.md";
  std::ofstream f(report, std::ios::app);
  f << flexibility_markdown(rows, sources, settings, rig.samples, rig.noise.lambda);
  if (!f) throw Error("cannot append to " + report);
  return flexibility_table(rows, settings);
}

std::string flexibility_table(const std::vector<FlexibilityRow>& rows,
                              const FlexibilitySettings& settings) {
  const Index idx(rows);
  std::string s = fmt::format("flexibility: rms e_r [m] after {} training tasks on A\n{:<14}",
                              settings.tasks, "method");
  for (const std::string& ref : idx.references) s += fmt::format(" {:>11}", ref);
  s += "\n";
  for (const std::string& m : idx.methods) {
    s += fmt::format("{:<14}", m);
    for (const std::string& ref : idx.references) {
      const FlexibilityRow* r = idx.find(m, ref, settings.tasks);
      s += r ? fmt::format(" {:>11.3e}", r->rms_ref) : fmt::format(" {:>11}", "-");
    }
    s += "\n";
  }
  return s;
}

}  // namespace ffrig::study
