#include "ffrig/config_keys.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <limits>

#include "basis_keys.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"

namespace ffrig {

// ---- [basis] -----------------------------------------------------------------------------------

// A denominator `difference = n` is delta^n without its constant term (denominator_difference,
// basis.hpp), so that A(theta) keeps its leading 1.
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
    std::string unit;  // theta's unit for figures and outputs (BasisFunction::unit)
    for (const auto& [k, v] : *t) {
      const std::string entry(k.str());
      if (entry == "unit" && !v.is_string()) s.fail(v, key + ": unit must be a string");
      if (entry == "unit") unit = *v.value<std::string>();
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
      if (!unit.empty()) fns.back().unit = unit;
    } else {
      std::vector<double> c;
      for (const toml::node& v : *coeffs) {
        auto d = v.value<double>();
        if (!d) s.fail(v, key + ": coefficients must be numbers");
        c.push_back(*d);
      }
      if (c.empty()) s.fail(item, key + ": '" + *name + "' has no coefficients");
      fns.push_back({*name, Polynomial(c), unit});  // Basis derives an absent unit
    }
  }
  return fns;
}

namespace {

using Json = nlohmann::json;

Json vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }
Json poly(const Polynomial& p) { return p.coefficients(); }

// ---- [rig] -------------------------------------------------------------------------------------

// Resource limits (README.md, "Faults"): samples per task and tasks per session are bounded by
// [rig] max_samples and max_tasks, and the memory a process needs for one task (the reference,
// the task's signals, the estimator's regressors: about kBytesPerSample a sample, measured at
// 1e8 samples) must fit in this machine's memory. Checked before anything is allocated.
constexpr std::int64_t kBytesPerSample = 32;

