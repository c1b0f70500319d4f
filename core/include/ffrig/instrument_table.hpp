// The table of instruments: every instrument ffrig compares is one row here (name, what it
// needs, how z is formed) and one small function that forms z. Everything else -- the names the
// config and the programs accept, their help, the valid-names message, the checks of a request,
// the theory's applicability, the study's default method list, `--list-methods` -- is read from
// this table (docs/developing.md, "A new instrument").
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ffrig/instruments.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig {

/// The rows of the product table, in table order: the enumerator is the row's index.
enum class Method {
  kLeastSquares,  ///< `ls`: z = phi^j (biased under noise)
  kMethod1,       ///< `m1`: z = Psi r (Boeren & Oomen 2013)
  kMethod2,       ///< `m2`: z = phi of a second task with the same Cff (van der Meulen 2008)
  kProposed,      ///< `prop`: z = Psi (Cfb + Cff^j + Cff^Delta)^-1 r, bootstrapped (Sect. V-B)
  kOptimal,       ///< `opt`: z = phi_r^j, noise-free; needs the true plant (benchmark)
};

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

struct Instrument {
  const char* name;       ///< what configs and command lines call it
  const char* z;          ///< how z is formed, for help texts ("Psi r")
  const char* summary;    ///< one line for help texts
  int tasks;              ///< tasks of data one update consumes (the second must share theta and r)
  bool needs_true_plant;  ///< a benchmark no real lab can run (LoopModel::true_plant)
  /// z depends on theta^Delta: (4) is solved again with z formed at theta^j + theta^Delta until
  /// theta^Delta settles (Sect. V-B).
  bool bootstrapped;
  /// Table I's asymptotic covariance applies (theory.hpp): z is uncorrelated with the noise.
  /// Not for `ls`, whose estimate is biased.
  bool has_theory;
  InstrumentFunction form;
};

/// The product table, indexed by Method.
const std::vector<Instrument>& instrument_table();
const Instrument& instrument(Method method);
/// The Method of a product-table row.
Method method_of(const Instrument& instrument);

/// "ls", "m1", "m2", "prop", "opt".
const char* method_name(Method method);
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
