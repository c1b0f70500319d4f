#include "ffrig/config_file.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <set>

#include "ffrig/config_location.hpp"
#include "ffrig/config_overrides.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/install_layout.hpp"
#include "ffrig/toml_section.hpp"

namespace ffrig {
namespace {

// Sections read by the processes themselves, not by the core loader.
const std::set<std::string> kProcessSections = {"controller", "logger", "tuner",
                                                "lcm",        "study",  "plant_sim"};

// The entries of [basis] functions or denominator (`key`): {name, difference} or
// {name, coefficients}. A denominator `difference = n` is delta^n without its constant term
// (denominator_difference, basis.hpp), so that A(theta) keeps its leading 1.
std::vector<BasisFunction> read_basis_list(TomlSection& s, const toml::node& n,
                                           const std::string& key, double Ts) {
  const bool den = key == "denominator";
  const toml::array* list = n.as_array();
  if (!list) s.fail(n, key + ": expected an array of tables");
  std::vector<BasisFunction> fns;
  for (const toml::node& item : *list) {
    const toml::table* t = item.as_table();
    if (!t)
      s.fail(item, key +
                       ": each entry must be a table {name = ..., difference = N} or "
                       "{name = ..., coefficients = [...]}");
    const auto name = (*t)["name"].value<std::string>();
    if (!name) s.fail(item, key + ": an entry has no name");
    const auto order = (*t)["difference"].value<std::int64_t>();
    const toml::array* coeffs = (*t)["coefficients"].as_array();
    for (const auto& [k, v] : *t) {
      const std::string entry(k.str());
      // unit: theta's unit for the figures (scripts/figure_labels.py), not used by the math.
      if (entry == "unit" && !v.is_string()) s.fail(v, key + ": unit must be a string");
      if (entry != "name" && entry != "difference" && entry != "coefficients" && entry != "unit")
        s.fail(v, key + ": unknown key '" + entry + "' in '" + *name + "'");
    }
    if (order.has_value() == (coeffs != nullptr))
      s.fail(item, key + ": '" + *name + "' needs exactly one of difference or coefficients");
    if (order) {
      if (*order < (den ? 1 : 0) || *order > 8)
        s.fail(item, key + (den ? ": difference order must be 1..8 (A's constant term is the "
                                  "fixed 1)"
                                : ": difference order must be 0..8"));
      fns.push_back(den ? denominator_difference(*name, static_cast<int>(*order), Ts)
                        : difference_basis(*name, static_cast<int>(*order), Ts));
    } else {
      std::vector<double> c;
      for (const toml::node& v : *coeffs) {
        auto d = v.value<double>();
        if (!d) s.fail(v, key + ": coefficients must be numbers");
        c.push_back(*d);
      }
      if (c.empty()) s.fail(item, key + ": '" + *name + "' has no coefficients");
      fns.push_back({*name, Polynomial(c)});
    }
  }
  return fns;
}

Basis read_basis(TomlSection& s, double Ts, const Basis& fallback) {
  const toml::node* n = s.get("functions");
  const toml::node* d = s.get("denominator");
  if (!n && !d) return fallback;
  std::vector<BasisFunction> fns =
      n ? read_basis_list(s, *n, "functions", Ts) : fallback.functions();
  std::vector<BasisFunction> den;
  if (d) den = read_basis_list(s, *d, "denominator", Ts);
  try {
    return Basis(std::move(fns), std::move(den));
  } catch (const ConfigError& e) {
    s.fail(d ? *d : *n, e.what());
  }
}

NoiseModel parse_noise_model(TomlSection& s, const std::string& name) {
  if (name == "none") return NoiseModel::kNone;
  if (name == "inverse_sensitivity") return NoiseModel::kInverseSensitivity;
  if (name == "white") return NoiseModel::kWhite;
  if (name == "coloured") return NoiseModel::kColoured;
  s.fail_key("model", "unknown noise model '" + name +
                          "' (valid: none, inverse_sensitivity, white, coloured)");
}

PlantForm parse_plant_form(TomlSection& s, const std::string& name) {
  if (name == "exact") return PlantForm::kExact;
  if (name == "paper_rounded") return PlantForm::kPaperRounded;
  if (name == "custom") return PlantForm::kCustom;
  s.fail_key("form", "unknown plant form '" + name + "' (valid: exact, paper_rounded, custom)");
}

// Resource limits (README.md, "Faults"): samples per task and tasks per session are bounded by
// [rig] max_samples and max_tasks, and the memory a process needs for one task (the reference,
// the task's signals, the estimator's regressors: about kBytesPerSample a sample, measured at
// 1e8 samples) must fit in this machine's memory. Checked before anything is allocated.
constexpr std::int64_t kBytesPerSample = 32;

void check_resource_limits(TomlSection& rig, const RigConfig& c) {
  std::int64_t max_samples = 10'000'000, max_tasks = 100'000;
  rig.integer("max_samples", max_samples, 10);
  rig.integer("max_tasks", max_tasks, 1);
  if (static_cast<std::int64_t>(c.samples) > max_samples)
    rig.fail_key("samples", fmt::format("{} exceeds max_samples = {} (about {:.1f} GB per process "
                                        "a task); raise [rig] max_samples to allow it",
                                        c.samples, max_samples,
                                        static_cast<double>(c.samples) * kBytesPerSample / 1e9));
  if (static_cast<std::int64_t>(c.tasks) > max_tasks)
    rig.fail_key("tasks", fmt::format("{} exceeds max_tasks = {}; raise [rig] max_tasks to allow "
                                      "it",
                                      c.tasks, max_tasks));
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0 && c.samples > 0) {
    const double memory = static_cast<double>(pages) * static_cast<double>(page);
    const double need = static_cast<double>(c.samples) * kBytesPerSample;
    if (need > memory / 2)
      rig.fail_key("samples", fmt::format("{} samples take about {:.1f} GB per process, more than "
                                          "half of this machine's {:.1f} GB",
                                          c.samples, need / 1e9, memory / 1e9));
  }
}

RigConfig from_table(const toml::table& root, const std::string& source) {
  RigConfig c = paper_setup();
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    static const std::set<std::string> known = {"rig",   "basis",     "plant",  "feedback",
                                                "noise", "reference", "tuning", "limits"};
    if (!known.count(key) && !kProcessSections.count(key))
      throw ConfigError(
          fmt::format("{}: unknown section [{}]", toml_where(source, v.source()), key));
  }

