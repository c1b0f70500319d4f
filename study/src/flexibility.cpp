#include "ffrig/study/flexibility.hpp"

#include <fmt/format.h>

#include <memory>

#include "ffrig/errors.hpp"
#include "ffrig/reference_evaluation.hpp"
#include "ffrig/session.hpp"

namespace ffrig::study {

namespace {

// Noise of the frozen tasks on evaluation reference b (1-based) after j training tasks: streams
// no training task uses (training tasks are 0, 1, ...).
std::int64_t evaluation_task(std::size_t b, int j) {
  return (std::int64_t{1} << 32) + static_cast<std::int64_t>(b) * (std::int64_t{1} << 20) + j;
}

// Sums over the realizations, per reference and number of training tasks.
class Accumulator {
 public:
  Accumulator(std::size_t references, int tasks)
      : tasks_(tasks), sums_(references * static_cast<std::size_t>(tasks + 1)) {}
  void add(std::size_t reference, int j, const FrozenTaskError& e) {
    Sum& s = sums_[reference * static_cast<std::size_t>(tasks_ + 1) + static_cast<std::size_t>(j)];
    s.rms += e.with_noise.rms;
    s.max_abs += e.with_noise.max_abs;
    s.rms_ref += e.reference_induced.rms;
    s.max_abs_ref += e.reference_induced.max_abs;
  }
  void emit(const std::string& method, const std::vector<std::string>& names, double count,
            std::vector<FlexibilityRow>& out) const {
    for (std::size_t b = 0; b < names.size(); ++b)
      for (int j = 0; j <= tasks_; ++j) {
        const Sum& s =
            sums_[b * static_cast<std::size_t>(tasks_ + 1) + static_cast<std::size_t>(j)];
        out.push_back({method, names[b], j, s.rms / count, s.max_abs / count, s.rms_ref / count,
                       s.max_abs_ref / count});
      }
  }

