// ffrig-session: runs a tuning session in one process and prints theta per task.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include <memory>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/csv.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/reference_evaluation.hpp"
#include "ffrig/session.hpp"
#include "mimo_transcript.hpp"
#include "relative_error.hpp"
#include "stop_lines.hpp"

namespace {

std::string vec(const Eigen::VectorXd& v, const char* f = "{:.9g}") {
  std::vector<std::string> parts;
  for (Eigen::Index i = 0; i < v.size(); ++i) parts.push_back(fmt::format(fmt::runtime(f), v[i]));
  return fmt::format("[{}]", fmt::join(parts, ", "));
}

int run(int argc, char** argv) {
  CLI::App app{
      "Run an in-process feedforward tuning session on the emulated stage and print "
      "theta per task."};
  std::string config_path = ffrig::default_config_path();
  std::string method;
  std::int64_t tasks = 0;
  std::uint64_t seed = 0;
  bool seed_given = false;
  std::vector<std::string> config_overrides;
  ffrig::add_override_option(app, config_overrides);
  app.add_option("--config", config_path, "rig configuration (TOML)")->check(CLI::ExistingFile);
  app.add_option("--method", method,
                 "instrument: " + ffrig::method_names() + " (default: from config)");
  // For launchers and people: the instruments of the table, so that none hard-codes them.
  bool list_methods = false;
  app.add_flag("--list-methods", list_methods,
               "print the instruments (name, tasks, true plant, bootstrapped, theory, z, summary; "
               "tab-separated) "
               "and exit");
  app.add_option("--tasks", tasks, "number of tasks (default: from config)")
      ->check(CLI::PositiveNumber);
  app.add_option_function<std::uint64_t>(
      "--seed", [&](std::uint64_t s) { seed = s, seed_given = true; },
      "noise seed (default: from config)");
  std::string reference_csv;
  app.add_option("--export-reference", reference_csv,
                 "write the reference r and its derivatives (t,r,v,a,j,s) to this CSV file");
  std::vector<std::string> evaluate_on;
  bool evaluate_each = false;
  app.add_option("--evaluate-on", evaluate_on,
                 "configs whose [reference] the final theta runs on, frozen (not tuned on): rms "
                 "and max |e| with noise and its reference-induced part")
      ->delimiter(',')
      ->check(CLI::ExistingFile);
  app.add_flag("--evaluate-each-task", evaluate_each,
               "--evaluate-on after every task (with the theta for the next task), not only at "
               "the end");
  std::string session_json;
  app.add_option("--session-json", session_json,
                 "a multi-axis config ([[axes]]): write the session's record (session.json's "
                 "schema, with \"axes\") here");
  CLI11_PARSE(app, argc, argv);
  if (list_methods) {
    fmt::print("{}", ffrig::method_listing());
    return 0;
  }

  ffrig::RigConfig config = ffrig::load_rig_config(config_path, config_overrides);
  if (!method.empty()) config.estimator.method = ffrig::parse_method(method);
  if (tasks > 0) config.tasks = tasks;
  if (seed_given) config.seed = seed;
  // One axis of [[axes]] is the one-axis config it stands for (the same numbers, bit for bit);
  // more run the multi-axis engine.
  if (config.mimo && config.mimo->size() == 1) config = ffrig::single_axis_config(config);
  if (config.mimo) {
    if (!evaluate_on.empty() || !reference_csv.empty())
      throw ffrig::ConfigError(
          "--evaluate-on and --export-reference take a one-axis config, not [[axes]]");
    return ffrig::run_mimo_transcript(config, config_path, session_json);
  }
  if (!session_json.empty())
    throw ffrig::ConfigError(
        "--session-json is for a multi-axis config ([[axes]]); a one-axis "
        "rig session's session.json is ffrig-report's");

  ffrig::InProcessSession session(config);
  std::vector<std::unique_ptr<ffrig::ReferenceEvaluator>> evaluators;
  for (const std::string& file : evaluate_on)
    evaluators.push_back(std::make_unique<ffrig::ReferenceEvaluator>(
        config, ffrig::load_rig_config(file).reference));
  // A frozen task on each evaluation reference, with noise streams no tuning task uses.
  auto evaluate = [&](const Eigen::VectorXd& theta, std::int64_t after, const char* indent) {
    for (std::size_t b = 0; b < evaluators.size(); ++b) {
      const std::int64_t task = (std::int64_t{1} << 32) +
                                static_cast<std::int64_t>(b + 1) * (std::int64_t{1} << 20) + after;
      const ffrig::FrozenTaskError e = evaluators[b]->evaluate(theta, 0, task);
      fmt::print(
          "{}{} (theta frozen): rms(e) = {:.3e} m  max|e| = {:.3e} m  reference-induced: rms "
          "{:.3e} m  max {:.3e} m\n",
          indent, evaluate_on[b], e.with_noise.rms, e.with_noise.max_abs, e.reference_induced.rms,
          e.reference_induced.max_abs);
    }
  };
  if (!reference_csv.empty()) {
    ffrig::write_reference_csv(reference_csv,
                               ffrig::sample_reference(ffrig::ThirdOrderSetpoint(config.reference),
                                                       config.Ts, config.samples));
    fmt::print("reference written to {}\n", reference_csv);
  }
  const auto names = config.basis.names();
  fmt::print("ffrig session: method {}, {} tasks of {} samples, seed {}, config {}\n",
             ffrig::method_name(config.estimator.method), config.tasks, config.samples, config.seed,
             config_path);
  fmt::print("theta0 (true) = {}\n", vec(config.theta0));
  for (std::int64_t j = 0; j < config.tasks; ++j) {
    const ffrig::TaskOutcome t = session.run_next_task();
    fmt::print("task {:3d}  theta = {}  rms(e) = {:.3e} m  max|e| = {:.3e} m\n", t.task,
               vec(t.theta), t.error.rms, t.error.max_abs);
    if (evaluate_each) evaluate(t.theta_after, t.task + 1, "          next theta on ");
    if (!t.update_due) {
      fmt::print("          (m2: first task of a pair; update after the next task)\n");
      continue;
    }
    if (t.update) {
      const auto& u = *t.update;
      fmt::print("          update: theta_next = {}  std = {}  cond = {:.3g}  steps = {}  {}\n",
                 vec(u.theta_next), vec(u.std, "{:.2e}"), u.condition_number, u.bootstrap_steps,
                 t.decision.accepted ? "applied"
                 : t.theta_kept      ? "not applied: " + t.decision.reason
                                     : "rejected: " + t.decision.reason);
      for (const auto& w : u.warnings) fmt::print("          warning: {}\n", w);
      ffrig::print_stop_lines(t.wald, t.converged, t.session_ends, t.task, config.stop);
      if (t.session_ends) break;
    } else {
      fmt::print("          {}\n", t.decision.reason);
    }
  }
  fmt::print("final theta = {}  relative error vs theta0 = [{}]\n", vec(session.theta()),
             fmt::join(ffrig::relative_error_texts(session.theta(), config.theta0), ", "));
  evaluate(session.theta(), session.next_task(), "final theta on ");
  if (session.converged_after() >= 0)
    fmt::print("tuning converged after task {}\n", session.converged_after());
  else
    fmt::print("tuning did not converge (no statistically insignificant update at level {:g})\n",
               config.stop.level);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const ffrig::Error& e) {
    fmt::print(stderr, "ffrig-session: {}\n", e.what());
    return 2;
  }
}