void check_resource_limits(TomlSection& rig, RigConfig& c) {
  if (static_cast<std::int64_t>(c.samples) > c.max_samples)
    rig.fail_key("samples", fmt::format("{} exceeds max_samples = {} (about {:.1f} GB per process "
                                        "a task); raise [rig] max_samples to allow it",
                                        c.samples, c.max_samples,
                                        static_cast<double>(c.samples) * kBytesPerSample / 1e9));
  if (static_cast<std::int64_t>(c.tasks) > c.max_tasks)
    rig.fail_key("tasks", fmt::format("{} exceeds max_tasks = {}; raise [rig] max_tasks to allow "
                                      "it",
                                      c.tasks, c.max_tasks));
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

// `functions` and `denominator` are read together (one Basis), by the first entry.
void read_functions(TomlSection& s, RigConfig& c) {
  // The default basis follows Ts.
  c.basis = read_basis(s, c.Ts, Basis({acceleration_basis(c.Ts), snap_basis(c.Ts)}));
  if (s.table() && (s.table()->get("functions") || s.table()->get("denominator"))) {
    // The paper's bounds are for its two parameters; another basis brings its own or none.
    c.limits.lower.resize(0);
    c.limits.upper.resize(0);
    c.limits.min_step.resize(0);
    c.limits.sign.clear();
  }
}

Json function_list(const std::vector<BasisFunction>& fns) {
  Json out = Json::array();
  for (const BasisFunction& f : fns)
    out.push_back({{"name", f.name}, {"coefficients", poly(f.psi)}, {"unit", f.unit}});
  return out;
}
Json functions_value(const RigConfig& c) { return function_list(c.basis.functions()); }
Json denominator_value(const RigConfig& c) { return function_list(c.basis.denominator()); }

// ---- [plant] -----------------------------------------------------------------------------------

// A string key naming one of an enum's values: each value's name once, for the reader, the
// value in effect and the refusal's list of valid names.
template <class Enum>
using Names = std::vector<std::pair<Enum, const char*>>;

const Names<PlantForm> kPlantForms = {{PlantForm::kExact, "exact"},
                                      {PlantForm::kPaperRounded, "paper_rounded"},
                                      {PlantForm::kCustom, "custom"}};
const Names<NoiseModel> kNoiseModels = {{NoiseModel::kNone, "none"},
                                        {NoiseModel::kInverseSensitivity, "inverse_sensitivity"},
                                        {NoiseModel::kWhite, "white"},
                                        {NoiseModel::kColoured, "coloured"}};

template <class Enum>
const char* name_of(const Names<Enum>& names, Enum value) {
  for (const auto& [v, name] : names)
    if (v == value) return name;
  return names.front().second;
}

// Reads `key` into `out`; an unknown name is refused as "unknown WHAT 'x' (valid: a, b, c)".
template <class Enum>
void read_choice(TomlSection& s, const char* key, const char* what, const Names<Enum>& names,
                 Enum& out) {
  std::string name = name_of(names, out);
  s.string(key, name);
  std::string valid;
  for (const auto& [v, n] : names) {
    if (name == n) {
      out = v;
      return;
    }
    valid += (valid.empty() ? "" : ", ") + std::string(n);
  }
  s.fail_key(key, fmt::format("unknown {} '{}' (valid: {})", what, name, valid));
}

// A multi-axis stage ([[axes]]) takes exact or custom; its custom P is [[plant.entries]], read
// with the axes (mimo_config_file.cpp), and the one-axis plant_form stays exact.
void read_plant_form(TomlSection& s, RigConfig& c) {
  if (!c.mimo) {
    read_choice(s, "form", "plant form", kPlantForms, c.plant_form);
    return;
  }
  PlantForm form = c.mimo->custom_plant ? PlantForm::kCustom : PlantForm::kExact;
  read_choice(s, "form", "plant form", kPlantForms, form);
  if (form == PlantForm::kPaperRounded)
    s.fail_key("form",
               "paper_rounded is the paper's one-axis stage; a multi-axis stage "
               "([[axes]]) is exact or custom");
  c.mimo->custom_plant = form == PlantForm::kCustom;
}

Json plant_form_value(const RigConfig& c) {
  if (c.mimo) return c.mimo->custom_plant ? "custom" : "exact";
  return name_of(kPlantForms, c.plant_form);
}

// [[plant.entries]]: marked read here, read with the axes (mimo_config_file.cpp).
void read_plant_entries(TomlSection& s, RigConfig& c) {
  if (s.get("entries") && !c.mimo)
    s.fail_key("entries",
               "[[plant.entries]] are the entries of a multi-axis stage: they need "
               "[[axes]] (a one-axis stage is num / den)");
}

void read_custom_plant(TomlSection& s, RigConfig& c) {
  if (c.mimo) {
    if (s.get("num") || s.get("den"))
      s.fail_key(s.table()->get("num") ? "num" : "den",
                 "a multi-axis stage ([[axes]]) gives P entry by entry in [[plant.entries]] "
                 "{output, input, num, den}");
    if (c.mimo->custom_plant && !s.table()->get("entries"))
      s.fail_key("form", "custom needs [[plant.entries]] {output, input, num, den}");
    return;
  }
  if (c.plant_form == PlantForm::kCustom) {
    if (!s.table() || !s.table()->get("num") || !s.table()->get("den"))
      s.fail_key("form", "custom needs num and den");
    s.transfer_function("num", "den", c.custom_plant);
  } else if (s.get("num") || s.get("den")) {
    s.fail_key(s.table()->get("num") ? "num" : "den", "only for form = \"custom\"");
  }
}

Json custom_plant_part(const RigConfig& c, bool num) {
  if (c.plant_form != PlantForm::kCustom) return nullptr;
  return poly(num ? c.custom_plant.num() : c.custom_plant.den());
}

// ---- [noise] -----------------------------------------------------------------------------------

void finish_noise(TomlSection& s, RigConfig& c) {
  if (c.noise.model == NoiseModel::kColoured && c.noise.h.order() == 0 && c.noise.h.num()[0] == 1.0)
    s.fail_key("model", "coloured needs h_num and h_den");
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
}

// ---- [tuning] ----------------------------------------------------------------------------------

// A string key parsed by the core's own parser (parse_method, parse_stop_policy), whose refusal
// names the valid values.
template <class T>
void read_parsed(TomlSection& s, const char* key, const char* (*name)(T),
                 T (*parse)(const std::string&), T& out) {
  std::string text = name(out);
  s.string(key, text);
  try {
    out = parse(text);
  } catch (const ConfigError& e) {
    s.fail_key(key, e.what());
  }
}

void read_weighting(TomlSection& s, RigConfig& c) {
  const toml::node* w = s.get("weighting");
  if (!w) return;
  const toml::array* rows = w->as_array();
  if (!rows || rows->empty()) s.fail(*w, "weighting: expected an array of rows");
  const auto n = static_cast<Eigen::Index>(rows->size());
  c.estimator.weighting = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const toml::array* row = rows->get(static_cast<std::size_t>(i))->as_array();
    if (!row || static_cast<Eigen::Index>(row->size()) != n)
      s.fail(*w, "weighting: must be a square matrix");
    for (Eigen::Index j = 0; j < n; ++j) {
      auto v = row->get(static_cast<std::size_t>(j))->value<double>();
      if (!v) s.fail(*w, "weighting: entries must be numbers");
      c.estimator.weighting(i, j) = *v;
    }
  }
}