  TomlSection rig(root, "rig", source);
  rig.number("Ts", c.Ts);
  rig.integer("samples", c.samples);
  rig.integer("tasks", c.tasks);
  rig.integer("seed", c.seed);
  check_resource_limits(rig, c);
  rig.check_no_unknown_keys();

  TomlSection basis(root, "basis", source);
  // The default basis follows Ts.
  c.basis = read_basis(basis, c.Ts, Basis({acceleration_basis(c.Ts), snap_basis(c.Ts)}));
  basis.check_no_unknown_keys();
  if (basis.table() && (basis.table()->get("functions") || basis.table()->get("denominator"))) {
    // The paper's bounds are for its two parameters; another basis brings its own or none.
    c.limits.lower.resize(0);
    c.limits.upper.resize(0);
    c.limits.min_step.resize(0);
    c.limits.sign.clear();
  }

  TomlSection plant(root, "plant", source);
  std::string form = "exact";
  plant.string("form", form);
  c.plant_form = parse_plant_form(plant, form);
  plant.vector("theta0", c.theta0);
  if (c.plant_form == PlantForm::kCustom) {
    if (!plant.table() || !plant.table()->get("num") || !plant.table()->get("den"))
      plant.fail_key("form", "custom needs num and den");
    plant.transfer_function("num", "den", c.custom_plant);
  } else if (plant.get("num") || plant.get("den")) {
    plant.fail_key(plant.table()->get("num") ? "num" : "den", "only for form = \"custom\"");
  }
  plant.check_no_unknown_keys();

  TomlSection feedback(root, "feedback", source);
  feedback.transfer_function("num", "den", c.feedback);
  feedback.check_no_unknown_keys();

  TomlSection noise(root, "noise", source);
  std::string model = "inverse_sensitivity";
  noise.string("model", model);
  c.noise.model = parse_noise_model(noise, model);
  noise.number("lambda", c.noise.lambda);
  noise.transfer_function("h_num", "h_den", c.noise.h);
  if (c.noise.model == NoiseModel::kColoured && c.noise.h.order() == 0 && c.noise.h.num()[0] == 1.0)
    noise.fail_key("model", "coloured needs h_num and h_den");
  noise.check_no_unknown_keys();
  // The residual level check: the whitened residual is eps under every stated noise model
  // (residual_whitening.hpp), so its RMS is lambda.
  c.estimator.diagnostics.expected_noise_rms =
      c.noise.model == NoiseModel::kNone ? 0.0 : c.noise.lambda;
  // The colour of the loop's output noise follows from the stated noise model: with S H = 1 (the
  // paper's model, and the default) it is eps, white, so there is no colour to fit and the paper's
  // covariance is used as published (the study's numbers stay the paper's; a BIC fit would
  // wrongly pick an order in ~0.3 % of its updates). Any other stated model leaves the output
  // noise coloured by S H: its colour is fitted from the data (robust_covariance.hpp).
  // [tuning] noise_max_order overrides either default.
  c.estimator.noise_max_order =
      c.noise.model == NoiseModel::kInverseSensitivity ? 0 : EstimatorConfig{}.noise_max_order;
  // The covariance takes the residual colour S H from the stated model (estimator.hpp).
  c.estimator.noise_model = c.noise.model;
  c.estimator.noise_filter =
      c.noise.model == NoiseModel::kColoured ? c.noise.h : TransferFunction{};

