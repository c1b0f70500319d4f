// [[axes]], [[feedforward]] and [[plant.entries]] read into RigConfig::mimo (mimo_config.hpp).
// Every check that can name a line does so here; the stage as a whole (Cff(theta0)^-1) is
// formed at the end, so that a file whose stage cannot be built is refused at load.
#include "mimo_config_file.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <tuple>

#include "basis_keys.hpp"
#include "ffrig/config_keys.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/toml_section.hpp"

namespace ffrig {
namespace {

// The tables of the array `key` (top level, or [plant] entries); nullptr if absent.
const toml::array* array_of_tables(const toml::node* n, const std::string& source,
                                   const std::string& what) {
  if (!n) return nullptr;
  const toml::array* a = n->as_array();
  if (a)
    for (const toml::node& item : *a)
      if (!item.is_table()) a = nullptr;
  if (!a || a->empty())
    throw ConfigError(fmt::format("{}: {}: expected an array of tables ({} followed by its keys)",
                                  toml_where(source, n->source()), what, what));
  return a;
}

// A one-axis key that the multi-axis tables replace: refused where the file gives it.
void refuse_one_axis_key(const toml::table& root, const std::string& source,
                         const std::string& section, const std::string& key,
                         const std::string& instead) {
  const toml::table* t = root[section].as_table();
  const toml::node* n = t ? t->get(key) : nullptr;
  if (n)
    throw ConfigError(fmt::format("{}: [{}] {}: a multi-axis stage ([[axes]]) gives it {}",
                                  toml_where(source, n->source()), section, key, instead));
}

bool valid_axis_name(const std::string& name) {
  if (name.empty() || name.size() > 16) return false;
  for (char ch : name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) return false;
  return true;
}

// An axis named by `key` (drive, reference, output, input): its index.
std::size_t axis_key(TomlSection& s, const std::string& key, const std::vector<AxisConfig>& axes) {
  std::string name;
  if (!s.string(key, name)) s.fail_key(key, "required: the name of one of the [[axes]]");
  std::vector<std::string> names;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    if (axes[a].name == name) return a;
    names.push_back(axes[a].name);
  }
  s.fail_key(key, fmt::format("unknown axis '{}' (the [[axes]]: {}); the stage is n x n over the "
                              "axes, one drive u and one encoder y each",
                              name, fmt::join(names, ", ")));
}

AxisConfig read_axis(TomlSection& s, const RigConfig& c, const std::vector<AxisConfig>& before) {
  AxisConfig axis;
  if (!s.string("name", axis.name)) s.fail_key("name", "required (letters, digits, '_')");
  if (!valid_axis_name(axis.name))
    s.fail_key("name",
               fmt::format("'{}' is not an axis name (1..16 letters, digits, '_')", axis.name));
  for (const AxisConfig& other : before)
    if (other.name == axis.name) s.fail_key("name", fmt::format("'{}' names two axes", axis.name));
  s.relabel(fmt::format("[[axes]] '{}'", axis.name));
  axis.feedback = c.feedback;
  s.transfer_function("feedback_num", "feedback_den", axis.feedback);
  if (!axis.feedback.strictly_proper())
    s.fail_key(s.table()->get("feedback_num") ? "feedback_num" : "feedback_den",
               "Cfb must be strictly proper (feedback_num[0] = 0)");
  axis.lambda = c.noise.lambda;
  s.number("lambda", axis.lambda, 0.0);
  if (c.noise.model != NoiseModel::kNone && !(axis.lambda > 0))
    s.fail_key("lambda",
               fmt::format("must be > 0 with [noise] model = \"{}\"",
                           c.noise.model == NoiseModel::kWhite      ? "white"
                           : c.noise.model == NoiseModel::kColoured ? "coloured"
                                                                    : "inverse_sensitivity"));
  ReferenceConfig& r = axis.reference = c.reference;
  s.number("start_time", r.start_time, 0.0);
  s.number("dwell", r.dwell, 0.0);
  s.numbers("moves", r.moves);
  s.number("initial_position", r.initial_position);
  s.number("v_max", r.v_max, 0.0);
  s.number("a_max", r.a_max, 0.0);
  s.number("j_max", r.j_max, 0.0);
  for (const auto& [key, value] :
       {std::pair{"v_max", r.v_max}, {"a_max", r.a_max}, {"j_max", r.j_max}})
    if (!(value > 0) || !std::isfinite(value))
      s.fail_key(key, fmt::format("{} must be finite and > 0", value));
  for (const auto& [key, value] : {std::pair{"start_time", r.start_time}, {"dwell", r.dwell}})
    if (!std::isfinite(value)) s.fail_key(key, "must be finite");
  try {
    sample_reference(ThirdOrderSetpoint(r), c.Ts, c.samples);
  } catch (const ConfigError& e) {
    s.fail_key(s.table()->get("moves") ? "moves" : "start_time", e.what());
  }
  s.check_no_unknown_keys();
  return axis;
}

// A per-parameter vector key of an entry: n numbers (absent: empty).
Eigen::VectorXd entry_vector(TomlSection& s, const std::string& key, Eigen::Index n,
                             const std::string& functions) {
  Eigen::VectorXd v;
  s.vector(key, v);
  if (s.table()->get(key) && v.size() != n)
    s.fail_key(key, fmt::format("has {} entries, {} {}", v.size(), functions, n));
  return v;
}

FeedforwardConfig read_feedforward(TomlSection& s, const RigConfig& c, const MimoConfig& m,
                                   const std::vector<FeedforwardConfig>& before) {
  FeedforwardConfig f;
  f.drive = axis_key(s, "drive", m.axes);
  f.reference = axis_key(s, "reference", m.axes);
  const std::string drive = m.axes[f.drive].name, ref = m.axes[f.reference].name;
  s.relabel(fmt::format("[[feedforward]] {} <- {}", drive, ref));
  for (const FeedforwardConfig& other : before)
    if (other.drive == f.drive && other.reference == f.reference)
      s.fail_key(
          "reference",
          fmt::format("the entry of drive '{}' from reference '{}' is given twice", drive, ref));
  const toml::node* fn = s.get("functions");
  if (!fn) s.fail_key("functions", "required: the entry's basis functions, as [basis] functions");
  std::vector<BasisFunction> functions = read_basis_list(s, *fn, "functions", c.Ts);
  std::vector<BasisFunction> den;
  if (const toml::node* d = s.get("denominator")) den = read_basis_list(s, *d, "denominator", c.Ts);
  try {
    f.basis = Basis(std::move(functions), std::move(den));
  } catch (const ConfigError& e) {
    s.fail(*fn, std::string("functions: ") + e.what());
  }
  const auto n = static_cast<Eigen::Index>(f.basis.size());
  const std::string sized =
      fmt::format("the entry's functions{}", f.basis.rational() ? " and denominator" : "");
  f.theta0 = entry_vector(s, "theta0", n, sized);
  if (!m.custom_plant && f.theta0.size() == 0)
    s.fail_key("theta0",
               "required with [plant] form = \"exact\" (the stage is Cff(theta0)^-1 of the "
               "entries)");
  f.theta_init = entry_vector(s, "theta_init", n, sized);
  if (f.theta_init.size() == 0)
    s.fail_key("theta_init", fmt::format("required: theta^0 of this entry, {} numbers", n));
  f.lower = entry_vector(s, "lower", n, sized);
  f.upper = entry_vector(s, "upper", n, sized);
  f.min_step = entry_vector(s, "min_step", n, sized);
  if (s.get("sign")) {
    std::vector<std::string> signs;
    s.strings("sign", signs, {"any", "positive", "negative"});
    if (static_cast<Eigen::Index>(signs.size()) != n)
      s.fail_key("sign", fmt::format("has {} entries, {} {}", signs.size(), sized, n));
    for (const std::string& name : signs) f.sign.push_back(parse_sign(name));
  }
  s.check_no_unknown_keys();
  // The entry's own bounds, with [limits]' shared step rules; theta_init must pass them.
  UpdateLimits own = c.limits;
  own.lower = f.lower;
  own.upper = f.upper;
  own.min_step = f.min_step;
  own.sign = f.sign;
  if (std::string problem = limits_problem(own, n); !problem.empty()) {
    const std::string prefix = "[limits] ";
    if (problem.rfind(prefix, 0) == 0) problem = problem.substr(prefix.size());
    const std::size_t end = problem.find_first_of(" [");
    const std::string key = problem.substr(0, end);
    s.fail_key(s.table()->get(key) ? key : "lower", problem);
  }
  if (const std::string t = outside_limits(own, f.theta_init, f.basis.names()); !t.empty())
    s.fail_key("theta_init", t);
  return f;
}

PlantEntryConfig read_plant_entry(TomlSection& s, const MimoConfig& m,
                                  const std::vector<PlantEntryConfig>& before) {
  PlantEntryConfig p;
  p.output = axis_key(s, "output", m.axes);
  p.input = axis_key(s, "input", m.axes);
  s.relabel(fmt::format("[[plant.entries]] {} <- {}", m.axes[p.output].name, m.axes[p.input].name));
  for (const PlantEntryConfig& other : before)
    if (other.output == p.output && other.input == p.input)
      s.fail_key("input", "this entry of P is given twice");
  if (!s.table()->get("num") || !s.table()->get("den"))
    s.fail_key(s.table()->get("num") ? "den" : "num", "required (P_(output, input) = num / den)");
  s.transfer_function("num", "den", p.tf);
  s.check_no_unknown_keys();
  return p;
}

// Every axis's encoder must see some drive and every drive reach some encoder.
void check_stage_shape(const MimoConfig& m, const std::string& source, const toml::node& at) {
  const std::size_t n = m.size();
  for (std::size_t a = 0; a < n; ++a) {
    bool row = false, col = false;
    for (const PlantEntryConfig& p : m.plant) {
      row = row || p.output == a;
      col = col || p.input == a;
    }
    if (!row || !col)
      throw ConfigError(fmt::format(
          "{}: [[plant.entries]]: axis '{}' has no entry with {} = '{}' (its {} would be "
          "{}); the stage is n x n, every axis's row and column need an entry",
          toml_where(source, at.source()), m.axes[a].name, !row ? "output" : "input",
          m.axes[a].name, !row ? "encoder" : "drive",
          !row ? "noise alone" : "connected to nothing"));
  }
}

}  // namespace