Json weighting_value(const RigConfig& c) {
  const Eigen::MatrixXd& w = c.estimator.weighting;
  if (w.size() == 0) return nullptr;  // W = I
  Json rows = Json::array();
  for (Eigen::Index i = 0; i < w.rows(); ++i) rows.push_back(vec(w.row(i).transpose()));
  return rows;
}

// ---- [limits] ----------------------------------------------------------------------------------

void read_sign(TomlSection& s, RigConfig& c) {
  if (!s.get("sign")) return;
  std::vector<std::string> signs;
  s.strings("sign", signs, {"any", "positive", "negative"});
  c.limits.sign.clear();
  for (const std::string& name : signs) c.limits.sign.push_back(parse_sign(name));
}

Json sign_value(const RigConfig& c) {
  Json out = Json::array();
  for (SignConstraint s : c.limits.sign) out.push_back(sign_name(s));
  return out;
}

// ---- the table ---------------------------------------------------------------------------------

// A number, integer, boolean or vector key read straight into one member: its reader and value.
#define FFRIG_NUMBER(key, member)                                \
  [](TomlSection& s, RigConfig& c) { s.number(key, c.member); }, \
      [](const RigConfig& c) -> Json { return c.member; }
#define FFRIG_INTEGER(key, member, min)                                \
  [](TomlSection& s, RigConfig& c) { s.integer(key, c.member, min); }, \
      [](const RigConfig& c) -> Json { return c.member; }
#define FFRIG_BOOLEAN(key, member)                                \
  [](TomlSection& s, RigConfig& c) { s.boolean(key, c.member); }, \
      [](const RigConfig& c) -> Json { return c.member; }
#define FFRIG_VECTOR(key, member)                                \
  [](TomlSection& s, RigConfig& c) { s.vector(key, c.member); }, \
      [](const RigConfig& c) -> Json { return vec(c.member); }
// num and den of a transfer function: num's entry reads both (an error in den is den's).
#define FFRIG_FILTER(num_key, den_key, member)                                           \
  [](TomlSection& s, RigConfig& c) { s.transfer_function(num_key, den_key, c.member); }, \
      [](const RigConfig& c) -> Json { return poly(c.member.num()); }
#define FFRIG_FILTER_DEN(member) \
  nullptr, [](const RigConfig& c) -> Json { return poly(c.member.den()); }

constexpr std::int64_t kNoMin = std::numeric_limits<std::int64_t>::min();

