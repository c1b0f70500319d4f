// ffrig-study: the paper's simulation study (Sect. VI) in one command: Monte Carlo over the
// core's in-process session, outputs and figures in --out, a short table on stdout.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/wait.h>
#include <unistd.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <CLI/CLI.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/config_overrides.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/install_layout.hpp"
#include "ffrig/lab/feedback_report.hpp"
#include "ffrig/loop_analysis.hpp"
#include "ffrig/mimo_config.hpp"
#include "ffrig/regular_file.hpp"
#include "ffrig/study/figure_data.hpp"
#include "ffrig/study/figures.hpp"
#include "ffrig/study/flexibility_outputs.hpp"
#include "ffrig/study/mimo_figures.hpp"
#include "ffrig/study/mimo_outputs.hpp"
#include "ffrig/study/mimo_study_config.hpp"
#include "ffrig/study/monte_carlo.hpp"
#include "ffrig/study/outputs.hpp"
#include "ffrig/toml_section.hpp"

namespace {

using namespace ffrig;
using namespace ffrig::study;
using Clock = std::chrono::steady_clock;

// Realizations done, rate and ETA on one terminal line; silent when stderr is not a TTY.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled), start_(Clock::now()) {}
  void update(std::size_t done, std::size_t total) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = Clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double t = std::chrono::duration<double>(now - start_).count();
    const double rate = t > 0 ? static_cast<double>(done) / t : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * done / std::max<std::size_t>(total, 1));
    fmt::print(stderr, "\r[{}{}] {}/{} realizations  {:.1f}/s  ETA {:.1f} s ",
               std::string(static_cast<std::size_t>(filled), '#'),
               std::string(static_cast<std::size_t>(kWidth - filled), ' '), done, total, rate, eta);
    if (done == total) fmt::print(stderr, "\n");
  }

 private:
  bool enabled_;
  Clock::time_point start_, last_;
  std::mutex mutex_;
};

std::string read_file(const std::string& path) {
  return read_regular_file(path, kMaxConfigBytes);  // regular_file.hpp: no FIFO, folder, device
}

std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

// The figures of a data folder, by a script in the data dir (matplotlib): the flexibility
// figure. A failure is reported, not fatal: the data files are already written.
bool make_plots(const std::string& python, const std::string& out,
                const char* script_name = "study_plots.py") {
  std::string script;
  try {
    script = data_file(script_name);
  } catch (const ConfigError& e) {
    fmt::print(stderr, "ffrig-study: plotting failed: {}; data files are in {}\n", e.what(), out);
    return false;
  }
  const std::string cmd = shell_quote(python) + " " + shell_quote(script) + " " + shell_quote(out);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    fmt::print(stderr, "ffrig-study: plotting failed ({}); data files are in {}\n", cmd, out);
    return false;
  }
  return true;
}

// --plots python: Fig. 4-6 by scripts/study_plots.py --wait (the reference rendering), started
// before the Monte Carlo: Python and matplotlib take ~0.5 s of CPU to load, most of the figures'
// cost, and load while the study runs. draw() hands it the output folder once the data files are
// written and waits; if the study fails first, the destructor closes its input and it ends without
// drawing.
class FigureProcess {
 public:
  FigureProcess(const std::string& python, std::string out) : out_(std::move(out)) {
    try {
      cmd_ = shell_quote(python) + " " + shell_quote(data_file("study_plots.py")) + " --wait";
    } catch (const ConfigError& e) {
      error_ = e.what();
      return;
    }
    std::signal(SIGPIPE, SIG_IGN);  // a plotter that died must not take the study with it
    pipe_ = popen(cmd_.c_str(), "w");
    if (!pipe_) error_ = "cannot start " + cmd_;
  }
  FigureProcess(const FigureProcess&) = delete;
  FigureProcess& operator=(const FigureProcess&) = delete;
  ~FigureProcess() {
    if (pipe_) pclose(pipe_);
  }

