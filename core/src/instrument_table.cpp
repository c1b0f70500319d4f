#include "ffrig/instrument_table.hpp"

#include <fmt/format.h>

#include "ffrig/errors.hpp"

namespace ffrig {
namespace {

// One function per instrument: z from the task data, eq. (4) and Table I of the paper.

// ls: the regressor itself (what least squares amounts to).
Eigen::MatrixXd least_squares_z(const InstrumentInputs& in) { return in.regressor; }

// m1: the basis applied to the reference.
Eigen::MatrixXd method1_z(const InstrumentInputs& in) {
  return basis_applied(in.model.basis, in.task.r);
}

// m2: the regressor of the second task, Psi (Cfb + Cff^j)^-1 y2 (its noise is independent).
Eigen::MatrixXd method2_z(const InstrumentInputs& in) {
  return basis_filtered(in.model.basis, inverse_loop_filter(in.model, in.theta), in.second->y);
}

// prop: Psi (Cfb + Cff(theta))^-1 r, theta = theta^j + theta^Delta once bootstrapped.
Eigen::MatrixXd proposed_z(const InstrumentInputs& in) {
  return basis_filtered(in.model.basis, inverse_loop_filter(in.model, in.theta), in.task.r);
}

// opt: the noise-free regressor Psi S P r, from the true plant.
Eigen::MatrixXd optimal_z(const InstrumentInputs& in) {
  return basis_filtered(in.model.basis, process_sensitivity(in.model), in.task.r);
}

}  // namespace

const std::vector<Instrument>& instrument_table() {
  // In the order of Method.
  static const std::vector<Instrument> table = {
      {"ls", "phi^j", "least squares (biased under noise)", 1, false, false, false,
       least_squares_z},
      {"m1", "Psi r", "Method 1 (Boeren & Oomen 2013)", 1, false, false, true, method1_z},
      {"m2", "Psi (Cfb + Cff^j)^-1 y of a second task", "Method 2 (van der Meulen 2008)", 2, false,
       false, true, method2_z},
      {"prop", "Psi (Cfb + Cff^j + Cff^Delta)^-1 r", "the proposed instrument (Sect. V-B)", 1,
       false, true, true, proposed_z},
      {"opt", "Psi S P r", "the optimal instrument (noise-free; a benchmark)", 1, true, false, true,
       optimal_z},
  };
  return table;
}

const Instrument& instrument(Method method) {
  return instrument_table().at(static_cast<std::size_t>(method));
}

Method method_of(const Instrument& instrument) {
  const auto& t = instrument_table();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (&t[i] == &instrument) return static_cast<Method>(i);
  throw ConfigError(std::string("instrument '") + instrument.name +
                    "' is not in the product table");
}

const char* method_name(Method method) {
  const auto i = static_cast<std::size_t>(method);
  return i < instrument_table().size() ? instrument_table()[i].name : "?";
}

Method parse_method(const std::string& name) {
  const auto& t = instrument_table();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (name == t[i].name) return static_cast<Method>(i);
  throw ConfigError("unknown method '" + name + "' (valid: " + method_names() + ")");
}

int tasks_per_update(Method method) { return instrument(method).tasks; }

std::string method_names(const char* separator) {
  std::string s;
  for (const Instrument& i : instrument_table())
    s += (s.empty() ? "" : separator) + std::string(i.name);
  return s;
}

std::vector<Method> all_methods() {
  std::vector<Method> out;
  for (std::size_t i = 0; i < instrument_table().size(); ++i) out.push_back(static_cast<Method>(i));
  return out;
}

std::string method_listing() {
  std::string s = "name\ttasks\ttrue_plant\tbootstrapped\ttheory\tz\tsummary\n";
  for (const Instrument& i : instrument_table())
    s += fmt::format("{}\t{}\t{}\t{}\t{}\t{}\t{}\n", i.name, i.tasks,
                     i.needs_true_plant ? "yes" : "no", i.bootstrapped ? "yes" : "no",
                     i.has_theory ? "yes" : "no", i.z, i.summary);
  return s;
}

}  // namespace ffrig