std::vector<ConfigSectionInfo> build_sections() {
  return {
      {"rig",
       "the session: sample time, task length, tasks, noise seed, resource bounds",
       {
           {"Ts", "number", "s", "sample time", FFRIG_NUMBER("Ts", Ts)},
           {"samples", "integer", "", "N, samples per task",
            FFRIG_INTEGER("samples", samples, kNoMin)},
           {"tasks", "integer", "", "tasks in a session", FFRIG_INTEGER("tasks", tasks, kNoMin)},
           {"seed", "integer", "",
            "fixes every noise sample; task k of realization l always gets the same noise",
            FFRIG_INTEGER("seed", seed, kNoMin)},
           {"max_samples", "integer", "",
            "bound on samples (about 32 bytes a sample per process; also checked against the "
            "machine's memory)",
            FFRIG_INTEGER("max_samples", max_samples, 10)},
           {"max_tasks", "integer", "", "bound on tasks", FFRIG_INTEGER("max_tasks", max_tasks, 1)},
       },
       check_resource_limits},
      {"basis",
       "Cff(theta) = B(theta) / A(theta), B = sum_i psi_i(q^-1) theta_i (A = 1 without a "
       "denominator)",
       {
           {"functions", "array of tables {name, difference = n | coefficients = [...], unit}", "",
            "the basis functions psi_i: (1 - q^-1)^n / Ts^n or a FIR polynomial in q^-1; unit is "
            "theta_i's (default: kg s^(n-2), n the zeros at q = 1); a basis of your own drops "
            "the [limits] defaults",
            read_functions, functions_value},
           {"denominator", "array of tables {name, difference = n | coefficients = [...], unit}",
            "",
            "the denominator functions phi_j of a rational Cff = B / A, A = 1 + sum_j phi_j "
            "theta_a,j: a difference is delta^n without its constant term, coefficients must "
            "start with 0; theta lists the numerator's parameters first (absent: polynomial Cff)",
            nullptr, denominator_value},
       },
       nullptr},
      {"plant",
       "the true system the plant emulator runs",
       {
           {"form", "string: exact | paper_rounded | custom", "",
            "exact: P = 1 / (Psi theta0); paper_rounded: the paper's printed coefficients; "
            "custom: num / den",
            read_plant_form, plant_form_value},
           {"theta0", "array of numbers", "units of theta_i", "true parameters",
            FFRIG_VECTOR("theta0", theta0)},
           {"num", "array of numbers", "", "form = \"custom\": P's numerator in q^-1",
            read_custom_plant, [](const RigConfig& c) { return custom_plant_part(c, true); }},
           {"den", "array of numbers", "", "form = \"custom\": P's denominator in q^-1", nullptr,
            [](const RigConfig& c) { return custom_plant_part(c, false); }},
           {"entries", "array of tables {output, input, num, den}", "",
            "[[plant.entries]], a multi-axis stage with form = \"custom\": P_(output, input) = "
            "num / den in q^-1, output and input axis names (absent entries 0; see [[axes]])",
            read_plant_entries, [](const RigConfig&) -> Json { return nullptr; }},
       },
       nullptr},
      {"feedback",
       "the feedback controller Cfb",
       {
           {"num", "array of numbers", "", "Cfb's numerator in q^-1; strictly proper (num[0] = 0)",
            FFRIG_FILTER("num", "den", feedback)},
           {"den", "array of numbers", "", "Cfb's denominator in q^-1", FFRIG_FILTER_DEN(feedback)},
       },
       nullptr},
      {"noise",
       "the output noise v",
       {
           {"model", "string: none | inverse_sensitivity | white | coloured", "",
            "inverse_sensitivity: v = H eps with H = 1 + P Cfb (S H = 1); white: v = eps; "
            "coloured: v = H eps with h_num / h_den; none",
            [](TomlSection& s, RigConfig& c) {
              read_choice(s, "model", "noise model", kNoiseModels, c.noise.model);
            },
            [](const RigConfig& c) -> Json { return name_of(kNoiseModels, c.noise.model); }},
           {"lambda", "number", "m", "standard deviation of eps",
            FFRIG_NUMBER("lambda", noise.lambda)},
           {"h_num", "array of numbers", "", "model = \"coloured\": H's numerator in q^-1",
            FFRIG_FILTER("h_num", "h_den", noise.h)},
           {"h_den", "array of numbers", "", "model = \"coloured\": H's denominator in q^-1",
            FFRIG_FILTER_DEN(noise.h)},
       },
       finish_noise},
      {"reference",
       "3rd-order (jerk-limited) point-to-point moves, sampled exactly",
       {
           {"start_time", "number", "s", "time at which the first move starts",
            FFRIG_NUMBER("start_time", reference.start_time)},
           {"dwell", "number", "s", "rest between the end of a move and the next",
            FFRIG_NUMBER("dwell", reference.dwell)},
           {"moves", "array of numbers", "m", "relative distance of each move, in order",
            [](TomlSection& s, RigConfig& c) { s.numbers("moves", c.reference.moves); },
            [](const RigConfig& c) -> Json { return c.reference.moves; }},
           {"initial_position", "number", "m", "position before the first move",
            FFRIG_NUMBER("initial_position", reference.initial_position)},
           {"v_max", "number", "m/s", "velocity limit", FFRIG_NUMBER("v_max", reference.v_max)},
           {"a_max", "number", "m/s^2", "acceleration limit",
            FFRIG_NUMBER("a_max", reference.a_max)},
           {"j_max", "number", "m/s^3", "jerk limit", FFRIG_NUMBER("j_max", reference.j_max)},
       },
       nullptr},
      {"tuning",
       "the estimator, the initial theta and when tuning is done",
       {
           {"method", "string: an instrument of the table", "",
            "the instrument (ffrig-session --list-methods)",
            [](TomlSection& s, RigConfig& c) {
              read_parsed(s, "method", method_name, parse_method, c.estimator.method);
            },
            [](const RigConfig& c) -> Json { return method_name(c.estimator.method); }},
           {"theta_init", "array of numbers", "units of theta_i", "theta^0 of a session",
            FFRIG_VECTOR("theta_init", theta_init)},
           {"stop", "string: never | keep | end", "",
            "after an insignificant update (Wald test at stop_level): keep tuning, keep theta, or "
            "end the session",
            [](TomlSection& s, RigConfig& c) {
              read_parsed(s, "stop", stop_policy_name, parse_stop_policy, c.stop.policy);
            },
            [](const RigConfig& c) -> Json { return stop_policy_name(c.stop.policy); }},
           {"stop_level", "number in (0, 1)", "", "the stop rule's test level",
            [](TomlSection& s, RigConfig& c) {
              s.number("stop_level", c.stop.level);
              if (!(c.stop.level > 0.0 && c.stop.level < 1.0))
                s.fail_key("stop_level",
                           fmt::format("stop_level = {} must lie in (0, 1)", c.stop.level));
            },
            [](const RigConfig& c) -> Json { return c.stop.level; }},
           {"bootstrap_tolerance", "number", "",
            "prop: stop when theta^{j+1} moves less than this (relative)",
            FFRIG_NUMBER("bootstrap_tolerance", estimator.bootstrap_tolerance)},
           {"bootstrap_max_steps", "integer", "", "prop: cap on the bootstrap's solves",
            FFRIG_INTEGER("bootstrap_max_steps", estimator.bootstrap_max_steps, kNoMin)},
           {"instrument_lags", "integer", "", "extended IV: n_z = n_theta (1 + lags)",
            FFRIG_INTEGER("instrument_lags", estimator.instrument_lags, kNoMin)},
           {"max_condition_number", "number", "", "of the scaled R_N; above it the task is refused",
            FFRIG_NUMBER("max_condition_number", estimator.max_condition_number)},
           {"noise_max_order", "integer in 0 .. 200", "",
            "largest AR order of the output noise's fitted colour (default: 0 for "
            "inverse_sensitivity, else 20)",
            [](TomlSection& s, RigConfig& c) {
              s.integer("noise_max_order", c.estimator.noise_max_order);
              if (c.estimator.noise_max_order < 0 || c.estimator.noise_max_order > 200)
                s.fail_key("noise_max_order", "noise_max_order must lie in 0 .. 200");
            },
            [](const RigConfig& c) -> Json { return c.estimator.noise_max_order; }},
           {"diagnostics", "boolean", "", "the model-set tests of every update",
            FFRIG_BOOLEAN("diagnostics", estimator.diagnostics.enabled)},
           {"prefilter_num", "array of numbers", "", "the prefilter L's numerator in q^-1",
            FFRIG_FILTER("prefilter_num", "prefilter_den", estimator.prefilter)},
           {"prefilter_den", "array of numbers", "", "the prefilter L's denominator in q^-1",
            FFRIG_FILTER_DEN(estimator.prefilter)},
           {"coupling", "boolean", "",
            "a multi-axis stage: false tunes only Cff's diagonal [[feedforward]] entries (the "
            "stage keeps its coupling), to measure the cross-talk they leave",
            [](TomlSection& s, RigConfig& c) {
              if (!c.mimo) {
                if (s.get("coupling"))
                  s.fail_key("coupling", "only for a multi-axis stage ([[axes]])");
                return;
              }
              s.boolean("coupling", c.mimo->coupling);
            },
            [](const RigConfig& c) -> Json {
              if (!c.mimo) return nullptr;
              return c.mimo->coupling;
            }},
           {"weighting", "array of arrays of numbers", "",
            "W, n_z x n_z, symmetric positive definite (default: I)", read_weighting,
            weighting_value},
       },
       nullptr},
      {"limits",
       "the controller applies a new theta only inside these bounds and steps",
       {
           {"lower", "array of numbers", "units of theta_i", "exclusive lower bounds",
            FFRIG_VECTOR("lower", limits.lower)},
           {"upper", "array of numbers", "units of theta_i", "exclusive upper bounds",
            FFRIG_VECTOR("upper", limits.upper)},
           {"max_relative_step", "number", "", "largest step relative to |theta_i|",
            FFRIG_NUMBER("max_relative_step", limits.max_relative_step)},
           {"min_step", "array of numbers", "units of theta_i", "the step floor at and near 0",
            FFRIG_VECTOR("min_step", limits.min_step)},
           {"interval_steps", "number", "",
            "the step floor from the data, in half-widths of the update's 95 % interval (0: none)",
            FFRIG_NUMBER("interval_steps", limits.interval_steps)},
           {"sign", "array of strings: any | positive | negative", "", "per parameter", read_sign,
            sign_value},
       },
       nullptr},
  };
}