void read_mimo_sections(const toml::table& root, const std::string& source, RigConfig& c) {
  const toml::table* plant_table = root["plant"].as_table();
  const toml::node* entries_node = plant_table ? plant_table->get("entries") : nullptr;
  const toml::node* axes_node = root.get("axes");
  const toml::node* ff_node = root.get("feedforward");
  if (!axes_node) {
    if (ff_node)
      throw ConfigError(
          fmt::format("{}: [[feedforward]] is an entry of a multi-axis Cff: it "
                      "needs [[axes]] (a one-axis stage is [basis])",
                      toml_where(source, ff_node->source())));
    return;  // [plant] entries without axes: refused by [plant]'s reader
  }
  MimoConfig& m = *c.mimo;
  const toml::array* axes = array_of_tables(axes_node, source, "[[axes]]");
  if (axes->size() > kMaxAxes)
    throw ConfigError(fmt::format("{}: [[axes]]: {} axes, more than {} (a stage has 1..{} axes)",
                                  toml_where(source, (*axes)[kMaxAxes].source()), axes->size(),
                                  kMaxAxes, kMaxAxes));
  for (const auto& [section, key, instead] :
       {std::tuple{"basis", "functions", "per [[feedforward]] entry (functions)"},
        {"basis", "denominator", "per [[feedforward]] entry (and only with one axis)"},
        {"plant", "theta0", "per [[feedforward]] entry (theta0)"},
        {"tuning", "theta_init", "per [[feedforward]] entry (theta_init)"},
        {"tuning", "weighting", "no W yet (the unweighted stacked solve)"},
        {"limits", "lower", "per [[feedforward]] entry (lower)"},
        {"limits", "upper", "per [[feedforward]] entry (upper)"},
        {"limits", "min_step", "per [[feedforward]] entry (min_step)"},
        {"limits", "sign", "per [[feedforward]] entry (sign)"}})
    refuse_one_axis_key(root, source, section, key, instead);

  for (std::size_t i = 0; i < axes->size(); ++i) {
    TomlSection s =
        TomlSection::element(*(*axes)[i].as_table(), fmt::format("[[axes]] #{}", i + 1), source);
    m.axes.push_back(read_axis(s, c, m.axes));
  }
  if (!ff_node)
    throw ConfigError(
        fmt::format("{}: a multi-axis stage needs [[feedforward]] entries {{drive, "
                    "reference, functions, theta0, theta_init}}",
                    toml_where(source, axes_node->source())));
  const toml::array* ff = array_of_tables(ff_node, source, "[[feedforward]]");
  for (const toml::node& item : *ff) {
    TomlSection s = TomlSection::element(*item.as_table(), "[[feedforward]]", source);
    FeedforwardConfig f = read_feedforward(s, c, m, m.feedforward);
    m.feedforward.push_back(std::move(f));
  }
  if (m.custom_plant) {
    const toml::array* entries = array_of_tables(entries_node, source, "[[plant.entries]]");
    for (const toml::node& item : *entries) {
      TomlSection s = TomlSection::element(*item.as_table(), "[[plant.entries]]", source);
      m.plant.push_back(read_plant_entry(s, m, m.plant));
    }
    check_stage_shape(m, source, *entries_node);
  } else if (entries_node) {
    throw ConfigError(
        fmt::format("{}: [[plant.entries]]: only with [plant] form = \"custom\" "
                    "(exact: the stage is Cff(theta0)^-1)",
                    toml_where(source, entries_node->source())));
  }
  // The method: an instrument defined for several axes.
  if (m.size() > 1) {
    const Method method = c.estimator.method;
    if (!(method == Method::kLeastSquares || method == Method::kMethod1 ||
          method == Method::kMethod2 || method == Method::kProposed || method == Method::kOptimal))
      throw ConfigError(
          fmt::format("{}: [tuning] method: '{}' is not defined for a multi-axis "
                      "stage (ls, m1, m2, prop, opt are)",
                      source, method_name(method)));
  }
  // The stage and the tuned structure, built once here so that a file that cannot make them is
  // refused at load.
  try {
    if (m.size() > 1) mimo_cff(m);
    if (m.size() > 1 && m.tuned_entries().empty())
      throw ConfigError("[tuning] coupling = false leaves no [[feedforward]] entry to tune");
    if (m.size() > 1 && !m.custom_plant) mimo_true_plant(m);
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", toml_where(source, ff_node->source()), e.what()));
  }
}

}  // namespace ffrig

