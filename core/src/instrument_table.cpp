#include "ffrig/instrument_table.hpp"

#include <fmt/format.h>

#include <iterator>
#include <stdexcept>
#include <utility>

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

// The noise-free limits of z for Table I (theory.hpp), one per instrument that has one.

// m1: Psi r holds no noise.
Eigen::MatrixXd method1_theory_z(const TheoryInputs& in) {
  return basis_applied(in.model.basis, in.r);
}

// m2 and opt: the noise-free regressor phi_r (m2's second-task noise is added by the theory).
Eigen::MatrixXd noise_free_regressor_z(const TheoryInputs& in) { return in.phi_r; }

// prop: Psi (Cfb + Cff(theta))^-1 r at the theta the instrument is formed at.
Eigen::MatrixXd proposed_theory_z(const TheoryInputs& in) {
  return basis_filtered(in.model.basis, inverse_loop_filter(in.model, in.theta_instrument), in.r);
}

// The product rows, in the order of the named Methods (instrument_table.hpp); a new instrument
// is one more row here and its function above. Colours: matplotlib's tab10 (gray, purple, olive,
// blue, cyan), as the figures have always drawn them.
std::deque<Instrument> product_rows() {
  std::deque<Instrument> rows = {
      {"ls",
       "phi^j",
       "least squares (biased under noise)",
       1,
       false,
       false,
       least_squares_z,
       {},
       "least squares",
       "#7f7f7f"},
      {"m1",
       "Psi r",
       "Method 1 (Boeren & Oomen 2013)",
       1,
       false,
       false,
       method1_z,
       {method1_theory_z, false},
       "Method 1: z = Psi r",
       "#9467bd"},
      {"m2",
       "Psi (Cfb + Cff^j)^-1 y of a second task",
       "Method 2 (van der Meulen 2008)",
       2,
       false,
       false,
       method2_z,
       {noise_free_regressor_z, true},
       "Method 2: 2nd task",
       "#bcbd22"},
      {"prop",
       "Psi (Cfb + Cff^j + Cff^Delta)^-1 r",
       "the proposed instrument (Sect. V-B)",
       1,
       false,
       true,
       proposed_z,
       {proposed_theory_z, false},
       "proposed: z_p",
       "#1f77b4"},
      {"opt",
       "Psi S P r",
       "the optimal instrument (noise-free; a benchmark)",
       1,
       true,
       false,
       optimal_z,
       {noise_free_regressor_z, false},
       "optimal: z_opt",
       "#17becf"},
  };
  // The named Methods must point at their rows.
  const std::pair<Method, const char*> named[] = {{Method::kLeastSquares, "ls"},
                                                  {Method::kMethod1, "m1"},
                                                  {Method::kMethod2, "m2"},
                                                  {Method::kProposed, "prop"},
                                                  {Method::kOptimal, "opt"}};
  for (const auto& [method, name] : named)
    if (method.row() >= rows.size() || std::string(rows[method.row()].name) != name)
      throw std::logic_error(
          fmt::format("instrument table: row {} is not '{}'", method.row(), name));
  return rows;
}

// The table itself: a deque, so that a registration never moves the rows others refer to.
std::deque<Instrument>& table() {
  static std::deque<Instrument> rows = product_rows();
  return rows;
}

}  // namespace

const std::deque<Instrument>& instrument_table() { return table(); }

const Instrument& instrument(Method method) {
  const auto& t = instrument_table();
  if (method.row() >= t.size())
    throw ConfigError(fmt::format("no instrument in row {} of the table (it has {} rows: {})",
                                  method.row(), t.size(), method_names()));
  return t[method.row()];
}

InstrumentRegistration::InstrumentRegistration(const Instrument& row) : method_(table().size()) {
  if (!row.name || !*row.name) throw ConfigError("instrument registration: the row has no name");
  for (const Instrument& i : table())
    if (std::string(i.name) == row.name)
      throw ConfigError(fmt::format("instrument '{}' is already in the table", row.name));
  if (!row.form)
    throw ConfigError(fmt::format("instrument '{}': no function forms its z", row.name));
  if (row.tasks != 1 && row.tasks != 2)
    throw ConfigError(
        fmt::format("instrument '{}': tasks must be 1 or 2, not {}", row.name, row.tasks));
  table().push_back(row);
}

namespace {
// For registered rows without a colour: the tab10 colours no product row uses (orange, green,
// red, brown, pink), then again.
constexpr const char* kSpareColours[] = {"#ff7f0e", "#2ca02c", "#d62728", "#8c564b", "#e377c2"};
constexpr std::size_t kProductRows = 5;
}  // namespace

std::string instrument_title(Method method) {
  const Instrument& row = instrument(method);
  return row.title ? row.title : row.name;
}

std::string instrument_colour(Method method) {
  const Instrument& row = instrument(method);
  if (row.colour) return row.colour;
  const std::size_t spare = method.row() < kProductRows ? 0 : method.row() - kProductRows;
  return kSpareColours[spare % std::size(kSpareColours)];
}

InstrumentRegistration::~InstrumentRegistration() {
  // Only the last row can go (registrations end in the reverse order of their start), so the
  // rows before it keep their Methods.
  if (method_.row() + 1 == table().size()) table().pop_back();
}

const char* method_name(Method method) {
  return method.row() < instrument_table().size() ? instrument_table()[method.row()].name : "?";
}

Method parse_method(const std::string& name) {
  const auto& t = instrument_table();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (name == t[i].name) return Method(i);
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
  for (std::size_t i = 0; i < instrument_table().size(); ++i) out.push_back(Method(i));
  return out;
}

std::string method_listing() {
  std::string s = "name\ttasks\ttrue_plant\tbootstrapped\ttheory\tz\tsummary\n";
  for (const Instrument& i : instrument_table())
    s += fmt::format("{}\t{}\t{}\t{}\t{}\t{}\t{}\n", i.name, i.tasks,
                     i.needs_true_plant ? "yes" : "no", i.bootstrapped ? "yes" : "no",
                     i.has_theory() ? "yes" : "no", i.z, i.summary);
  return s;
}

}  // namespace ffrig
