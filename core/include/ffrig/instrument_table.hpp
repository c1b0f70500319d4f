// The table of instruments: every instrument ffrig compares is one row here (name, what it
// needs, how z is formed, how Table I forms its covariance, its title and colour in figures)
// and one small function that forms z. Everything else -- the names the config and the
// programs accept, their help, the valid-names message, the checks of a request, the theory,
// the study's default method list, `--list-methods`, every figure's titles, legends and
// colours -- is read from this table (docs/developing.md, "A new instrument").
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "ffrig/instruments.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig {

/// An instrument: a handle on its row of the table (the row's index). The named constants are
/// the product rows the code refers to by name (the study's notes on `m2`, the fast path's
/// kernels); any other row, say a sixth instrument, needs none: parse_method, all_methods and
/// the table give its Method.
class Method {
 public:
  constexpr explicit Method(std::size_t row) : row_(static_cast<std::uint16_t>(row)) {}
  static const Method kLeastSquares;  ///< `ls`: z = phi^j (biased under noise)
  static const Method kMethod1;       ///< `m1`: z = Psi r (Boeren & Oomen 2013)
  static const Method kMethod2;       ///< `m2`: z = phi of a second task with the same Cff (2008)
  static const Method kProposed;  ///< `prop`: z = Psi (Cfb + Cff^j + Cff^Delta)^-1 r (Sect. V-B)
  static const Method kOptimal;   ///< `opt`: z = phi_r^j, noise-free; needs the true plant
  /// The index of the row in instrument_table().
  constexpr std::size_t row() const { return row_; }
  friend constexpr bool operator==(Method a, Method b) { return a.row_ == b.row_; }
  friend constexpr bool operator!=(Method a, Method b) { return a.row_ != b.row_; }
  // Table order, so a Method can key an ordered map (the study's per-method results).
  friend constexpr bool operator<(Method a, Method b) { return a.row_ < b.row_; }

 private:
  std::uint16_t row_;
};
// The product rows' places in instrument_table() (checked when the table is built).
inline constexpr Method Method::kLeastSquares{0};
inline constexpr Method Method::kMethod1{1};
inline constexpr Method Method::kMethod2{2};
inline constexpr Method Method::kProposed{3};
inline constexpr Method Method::kOptimal{4};

/// What an instrument's function may use to form z (n samples x n_theta columns).
struct InstrumentInputs {
  const LoopModel& model;
  const TaskData& task;
  const TaskData* second;            ///< the second task for instruments with tasks == 2, else null
  const Eigen::MatrixXd& regressor;  ///< L phi^j, the regressor of the solve (L: the prefilter)
  /// Where the instrument is formed: theta^j, and for a bootstrapped instrument then
  /// theta^j + theta^Delta of the previous solve.
  const Eigen::VectorXd& theta;
};

/// Forms the instrument z (before the extra lags of EstimatorConfig::instrument_lags).
using InstrumentFunction = Eigen::MatrixXd (*)(const InstrumentInputs& in);

/// What Table I (theory.hpp) may use to form an instrument's noise-free limit.
struct TheoryInputs {
  const LoopModel& model;  ///< with the true plant
  const std::vector<double>& r;
  /// phi_r = Psi S P r: the regressor without noise (the same for every theta^j).
  const Eigen::MatrixXd& phi_r;
  const Eigen::VectorXd& theta_task;  ///< theta^j the task ran with
  /// Where the instrument is formed (theta^j + theta^Delta once a bootstrap has settled).
  const Eigen::VectorXd& theta_instrument;
};
/// z without noise (n samples x n_theta columns, before extra lags).
using TheoryFunction = Eigen::MatrixXd (*)(const TheoryInputs& in);

/// How Table I's asymptotic covariance of an instrument is formed.
struct InstrumentTheory {
  /// z's noise-free limit; null: Table I does not apply (`ls`: its estimate is biased, z is
  /// correlated with the noise).
  TheoryFunction z = nullptr;
  /// z carries the noise of a second task through Psi (Cfb + Cff^j)^-1 (`m2`): the covariance
  /// of that noise is added.
  bool second_task_noise = false;
};

struct Instrument {
  const char* name;       ///< what configs and command lines call it
  const char* z;          ///< how z is formed, for help texts ("Psi r")
  const char* summary;    ///< one line for help texts
  int tasks;              ///< tasks of data one update consumes (the second must share theta and r)
  bool needs_true_plant;  ///< a benchmark no real lab can run (LoopModel::true_plant)
  /// z depends on theta^Delta: (4) is solved again with z formed at theta^j + theta^Delta until
  /// theta^Delta settles (Sect. V-B).
  bool bootstrapped;
  InstrumentFunction form;
  InstrumentTheory theory;  ///< how theory.hpp forms its asymptotic covariance
  /// What every figure calls it (panel titles, legends: "proposed: z_p"); a registered row
  /// without one is titled by its name.
  const char* title = nullptr;
  /// Its colour in every figure, "#rrggbb"; a registered row without one gets a colour no
  /// product row has (instrument_colour).
  const char* colour = nullptr;

  /// Table I's asymptotic covariance applies (theory.hpp): z is uncorrelated with the noise.
  bool has_theory() const { return theory.z != nullptr; }
};

/// The table: the product rows (core/src/instrument_table.cpp), then any added by an
/// InstrumentRegistration; indexed by Method::row().
const std::deque<Instrument>& instrument_table();
/// @throws ConfigError for a Method with no row.
const Instrument& instrument(Method method);

/// A row added to the table for this object's lifetime: an instrument a program (or a test)
/// brings without editing core. Everything that reads the table sees it: its name is accepted
/// by parse_method, listed by method_names and method_listing, run by the study's default
/// list, the reference estimator and the fast path. Registrations end in the reverse order of
/// their start. Not thread-safe: register before other threads read the table.
class InstrumentRegistration {
 public:
  /// @throws ConfigError for a name already in the table, an empty name, no function, or
  ///         tasks not 1 or 2.
  explicit InstrumentRegistration(const Instrument& row);
  /// The row's Method while the registration lasts.
  Method method() const { return method_; }
  /// Removes the row, if it is still the last one of the table.
  ~InstrumentRegistration();
  InstrumentRegistration(const InstrumentRegistration&) = delete;
  InstrumentRegistration& operator=(const InstrumentRegistration&) = delete;

 private:
  Method method_;
};

/// "ls", "m1", "m2", "prop", "opt".
const char* method_name(Method method);
/// The row's title for figures ("proposed: z_p"), its name if it gives none.
std::string instrument_title(Method method);
/// The row's colour for figures, "#rrggbb" (see Instrument::colour).
std::string instrument_colour(Method method);
/// @throws ConfigError naming the valid methods.
Method parse_method(const std::string& name);
/// Tasks of data one update consumes (2 for `m2`, else 1).
int tasks_per_update(Method method);
/// Every name of the table joined by `separator`, in table order ("ls, m1, m2, prop, opt").
std::string method_names(const char* separator = ", ");
/// Every method of the table, in table order (the study's default list).
std::vector<Method> all_methods();
/// One line per instrument: "name tasks true_plant bootstrapped theory z summary", tab-separated,
/// with a header line; what `ffrig-session --list-methods` prints for launchers and people.
std::string method_listing();

}  // namespace ffrig
