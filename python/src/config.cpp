// ffrig.Config: the rig's TOML config, read by the programs' own readers (strict: unknown keys
// are errors naming the file or "<dict>", the section and the key). Built from a file, from TOML
// text or from a dict with the file's structure ({"tuning": {"method": "m1"}}); every key is
// optional (absent keys keep the paper's values), so Config.from_dict({}) is the paper's setup.
// A Config does not change; updated() returns a new one with some keys replaced.
#include <pybind11/stl.h>

#include <sstream>

#include "bindings.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/config_keys.hpp"
#include "ffrig/config_overrides.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/regular_file.hpp"
#include "ffrig/rig/process_keys.hpp"
#include "ffrig/toml_section.hpp"

namespace ffrig::python {
namespace {

toml::table table_from_dict(const py::dict& d, const std::string& where);

// Appends each converted element to an array (one sink type, so to_toml's recursion over
// nested lists instantiates it once).
struct ArraySink {
  toml::array& array;
  template <class T>
  void operator()(T&& x) {
    array.push_back(std::forward<T>(x));
  }
};

// A Python value as a TOML value, handed to `put` as its concrete type (toml++ inserts values,
// not nodes of unknown type). `where` names it in errors ("[tuning] theta_init").
template <class Put>
void to_toml(const py::handle& v0, const std::string& where, Put&& put) {
  py::object v = py::reinterpret_borrow<py::object>(v0);
  // NumPy arrays and scalars become lists and Python numbers.
  if (!py::isinstance<py::str>(v) && py::hasattr(v, "tolist")) v = v.attr("tolist")();
  if (py::isinstance<py::bool_>(v)) return put(v.cast<bool>());
  if (py::isinstance<py::int_>(v)) return put(v.cast<std::int64_t>());
  if (py::isinstance<py::float_>(v)) return put(v.cast<double>());
  if (py::isinstance<py::str>(v)) return put(v.cast<std::string>());
  if (py::isinstance<py::dict>(v)) return put(table_from_dict(v.cast<py::dict>(), where));
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    toml::array a;
    for (auto item : v) to_toml(item, where, ArraySink{a});
    return put(std::move(a));
  }
  throw ConfigError("<dict>: " + where + ": a " +
                    std::string(py::str(py::type::handle_of(v).attr("__name__"))) +
                    " is not a TOML value (bool, int, float, str, list or dict)");
}

toml::table table_from_dict(const py::dict& d, const std::string& where) {
  toml::table t;
  for (auto item : d) {
    if (!py::isinstance<py::str>(item.first))
      throw ConfigError("<dict>: " + where + ": keys must be strings");
    const std::string key = item.first.cast<std::string>();
    const std::string here = where.empty() ? "[" + key + "]" : where + " " + key;
    to_toml(item.second, here, [&](auto&& x) { t.insert_or_assign(key, std::move(x)); });
  }
  return t;
}

py::object from_toml(const toml::node& n) {
  if (const auto* t = n.as_table()) {
    py::dict d;
    for (const auto& [k, v] : *t) d[py::str(std::string(k.str()))] = from_toml(v);
    return std::move(d);
  }
  if (const auto* a = n.as_array()) {
    py::list l;
    for (const auto& v : *a) l.append(from_toml(v));
    return std::move(l);
  }
  if (const auto* b = n.as_boolean()) return py::bool_(b->get());
  if (const auto* i = n.as_integer()) return py::int_(i->get());
  if (const auto* f = n.as_floating_point()) return py::float_(f->get());
  if (const auto* s = n.as_string()) return py::str(s->get());
  // Dates and times (no ffrig key has one): as their TOML text.
  return n.visit([](const auto& x) {
    std::ostringstream os;
    os << x;
    return py::str(os.str());
  });
}

// `base` with the tables of `changes` merged in key by key, other values replaced.
void merge_into(toml::table& base, const toml::table& changes) {
  for (const auto& [k, v] : changes) {
    toml::table* sub = base[k].as_table();
    if (sub && v.is_table())
      merge_into(*sub, *v.as_table());
    else
      v.visit([&](const auto& x) { base.insert_or_assign(k, x); });
  }
}

// A JSON value as Python objects (doubles survive: nlohmann writes them to round-trip).
py::object from_json(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

// ffrig.config_keys(): the key tables (config_keys.hpp, then process_keys.hpp) as a list of dicts.
py::list config_keys() {
  py::list out;
  auto add = [&out](const char* section, const auto& key, const nlohmann::json& value) {
    py::dict d;
    d["section"] = section;
    d["key"] = key.name;
    d["type"] = key.type;
    d["unit"] = key.unit;
    d["meaning"] = key.meaning;
    d["default"] = from_json(value);
    out.append(d);
  };
  const RigConfig defaults = parse_rig_config("", "<defaults>");
  for (const ConfigSectionInfo& section : rig_config_sections())
    for (const ConfigKeyInfo& key : section.keys) add(section.name, key, key.value(defaults));
  const rig::ProcessSettings process_defaults;
  for (const rig::ProcessSectionInfo& section : rig::process_sections())
    for (const rig::ProcessKeyInfo& key : section.keys)
      if (key.type) add(section.name, key, key.value(process_defaults));  // not a removed key
  return out;
}

}  // namespace

std::string toml_text(const toml::table& t) {
  std::ostringstream os;
  os << t;  // doubles in 17 significant digits: they read back exactly
  return os.str();
}

ConfigPtr load_config_file(const std::string& path) {
  auto c = std::make_shared<Config>();
  const rig::LoadedConfig loaded = rig::load_config(path);  // as the programs read it
  c->table = parse_toml_file(path);
  c->source = path;
  c->rig = loaded.rig;
  c->process = loaded.process;
  return c;
}

ConfigPtr load_config_with_overrides(const std::string& path,
                                     const std::vector<std::string>& overrides) {
  // ffrig-study's reading: the file's text if nothing is overridden, else the changed table.
  if (overrides.empty()) {
    ConfigPtr c = load_config_file(path);
    c->study_text = read_regular_file(path, kMaxConfigBytes);
    return c;
  }
  toml::table table = load_toml_with_overrides(path, overrides);
  std::string text = to_toml_text(table);
  ConfigPtr c = config_from_table(std::move(table), path);
  c->study_text = std::move(text);
  return c;
}

ConfigPtr config_from_table(toml::table table, const std::string& source) {
  auto c = std::make_shared<Config>();
  c->rig = rig_config_from_toml(table, source);
  c->process = rig::parse_process_settings(toml_text(table), source);
  c->table = std::move(table);
  c->source = source;
  return c;
}

ConfigPtr config_or_default(const py::object& config) {
  if (config.is_none()) return load_config_file(module_data_dir() + "/paper.toml");
  if (py::isinstance<py::dict>(config))
    return config_from_table(table_from_dict(config.cast<py::dict>(), ""), "<dict>");
  if (py::isinstance<py::str>(config) || py::hasattr(config, "__fspath__"))
    return load_config_file(py::str(config).cast<std::string>());
  return config.cast<ConfigPtr>();
}

void bind_config(py::module_& m) {
  m.def("data_dir", &module_data_dir,
        "The folder of the shipped data (paper.toml): $FFRIG_DATA_DIR, else share/ffrig "
        "relative to the module's file.");
  m.def("config_keys", &config_keys,
        "Every key of the core sections ([rig] to [limits]): dicts of section, key, type, unit, "
        "meaning and default (the value without the key), from the loader's own key table.");
  m.def(
      "default_config_path", [] { return module_data_dir() + "/paper.toml"; },
      "The shipped default config, the paper's setup.");

  py::class_<Config, ConfigPtr>(m, "Config",
                                "The rig's configuration (one TOML file; config/paper.toml is the "
                                "annotated default). Immutable: updated() gives a changed copy.")
      .def_static(
          "load",
          [](const py::object& path, const py::object& overrides) {
            if (overrides.is_none()) return config_or_default(path);
            const std::string file = path.is_none() ? module_data_dir() + "/paper.toml"
                                                    : py::str(path).cast<std::string>();
            return load_config_with_overrides(file, overrides.cast<std::vector<std::string>>());
          },
          py::arg("path") = py::none(), py::arg("overrides") = py::none(),
          "Reads a TOML config file (default: the shipped paper.toml) as the programs do. "
          "overrides: ['section.key=value', ...] applied as ffrig-study's --set applies them "
          "(values in TOML: strings in quotes); run_study then records the config as "
          "ffrig-study does, so its files equal the program's byte for byte.")
      .def_static(
          "from_toml",
          [](const std::string& text, const std::string& source) {
            return config_from_table(parse_toml_text(text, source), source);
          },
          py::arg("text"), py::arg("source") = "<string>", "A config from TOML text.")
      .def_static(
          "from_dict",
          [](const py::dict& d) { return config_from_table(table_from_dict(d, ""), "<dict>"); },
          py::arg("d"),
          "A config from a dict with the TOML file's structure, e.g. {'rig': {'samples': 3000}, "
          "'tuning': {'method': 'm1'}}. Absent keys keep the paper's values.")
      .def(
          "updated",
          [](const Config& c, const py::dict& changes) {
            toml::table t = c.table;
            merge_into(t, table_from_dict(changes, ""));
            return config_from_table(std::move(t),
                                     c.source == "<dict>" ? c.source : c.source + " (updated)");
          },
          py::arg("changes"),
          "A new Config with the keys of `changes` (same structure as from_dict) replaced.")
      .def(
          "to_dict", [](const Config& c) { return from_toml(c.table); },
          "The TOML table as a dict (what from_dict takes).")
      .def_property_readonly(
          "toml", [](const Config& c) { return toml_text(c.table); },
          "The config as TOML text (exact: doubles in 17 digits).")
      .def_property_readonly(
          "values",
          [](const Config& c) {
            nlohmann::json j = rig_config_values(c.rig);
            j.update(rig::process_values(c.process));
            return from_json(j);
          },
          "Every key's value in effect, defaults included, as {section: {key: value}} (the "
          "loaders' key tables; what ffrig-config --json prints for them).")
      .def_readonly("source", &Config::source, "The file it was read from, or '<dict>'.")
      .def_property_readonly(
          "Ts", [](const Config& c) { return c.rig.Ts; }, "[s] sample time")
      .def_property_readonly(
          "samples", [](const Config& c) { return c.rig.samples; }, "N, samples per task")
      .def_property_readonly(
          "seed", [](const Config& c) { return c.rig.seed; }, "noise seed")
      .def_property_readonly(
          "tasks", [](const Config& c) { return c.rig.tasks; }, "tasks in a session")
      .def_property_readonly(
          "method",
          [](const Config& c) { return std::string(method_name(c.rig.estimator.method)); },
          "[tuning] method")
      .def_property_readonly(
          "theta0", [](const Config& c) { return copy_array(c.rig.theta0); },
          "true parameters [kg, kg s^2]")
      .def_property_readonly(
          "theta_init", [](const Config& c) { return copy_array(c.rig.theta_init); },
          "theta^0 of a session")
      .def_property_readonly(
          "names", [](const Config& c) { return c.rig.basis.names(); },
          "the basis functions' names (theta_<name>)")
      .def_property_readonly(
          "units", [](const Config& c) { return c.rig.basis.units(); },
          "theta's unit per basis function (the config's unit, else from psi)")
      .def_property_readonly(
          "noise_lambda", [](const Config& c) { return c.rig.noise.lambda; },
          "[m] standard deviation of eps")
      .def_property_readonly(
          "basis", [](const Config& c) { return c.rig.basis; }, "the basis Psi")
      .def_property_readonly(
          "feedback", [](const Config& c) { return c.rig.feedback; }, "Cfb")
      .def_property_readonly(
          "true_plant", [](const Config& c) { return true_plant(c.rig); },
          "the P the plant emulator runs")
      .def_property_readonly(
          "prefilter", [](const Config& c) { return c.rig.estimator.prefilter; },
          "the estimator's prefilter L")
      .def("__repr__", [](const Config& c) {
        return "<ffrig.Config " + c.source + ": method " + method_name(c.rig.estimator.method) +
               ", " + std::to_string(c.rig.samples) + " samples, seed " +
               std::to_string(c.rig.seed) + ">";
      });
}

}  // namespace ffrig::python