namespace ffrig {
namespace {

using Json = nlohmann::json;

Json vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

Json functions_json(const std::vector<BasisFunction>& fns) {
  Json out = Json::array();
  for (const BasisFunction& f : fns)
    out.push_back({{"name", f.name}, {"coefficients", f.psi.coefficients()}, {"unit", f.unit}});
  return out;
}

}  // namespace

nlohmann::json mimo_config_values(const MimoConfig& m) {
  Json out = Json::object();
  Json& axes = out["axes"] = Json::array();
  for (const AxisConfig& a : m.axes)
    axes.push_back({{"name", a.name},
                    {"feedback_num", a.feedback.num().coefficients()},
                    {"feedback_den", a.feedback.den().coefficients()},
                    {"lambda", a.lambda},
                    {"start_time", a.reference.start_time},
                    {"dwell", a.reference.dwell},
                    {"moves", a.reference.moves},
                    {"initial_position", a.reference.initial_position},
                    {"v_max", a.reference.v_max},
                    {"a_max", a.reference.a_max},
                    {"j_max", a.reference.j_max}});
  Json& ff = out["feedforward"] = Json::array();
  for (const FeedforwardConfig& f : m.feedforward) {
    Json e = {{"drive", m.axes[f.drive].name},
              {"reference", m.axes[f.reference].name},
              {"functions", functions_json(f.basis.functions())},
              {"theta_init", vec(f.theta_init)}};
    if (f.basis.rational()) e["denominator"] = functions_json(f.basis.denominator());
    if (f.theta0.size()) e["theta0"] = vec(f.theta0);
    if (f.lower.size()) e["lower"] = vec(f.lower);
    if (f.upper.size()) e["upper"] = vec(f.upper);
    if (f.min_step.size()) e["min_step"] = vec(f.min_step);
    if (!f.sign.empty()) {
      Json s = Json::array();
      for (SignConstraint c : f.sign) s.push_back(sign_name(c));
      e["sign"] = s;
    }
    ff.push_back(std::move(e));
  }
  if (m.custom_plant) {
    Json& p = out["plant_entries"] = Json::array();
    for (const PlantEntryConfig& e : m.plant)
      p.push_back({{"output", m.axes[e.output].name},
                   {"input", m.axes[e.input].name},
                   {"num", e.tf.num().coefficients()},
                   {"den", e.tf.den().coefficients()}});
  }
  return out;
}

std::string mimo_config_reference() {
  const RigConfig d = paper_setup();
  const auto shown = [](const Json& j) { return j.dump(); };
  const std::string fb_num = shown(d.feedback.num().coefficients());
  const std::string fb_den = shown(d.feedback.den().coefficients());
  std::string out = config_reference_section(
      "[axes]",
      "a multi-axis stage (1..8 axes, each its own drive u and encoder y; docs/multi-axis.md): "
      "one [[axes]] table per axis, in order. Its keys' defaults are the one-axis sections' "
      "values (the table's default column: config/paper.toml's). With [[axes]], theta0, "
      "theta_init and the bounds, signs and floors of [limits] are each [[feedforward]] entry's, "
      "and [basis] is not used",
      {{"name", "string", "(none)", "", "required: the axis's name (1..16 letters, digits, '_')"},
       {"feedback_num", "array of numbers", fb_num, "",
        "its Cfb's numerator in q^-1 (default: [feedback] num); strictly proper"},
       {"feedback_den", "array of numbers", fb_den, "",
        "its Cfb's denominator in q^-1 (default: [feedback] den)"},
       {"lambda", "number", shown(d.noise.lambda), "m",
        "standard deviation of its eps (default: [noise] lambda); [noise] model applies to all"},
       {"start_time", "number", shown(d.reference.start_time), "s", "its moves' start"},
       {"dwell", "number", shown(d.reference.dwell), "s", "rest between its moves"},
       {"moves", "array of numbers", shown(d.reference.moves), "m", "its moves, in order"},
       {"initial_position", "number", shown(d.reference.initial_position), "m",
        "its position before the first move"},
       {"v_max", "number", shown(d.reference.v_max), "m/s", "its velocity limit"},
       {"a_max", "number", shown(d.reference.a_max), "m/s^2", "its acceleration limit"},
       {"j_max", "number", shown(d.reference.j_max), "m/s^3", "its jerk limit"}});
  out += config_reference_section(
      "[feedforward]",
      "the entries of Cff(theta) (n x n): one [[feedforward]] table per entry that exists (the "
      "diagonal ones and the coupling ones wanted; the others are 0). theta stacks the entries' "
      "parameters in the file's order, named \"<function>[<drive>,<reference>]\"",
      {{"drive", "string: an axis name", "(none)", "",
        "required: the axis whose u the entry feeds (Cff's row)"},
       {"reference", "string: an axis name", "(none)", "",
        "required: the axis whose r it reads (Cff's column); drive != reference: a coupling entry"},
       {"functions", "array of tables {name, difference = n | coefficients = [...], unit}",
        "(none)", "", "required: the entry's basis functions, as [basis] functions"},
       {"denominator", "array of tables {name, difference = n | coefficients = [...], unit}",
        "(none)", "",
        "a rational entry B/A, as [basis] denominator (theta of the entry = [theta_b; theta_a])"},
       {"theta0", "array of numbers", "(none)", "units of theta_i",
        "the true parameters (required with [plant] form = \"exact\": P = Cff(theta0)^-1 of every "
        "entry)"},
       {"theta_init", "array of numbers", "(none)", "units of theta_i",
        "required: theta^0 of the entry"},
       {"lower", "array of numbers", "(none)", "units of theta_i",
        "exclusive lower bounds (absent: none)"},
       {"upper", "array of numbers", "(none)", "units of theta_i",
        "exclusive upper bounds (absent: none)"},
       {"min_step", "array of numbers", "(none)", "units of theta_i",
        "the step floor at and near 0 ([limits] max_relative_step and interval_steps apply to "
        "every entry)"},
       {"sign", "array of strings: any | positive | negative", "(none)", "", "per parameter"}});
  out += config_reference_section(
      "[plant.entries]",
      "[plant] form = \"custom\" of a multi-axis stage: one [[plant.entries]] table per non-zero "
      "entry of P (every axis's row and column need one)",
      {{"output", "string: an axis name", "(none)", "",
        "required: the encoder y the entry reaches (P's row)"},
       {"input", "string: an axis name", "(none)", "",
        "required: the drive u it comes from (P's column)"},
       {"num", "array of numbers", "(none)", "", "required: P_(output, input)'s numerator in q^-1"},
       {"den", "array of numbers", "(none)", "",
        "required: P_(output, input)'s denominator in q^-1"}});
  return out;
}

}  // namespace ffrig