#undef FFRIG_NUMBER
#undef FFRIG_INTEGER
#undef FFRIG_BOOLEAN
#undef FFRIG_VECTOR
#undef FFRIG_FILTER
#undef FFRIG_FILTER_DEN

}  // namespace

const std::vector<ConfigSectionInfo>& rig_config_sections() {
  static const std::vector<ConfigSectionInfo> sections = build_sections();
  return sections;
}

nlohmann::json rig_config_values(const RigConfig& config) {
  nlohmann::json out = config_values(rig_config_sections(), config);
  if (config.mimo) out.update(mimo_config_values(*config.mimo));
  return out;
}

std::string config_reference_section(const char* name, const char* meaning,
                                     const std::vector<ConfigReferenceRow>& rows) {
  std::string out = fmt::format("### [{}]\n\n{}.\n\n", name, meaning);
  out += "| key | type | default | unit | meaning |\n|---|---|---|---|---|\n";
  for (const ConfigReferenceRow& row : rows) {
    std::string type;  // a table cell: the pipe of "a | b" escaped
    for (const char* p = row.type; *p; ++p)
      type += *p == '|' ? std::string("\\|") : std::string(1, *p);
    out += fmt::format("| `{}` | {} | `{}` | {} | {} |\n", row.name, type, row.shown, row.unit,
                       row.meaning);
  }
  return out + "\n";
}

std::string rig_config_reference() {
  return config_reference(rig_config_sections(), parse_rig_config("", "<defaults>")) +
         mimo_config_reference();
}

}  // namespace ffrig