  TomlSection ref(root, "reference", source);
  ref.number("start_time", c.reference.start_time);
  ref.number("dwell", c.reference.dwell);
  ref.numbers("moves", c.reference.moves);
  ref.number("initial_position", c.reference.initial_position);
  ref.number("v_max", c.reference.v_max);
  ref.number("a_max", c.reference.a_max);
  ref.number("j_max", c.reference.j_max);
  ref.check_no_unknown_keys();

  TomlSection tuning(root, "tuning", source);
  std::string method = method_name(c.estimator.method);
  tuning.string("method", method);
  try {
    c.estimator.method = parse_method(method);
  } catch (const ConfigError& e) {
    tuning.fail_key("method", e.what());
  }
  tuning.vector("theta_init", c.theta_init);
  std::string stop = stop_policy_name(c.stop.policy);
  tuning.string("stop", stop);
  try {
    c.stop.policy = parse_stop_policy(stop);
  } catch (const ConfigError& e) {
    tuning.fail_key("stop", e.what());
  }
  tuning.number("stop_level", c.stop.level);
  if (!(c.stop.level > 0.0 && c.stop.level < 1.0))
    tuning.fail_key("stop_level", fmt::format("stop_level = {} must lie in (0, 1)", c.stop.level));
  tuning.number("bootstrap_tolerance", c.estimator.bootstrap_tolerance);
  tuning.integer("bootstrap_max_steps", c.estimator.bootstrap_max_steps);
  tuning.integer("instrument_lags", c.estimator.instrument_lags);
  tuning.number("max_condition_number", c.estimator.max_condition_number);
  tuning.integer("noise_max_order", c.estimator.noise_max_order);
  if (c.estimator.noise_max_order < 0 || c.estimator.noise_max_order > 200)
    tuning.fail_key("noise_max_order", "noise_max_order must lie in 0 .. 200");
  tuning.boolean("diagnostics", c.estimator.diagnostics.enabled);
  tuning.transfer_function("prefilter_num", "prefilter_den", c.estimator.prefilter);
  if (const toml::node* w = tuning.get("weighting")) {
    const toml::array* rows = w->as_array();
    if (!rows || rows->empty()) tuning.fail(*w, "weighting: expected an array of rows");
    const auto n = static_cast<Eigen::Index>(rows->size());
    c.estimator.weighting = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const toml::array* row = rows->get(static_cast<std::size_t>(i))->as_array();
      if (!row || static_cast<Eigen::Index>(row->size()) != n)
        tuning.fail(*w, "weighting: must be a square matrix");
      for (Eigen::Index j = 0; j < n; ++j) {
        auto v = row->get(static_cast<std::size_t>(j))->value<double>();
        if (!v) tuning.fail(*w, "weighting: entries must be numbers");
        c.estimator.weighting(i, j) = *v;
      }
    }
  }
  tuning.check_no_unknown_keys();

  TomlSection limits(root, "limits", source);
  limits.vector("lower", c.limits.lower);
  limits.vector("upper", c.limits.upper);
  limits.number("max_relative_step", c.limits.max_relative_step);
  limits.vector("min_step", c.limits.min_step);
  limits.number("interval_steps", c.limits.interval_steps);
  if (limits.get("sign")) {
    std::vector<std::string> signs;
    limits.strings("sign", signs, {"any", "positive", "negative"});
    c.limits.sign.clear();
    for (const std::string& s : signs) c.limits.sign.push_back(parse_sign(s));
  }
  limits.check_no_unknown_keys();

  try {
    validate(c);
  } catch (const MisconfiguredKey& e) {
    throw ConfigError(where_in_config(root, source, e.keys()) + ": " + e.what());
  } catch (const ConfigError& e) {
    throw ConfigError(source + ": " + e.what());
  }
  return c;
}

}  // namespace

std::string default_config_path() { return data_dir() + "/paper.toml"; }

RigConfig parse_rig_config(const std::string& text, const std::string& source) {
  return from_table(parse_toml_text(text, source), source);
}

RigConfig load_rig_config(const std::string& path, const std::vector<std::string>& overrides) {
  return from_table(load_toml_with_overrides(path, overrides), path);
}

RigConfig rig_config_from_toml(const toml::table& root, const std::string& source) {
  return from_table(root, source);
}

}  // namespace ffrig