  // True if fig4-6 were written; otherwise says why and which figures are missing.
  bool draw() {
    if (pipe_) {
      const bool sent = std::fputs((out_ + "\n").c_str(), pipe_) >= 0 && std::fflush(pipe_) == 0;
      const int status = pclose(pipe_);
      pipe_ = nullptr;
      if (!sent || status != 0)
        error_ = fmt::format("{} exited {} for {}", cmd_,
                             WIFEXITED(status) ? WEXITSTATUS(status) : status, out_);
    }
    std::vector<std::string> missing;
    for (const char* f : kFigureFiles)
      if (!std::filesystem::is_regular_file(out_ + "/" + f)) missing.push_back(f);
    if (error_.empty() && !missing.empty()) error_ = "the figures are not there";
    if (error_.empty()) return true;
    fmt::print(stderr, "ffrig-study: plotting failed ({}); not written: {}; data files are in {}\n",
               error_, fmt::join(missing, ", "), out_);
    return false;
  }

 private:
  std::string out_, cmd_, error_;
  FILE* pipe_ = nullptr;
};

// FFRIG_PLOT_TIMES=1: the wall seconds of each step of the figures on stderr (README, "The
// study's figures").
class StepTimes {
 public:
  StepTimes() : last_(Clock::now()) {
    const char* v = std::getenv("FFRIG_PLOT_TIMES");
    on_ = v != nullptr && std::string(v) == "1";
  }
  void say(const char* what) {
    const auto now = Clock::now();
    if (on_)
      fmt::print(stderr, "ffrig-study: figures: {}: {:.3f} s\n", what,
                 std::chrono::duration<double>(now - last_).count());
    last_ = now;
  }

 private:
  bool on_ = false;
  Clock::time_point last_;
};

// Fig. 4-6 drawn here (figures.hpp: PLplot), from the rows and summary the data files hold,
// after them: ~0.15 s of CPU in all. (Fig. 4 in a forked child beside Fig. 5 and 6 saved ~0.04 s
// of wall time on an idle machine, cost ~0.06 s more CPU and lost on a loaded one; the Monte
// Carlo before them keeps both cores busy.) True if all three were written; otherwise says
// which failed and why.
bool draw_figures(const std::string& out, const StudyRecord& record,
                  const std::vector<ThetaRow>& rows, const StudySummary& summary) {
  std::string paths[3];
  for (int i = 0; i < 3; ++i) {
    paths[i] = out + "/" + kFigureFiles[i];
    std::remove(paths[i].c_str());  // a failure leaves none behind to pass for this run's
  }
  std::string error;
  try {
    StepTimes times;
    const RigConfig rig = rig_from_record(record);
    const Fig4Data fig4 = fig4_data(summary, record.settings, rows, rig.basis.units());
    times.say("Fig. 4 data");
    draw_fig4(paths[0], fig4);
    times.say("Fig. 4 drawn and written");
    const ErrorFigureData fig5 = fig5_data(summary);
    times.say("Fig. 5 data");
    draw_error_figure(paths[1], fig5, false);
    times.say("Fig. 5 drawn and written");
    const ErrorFigureData fig6 = fig6_data(summary);
    times.say("Fig. 6 data");
    draw_error_figure(paths[2], fig6, true);
    times.say("Fig. 6 drawn and written");
  } catch (const std::exception& e) {
    error = e.what();
  }
  std::vector<std::string> missing;
  for (int i = 0; i < 3; ++i)
    if (!std::filesystem::is_regular_file(paths[i])) missing.push_back(kFigureFiles[i]);
  if (error.empty() && missing.empty()) return true;
  fmt::print(stderr, "ffrig-study: plotting failed ({}); not written: {}; data files are in {}\n",
             error.empty() ? "the figures are not there" : error, fmt::join(missing, ", "), out);
  return false;
}

std::vector<Method> parse_methods(const std::string& list) {
  std::vector<Method> out;
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(parse_method(item));
  return out;
}

// The study's last line and exit code (issue 17): a study in which updates failed says so, per
// method, and exits 4, so that "theta_init +- 0" with "failures" only in summary.json cannot
// pass for a result. A plotting failure (exit 3) is named above it by FigureProcess::draw.
constexpr int kExitUpdatesFailed = 4;