 private:
  struct Sum {
    double rms = 0, max_abs = 0, rms_ref = 0, max_abs_ref = 0;
  };
  int tasks_;
  std::vector<Sum> sums_;
};

Eigen::VectorXd as_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

std::vector<std::string> ilc_model_labels(double mass_error) {
  const double pct = 100.0 * mass_error;
  return {"", fmt::format("_m+{:g}", pct), fmt::format("_m-{:g}", pct)};
}

std::vector<FlexibilityRow> run_flexibility(const RigConfig& rig,
                                            const std::vector<NamedReference>& others,
                                            const FlexibilitySettings& settings) {
  validate(rig);
  if (settings.tasks < 1) throw ConfigError("flexibility: at least one training task");
  if (settings.realizations < 1) throw ConfigError("flexibility: at least one realization");
  if (!(settings.mass_error > 0.0 && settings.mass_error < 1.0))
    throw ConfigError(
        fmt::format("flexibility: mass_error must be in (0, 1), got {}", settings.mass_error));
  if (rig.samples > kMaxNormOptimalSamples)
    throw ConfigError(fmt::format(
        "flexibility: N = {} samples; norm-optimal ILC's dense N x N matrices take at most {} "
        "(give fewer samples per task)",
        rig.samples, kMaxNormOptimalSamples));
  // Evaluators: [0] is A, the training reference itself.
  std::vector<std::unique_ptr<ReferenceEvaluator>> eval;
  std::vector<std::string> names = {"A"};
  eval.push_back(std::make_unique<ReferenceEvaluator>(rig, rig.reference));
  for (const NamedReference& r : others) {
    try {
      eval.push_back(std::make_unique<ReferenceEvaluator>(rig, r.reference));
    } catch (const ConfigError& e) {
      throw ConfigError(fmt::format("flexibility: reference {}: {}", r.name, e.what()));
    }
    names.push_back(r.name);
  }
  const std::size_t nref = eval.size();
  const int tasks = settings.tasks;
  const std::uint64_t m = settings.realizations;
  const auto count = static_cast<double>(m);
  std::vector<FlexibilityRow> rows;

  // What theta^j does on every reference; on A with the noise of training task j.
  auto evaluate_theta = [&](Accumulator& acc, const Eigen::VectorXd& theta, std::uint64_t l,
                            int j) {
    acc.add(0, j, eval[0]->evaluate(theta, l, j));
    for (std::size_t b = 1; b < nref; ++b)
      acc.add(b, j, eval[b]->evaluate(theta, l, evaluation_task(b, j)));
  };

  // The data-driven tuners: the in-process session, task after task.
  for (Method method : settings.methods) {
    RigConfig c = rig;
    c.estimator.method = method;
    Accumulator acc(nref, tasks);
    for (std::uint64_t l = 0; l < m; ++l) {
      InProcessSession session(c, l);
      for (int j = 0; j < tasks; ++j) {
        const TaskOutcome t = session.run_next_task();
        evaluate_theta(acc, t.theta, l, j);
      }
      evaluate_theta(acc, session.theta(), l, tasks);
    }
    acc.emit(method_name(method), names, count, rows);
  }

  // The ILC baselines' models of S P: true, masses (1 + d) and (1 - d) times the true ones.
  const TransferFunction plant = true_plant(rig);
  const std::vector<std::string> labels = ilc_model_labels(settings.mass_error);
  const double mass_factor[3] = {1.0, 1.0 + settings.mass_error, 1.0 - settings.mass_error};
  std::vector<std::vector<double>> models;
  for (double mass : mass_factor)
    models.push_back(impulse_response(
        process_sensitivity(TransferFunction(plant.num() * (1.0 / mass), plant.den()),
                            rig.feedback),
        rig.samples));
  const Eigen::MatrixXd phi = basis_regressor(rig.basis, eval[0]->reference());
  const auto n = static_cast<Eigen::Index>(rig.samples);
  std::vector<double> unforced;

  // Norm-optimal ILC: f^0 = Cff(theta_init) r_A, the other methods' start; the realizations are
  // the columns of one update.
  for (std::size_t model = 0; model < models.size(); ++model) {
    NormOptimalIlc ilc(models[model], settings.weights);
    Eigen::MatrixXd f = (phi * rig.theta_init).replicate(1, static_cast<Eigen::Index>(m));
    Eigen::MatrixXd e(n, static_cast<Eigen::Index>(m));
    Accumulator acc(nref, tasks);
    for (int j = 0; j <= tasks; ++j) {
      for (std::uint64_t l = 0; l < m; ++l) {
        const auto col = static_cast<Eigen::Index>(l);
        const Eigen::VectorXd fl = f.col(col);
        acc.add(0, j, eval[0]->evaluate_signal(fl, l, j));
        for (std::size_t b = 1; b < nref; ++b)
          acc.add(b, j, eval[b]->evaluate_signal(fl, l, evaluation_task(b, j)));
        if (j < tasks) {
          eval[0]->unforced_error(l, j, unforced);
          e.col(col) = as_vector(unforced) - as_vector(eval[0]->process_sensitivity_times(fl));
        }
      }
      if (j < tasks) f = ilc.next(f, e);
    }
    acc.emit("ilc_no" + labels[model], names, count, rows);
  }

  // ILC with basis functions: theta^{j+1} = theta^j + K_model e^j, from theta_init.
  std::vector<double> task_e;
  for (std::size_t model = 0; model < models.size(); ++model) {
    BasisFunctionIlc ilc(models[model], phi);
    Accumulator acc(nref, tasks);
    for (std::uint64_t l = 0; l < m; ++l) {
      Eigen::VectorXd theta = rig.theta_init;
      for (int j = 0; j <= tasks; ++j) {
        evaluate_theta(acc, theta, l, j);
        if (j == tasks) break;
        eval[0]->task_error(theta, l, j, task_e);
        theta = ilc.next(theta, as_vector(task_e));
      }
    }
    acc.emit("ilc_bf" + labels[model], names, count, rows);
  }
  return rows;
}

}  // namespace ffrig::study