int say_outcome(const StudySummary& summary, int exit_code) {
  std::vector<std::string> failed;
  for (const MethodStats& ms : summary.methods) {
    std::size_t n = 0, every = 0, with_updates = 0;
    for (const IterationStats& it : ms.iterations) {
      if (it.iteration == 0) continue;
      n += it.failures;
      ++with_updates;
      if (it.failures == it.realizations) ++every;
    }
    if (n == 0) continue;
    failed.push_back(fmt::format("{} {} failed{}", method_name(ms.method), n,
                                 every == with_updates ? " (every one: nothing tuned)" : ""));
  }
  if (failed.empty()) {
    fmt::print("ffrig-study: complete: every update applied{}\n",
               exit_code == 0 ? "" : fmt::format(" (exit {}: see above)", exit_code));
    return exit_code;
  }
  fmt::print(
      "ffrig-study: updates failed: {} (per iteration in summary.json, \"failures\"); "
      "exit {}\n",
      fmt::join(failed, ", "), kExitUpdatesFailed);
  return kExitUpdatesFailed;
}

// What the multi-axis study takes from the command line besides its settings.
struct MimoOptions {
  std::string out, timings_path;
  bool no_plots = false;
};

// The study on a stage of several axes (mimo_study.hpp): its own files (mimo_outputs.hpp) and
// Fig. 4-6 per parameter and axis; the same exit codes as the one-axis study.
int run_multi_axis(const RigConfig& rig, const StudyRecord& record, const MimoOptions& o) {
  const StudySettings& s = record.settings;
  const MimoStudySetup setup = mimo_study_setup(rig);
  std::vector<std::string> methods;
  for (Method m : s.methods) methods.push_back(method_name(m));
  fmt::print(
      "ffrig-study: multi-axis stage, axes {}, theta [{}]; methods {}, realizations {}..{}, {} "
      "iterations ({}s), N = {}, seed {}\n",
      fmt::join(setup.model.axis_names, ", "), fmt::join(setup.names(), ", "),
      fmt::join(methods, ","), s.realization_begin, s.realization_end - 1, s.iterations,
      s.count_tasks ? "task" : "update", setup.samples(), setup.seed);
  const auto t0 = Clock::now();
  ProgressBar bar(isatty(STDERR_FILENO) != 0);
  const std::vector<ThetaRow> rows =
      run_mimo_study(setup, s, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
  const auto t1 = Clock::now();
  const MimoStudySummary summary = summarize_mimo(setup, s, rows);
  write_mimo_outputs(o.out, record, setup, rows, summary);
  const auto t2 = Clock::now();
  std::vector<std::string> failed;
  if (!o.no_plots) failed = draw_mimo_figures(o.out, setup, s, rows, summary);
  for (const std::string& f : failed) fmt::print(stderr, "ffrig-study: plotting failed: {}\n", f);
  const auto t3 = Clock::now();
  fmt::print("{}", mimo_final_table(summary));
  auto secs = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
  fmt::print(
      "outputs in {} (report.md{}); {:.2f} s Monte Carlo, {:.2f} s summary, {:.2f} s plots\n",
      o.out, o.no_plots || !failed.empty() ? "" : ", fig4-6 PNG per parameter and axis",
      secs(t1 - t0), secs(t2 - t1), secs(t3 - t2));
  if (!o.timings_path.empty()) {
    std::ofstream timings(o.timings_path);
    timings << fmt::format(
        "{{\"monte_carlo_s\": {:.6f}, \"summary_s\": {:.6f}, \"plots_s\": {:.6f}}}\n",
        secs(t1 - t0), secs(t2 - t1), secs(t3 - t2));
    if (!timings.flush()) throw ConfigError(o.timings_path + ": cannot write the timings");
  }
  return say_outcome(summary.summary, failed.empty() ? 0 : 3);
}

int run(int argc, char** argv) {
  CLI::App app{
      "The paper's simulation study (Boeren, Oomen, Steinbuch, ACC 2014, Sect. VI): Monte Carlo "
      "realizations of iterative feedforward tuning per instrument, with Fig. 4-6 and Table I "
      "(theory vs Monte Carlo std) written to --out. Exit 0; 2 bad input; 3 plotting failed; 4 "
      "updates failed (the last line says which method and how many)."};
  app.require_subcommand(0, 1);
  std::string methods = method_names(",");
  std::uint64_t realizations = 200;
  int iterations = 10;
  std::size_t samples = 0;
  std::uint64_t seed = 0;
  bool seed_given = false;
  int threads = 0;
  std::string config_path = default_config_path();
  std::string out = "study-out";
  bool count_tasks = false;
  std::string loop = "superposed";
  int lockstep = StudySettings{}.lockstep;
  int diagnose = StudySettings{}.diagnose;
  std::string range;
  bool no_plots = false;
  std::string plots = "cpp";
  std::string python = "/usr/bin/python3";

  auto add_output_options = [&](CLI::App* a) {
    a->add_option("--out", out, "output folder (created if missing)")->capture_default_str();
    a->add_flag("--no-plots", no_plots, "write the data files only, no PNG figures");
    a->add_option("--plots", plots,
                  "who draws Fig. 4-6: cpp (here, PLplot) or python (scripts/study_plots.py, "
                  "matplotlib: the reference rendering, ~1 s more)")
        ->check(CLI::IsMember({"cpp", "python"}))
        ->capture_default_str();
    a->add_option("--python", python,
                  "Python with matplotlib and numpy for --plots python and --evaluate-on's figure")
        ->capture_default_str();
  };
  app.add_option("--methods", methods, "comma-separated instruments: " + method_names())
      ->capture_default_str();
  app.add_option("--realizations", realizations, "Monte Carlo realizations m")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--tasks", iterations,
                 "iterations per realization (updates; tasks with --count-tasks)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--samples", samples, "samples N per task (default: from the config, 6000)")
      ->check(CLI::PositiveNumber);
  app.add_option_function<std::uint64_t>(
      "--seed", [&](std::uint64_t s) { seed = s, seed_given = true; },
      "noise seed (default: from the config)");
  std::string timings_path;
  app.add_option("--timings", timings_path,
                 "write the phases' wall times here as JSON ({\"monte_carlo_s\", \"summary_s\", "
                 "\"plots_s\"}; the benches read it)");
  app.add_option("--threads", threads,
                 "worker threads (default 0: all cores); results do not "
                 "depend on it")
      ->check(CLI::NonNegativeNumber);
  std::vector<std::string> config_overrides;
  add_override_option(app, config_overrides);
  app.add_option("--config", config_path,
                 "rig configuration (TOML): plant, Cfb, basis, "
                 "reference, noise, theta_init")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_flag("--count-tasks", count_tasks,
               "count iterations in tasks instead of updates (m2 spends two tasks per update), "
               "to compare methods at equal experimental cost");
  app.add_option("--loop", loop,
                 "where the task data come from: superposed (the loop objects run once "
                 "noise-free, then e = e_r(theta) + e_v per task; fast) or simulated (the "
                 "controller and plant objects sample by sample, as the rig runs them); the "
                 "same numbers up to rounding")
      ->check(CLI::IsMember({"superposed", "simulated"}))
      ->capture_default_str();
  app.add_option("--lockstep", lockstep,
                 "realizations a worker runs in lockstep, their updates batched into SIMD "
                 "lanes (0: automatic, 4 superposed, 1 simulated); results do not depend on it")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--diagnose", diagnose,
                 "realizations (the first of the range) run again with the per-update model-set "
                 "diagnostics on, for the warnings printed and in summary.json (each ~5% of "
                 "the default study's CPU, beside its summary); 0: none")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--realizations-range", range,
                 "run only realizations A..B-1 (A:B); realization l always gets the same noise, "
                 "so slices merge into the whole study");
  add_output_options(&app);
  std::vector<std::string> evaluate_on;
  std::string evaluate_methods = "prop";
  FlexibilitySettings flex;
  std::size_t evaluate_samples = 2000;
  app.add_option("--evaluate-on", evaluate_on,
                 "task flexibility, against ILC: comma-separated configs whose [reference] "
                 "each method's theta (or ILC's signal) learned on this config's reference runs "
                 "on, frozen; writes flexibility.csv, flexibility.png and a report section")
      ->delimiter(',')
      ->check(CLI::ExistingFile);
  app.add_option("--evaluate-methods", evaluate_methods,
                 "--evaluate-on: the IV methods beside the ILC baselines")
      ->capture_default_str();
  app.add_option("--evaluate-samples", evaluate_samples,
                 "--evaluate-on: samples N per task (norm-optimal ILC's matrices are N x N)")
      ->check(CLI::Range(std::size_t{1}, study::kMaxNormOptimalSamples))
      ->capture_default_str();
  app.add_option("--evaluate-realizations", flex.realizations,
                 "--evaluate-on: noise realizations averaged")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--mass-error", flex.mass_error,
                 "--evaluate-on: the ILC models' mass error (masses 1 +- this times the true)")
      ->check(CLI::Range(0.01, 0.9))
      ->capture_default_str();
  app.add_option("--ilc-wdf", flex.weights.wdf,
                 "--evaluate-on: norm-optimal ILC's weight on the change of f (relative)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();

  std::vector<std::string> merge_dirs;
  CLI::App* merge = app.add_subcommand(
      "merge",
      "combine the output folders of --realizations-range slices into the outputs of "
      "one run");
  merge->add_option("dirs", merge_dirs, "slice output folders")
      ->required()
      ->check(CLI::ExistingDirectory);
  add_output_options(merge);
  CLI11_PARSE(app, argc, argv);
  if (merge->parsed() && !evaluate_on.empty())
    throw ConfigError("--evaluate-on runs with a study, not with merge");

  StudyRecord record;
  std::vector<ThetaRow> rows;
  std::future<std::vector<UpdateWarnings>> diagnosis;  // started beside the Monte Carlo
  std::optional<FeedbackChecks> feedback;  // shown before the Monte Carlo, kept for the summary
  const auto t0 = Clock::now();
  std::unique_ptr<FigureProcess> figures;
  if (merge->parsed()) {
    if (!no_plots && plots == "python") figures = std::make_unique<FigureProcess>(python, out);
    MergedStudy m = merge_slices(merge_dirs);
    record = std::move(m.record);
    rows = std::move(m.rows);
    fmt::print("ffrig-study merge: {} slices, realizations {}..{}\n", merge_dirs.size(),
               record.settings.realization_begin, record.settings.realization_end - 1);
  } else {
    // The config as it ran: the summary (Table I's noise model, ...) is recomputed from this
    // text, so --set overrides must be in it (config.toml in --out says what ran, too).
    record.config_text =
        config_overrides.empty()
            ? read_file(config_path)
            : to_toml_text(load_toml_with_overrides(config_path, config_overrides));
    RigConfig rig = load_rig_config(config_path, config_overrides);
    // A one-axis [[axes]] file runs the one-axis study as the config it stands for.
    if (rig.mimo && rig.mimo->size() == 1) rig = single_axis_config(rig);
    if (samples > 0) rig.samples = samples;
    if (seed_given) rig.seed = seed;
    record.samples = rig.samples;
    record.seed = rig.seed;
    StudySettings& s = record.settings;
    s.methods = parse_methods(methods);
    s.iterations = iterations;
    s.count_tasks = count_tasks;
    s.threads = threads;
    s.loop = loop == "simulated" ? LoopSource::kSimulated : LoopSource::kSuperposed;
    // Superposition needs the loop affine in theta; B/A is not in theta_a (superposed_loop.hpp).
    if (rig.basis.rational() && s.loop == LoopSource::kSuperposed) {
      fmt::print(
          "ffrig-study: a rational basis (Cff = B/A) is not affine in theta: the tasks are "
          "simulated sample by sample (--loop simulated)\n");
      s.loop = LoopSource::kSimulated;
    }
    s.lockstep = lockstep;
    s.diagnose = diagnose;
    s.realization_begin = 0;
    s.realization_end = realizations;
    if (!range.empty()) {
      const auto colon = range.find(':');
      if (colon == std::string::npos)
        throw ConfigError("--realizations-range must be A:B, got '" + range + "'");
      s.realization_begin = std::stoull(range.substr(0, colon));
      s.realization_end = std::stoull(range.substr(colon + 1));
    }
    // A stage of several axes: the multi-axis study (the one-axis path below is untouched).
    if (is_multi_axis(rig)) {
      if (!evaluate_on.empty())
        throw ConfigError("--evaluate-on takes a one-axis config, not a multi-axis stage");
      if (!no_plots && plots == "python")
        fmt::print("ffrig-study: --plots python draws one axis: the figures are drawn here\n");
      return run_multi_axis(rig, record, {out, timings_path, no_plots});
    }
    fmt::print(
        "ffrig-study: methods {}, realizations {}..{}, {} iterations ({}s), N = {}, "
        "seed {}, config {}\n",
        methods, s.realization_begin, s.realization_end - 1, s.iterations,
        s.count_tasks ? "task" : "update", rig.samples, rig.seed, config_path);
    // The loop every realization runs: its margins, and a warning past the usual limits
    // (computed once: finish_study's summary takes them, about 5 ms of grid evaluations).
    feedback = lab::config_feedback_checks(rig);
    for (const std::string& line : describe(*feedback)) fmt::print("ffrig-study: {}\n", line);
    if (!no_plots && plots == "python") figures = std::make_unique<FigureProcess>(python, out);
    ProgressBar bar(isatty(STDERR_FILENO) != 0);
    // The diagnosed realizations need no row: on a thread of their own from now on, beside the
    // Monte Carlo, instead of after it (about 30 ms of CPU: the longest part of the summary).
    diagnosis = start_diagnosis(record);
    rows = run_study(rig, s, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
  }
  const auto t1 = Clock::now();
  const StudySummary summary = finish_study(
      out, record, rows, diagnosis.valid() ? &diagnosis : nullptr, feedback ? &*feedback : nullptr);
  const auto t2 = Clock::now();
  bool plotted = true;
  if (figures) plotted = figures->draw();
  if (!no_plots && plots == "cpp") plotted = draw_figures(out, record, rows, summary);
  // A rational basis: |Cff| against |P^-1| (finish_study wrote cff_response.csv).
  if (!no_plots && rig_from_record(record).basis.rational())
    plotted = make_plots(python, out, "cff_plots.py") && plotted;
  const bool figures_written = !no_plots && plotted;
  const auto t3 = Clock::now();
  fmt::print("{}", final_table(summary, record.settings));
  for (const std::string& d : summary.disagreements) fmt::print("warning: {}\n", d);
  fmt::print(
      "ffrig-study: per-update warnings (model-set diagnostics, bootstrap, failed updates)\n");
  for (const std::string& line : describe(summary.model_set)) fmt::print("  {}\n", line);
  if (!evaluate_on.empty() && !merge->parsed()) {
    RigConfig rig = load_rig_config(config_path);
    if (seed_given) rig.seed = seed;
    rig.samples = evaluate_samples;
    flex.methods = parse_methods(evaluate_methods);
    flex.tasks = iterations;
    fmt::print("{}", run_flexibility_study(rig, evaluate_on, flex, out));
    if (!no_plots) plotted = make_plots(python, out, "flexibility_plots.py") && plotted;
  }
  auto secs = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
  fmt::print(
      "outputs in {} (report.md{}); {:.2f} s Monte Carlo, {:.2f} s summary, {:.2f} s plots\n", out,
      figures_written ? ", fig4-6 PNG" : "", secs(t1 - t0), secs(t2 - t1), secs(t3 - t2));
  if (!timings_path.empty()) {
    std::ofstream timings(timings_path);
    timings << fmt::format(
        "{{\"monte_carlo_s\": {:.6f}, \"summary_s\": {:.6f}, \"plots_s\": {:.6f}}}\n",
        secs(t1 - t0), secs(t2 - t1), secs(t3 - t2));
    if (!timings.flush()) throw ConfigError(timings_path + ": cannot write the timings");
  }
  return say_outcome(summary, plotted ? 0 : 3);
}

}  // namespace

int main(int argc, char** argv) {
#if defined(__GLIBC__)
  // The estimators take and free N-row matrices per update; without this glibc returns them to
  // the kernel each time (mmap / trim), and page faults cost a third of the run in system time.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  try {
    return run(argc, argv);
  } catch (const ffrig::Error& e) {
    fmt::print(stderr, "ffrig-study: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ffrig-study: {}\n", e.what());
    return 2;
  }
}
