#include "ffrig/study/mimo_study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <future>
#include <limits>
#include <thread>
#include <tuple>

#include "ffrig/errors.hpp"
#include "ffrig/instrument_table.hpp"
#include "ffrig/mimo_estimator.hpp"

namespace ffrig::study {

std::vector<std::string> MimoStudySetup::names() const { return model.cff.names(model.axis_names); }

std::vector<std::string> MimoStudySetup::units() const {
  std::vector<std::string> out;
  for (const CffEntry& e : model.cff.entries())
    for (const std::string& u : e.basis.units()) out.push_back(u);
  return out;
}

void validate(const MimoStudySetup& s) {
  const std::size_t n = s.axes();
  const auto size = static_cast<Eigen::Index>(s.model.cff.size());
  if (n == 0) throw ConfigError("multi-axis study: no axes");
  if (s.theta0.size() != size || s.theta_init.size() != size)
    throw ConfigError(fmt::format(
        "multi-axis study: theta0 has {} and theta_init {} parameters, Cff's entries {}",
        s.theta0.size(), s.theta_init.size(), size));
  if (!s.model.true_plant || s.model.true_plant->size() != n * n)
    throw ConfigError(fmt::format("multi-axis study: the true stage must be {} x {}", n, n));
  if (s.reference.size() != n || s.samples() == 0)
    throw ConfigError(
        fmt::format("multi-axis study: {} references for {} axes", s.reference.size(), n));
  for (std::size_t a = 0; a < n; ++a)
    if (s.reference[a].size() != s.samples())
      throw ConfigError(fmt::format("multi-axis study: axis {}'s reference has {} samples, not {}",
                                    a, s.reference[a].size(), s.samples()));
  if (s.noise.lambda.size() != n)
    throw ConfigError(
        fmt::format("multi-axis study: {} noise levels for {} axes", s.noise.lambda.size(), n));
  if (!(s.Ts > 0.0)) throw ConfigError("multi-axis study: Ts must be > 0");
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One thread's loop and task buffers, reused over the realizations it runs.
class MimoWorker {
 public:
  MimoWorker(const MimoStudySetup& setup, const StudySettings& settings)
      : setup_(setup),
        settings_(settings),
        loop_(*setup.model.true_plant, setup.model, setup.noise, setup.reference, setup.seed,
              setup.extended_plant) {}

  // The rows of realization l, every method, in canonical order.
  void run(std::uint64_t l, std::vector<ThetaRow>& out) {
    const Eigen::VectorXd no_std = Eigen::VectorXd::Constant(setup_.theta0.size(), kNaN);
    for (Method method : settings_.methods) {
      EstimatorConfig est = setup_.estimator;
      est.method = method;
      const int per_update = tasks_per_update(method);
      ThetaRow row;
      row.method = method;
      row.realization = l;
      row.theta = setup_.theta_init;
      row.data_std = no_std;
      out.push_back(row);
      for (int k = 1; k <= settings_.iterations; ++k) {
        row.iteration = k;
        row.failed = false;
        const std::int64_t first = tasks_at(settings_, method, k - 1);
        const std::int64_t end = tasks_at(settings_, method, k);
        for (std::int64_t t = first; t < end; ++t) {
          // m2's pair: tasks (2u, 2u + 1) of update u, both with theta^u.
          MimoTaskData& d = tasks_[static_cast<std::size_t>(t % per_update)];
          loop_.run_task(row.theta, t, l, d);
          if ((t + 1) % per_update != 0) continue;
          try {
            const Update u = estimate_mimo_update(setup_.model, est, tasks_[0],
                                                  per_update > 1 ? &tasks_[1] : nullptr)
                                 .update;
            if (!u.theta_next.allFinite()) throw Error("theta^{j+1} is not finite");
            row.theta = u.theta_next;
            row.data_std = u.std;
          } catch (const Error&) {
            // The update cannot be computed from these data (an unstable loop filter, an
            // ill-conditioned solve): theta^j stays, as the rig's tuner keeps it.
            row.failed = true;
            row.data_std = no_std;
          }
        }
        row.tasks = end;
        row.updates = updates_at(settings_, method, k);
        out.push_back(row);
      }
    }
  }

 private:
  const MimoStudySetup& setup_;
  const StudySettings& settings_;
  MimoLoop loop_;
  MimoTaskData tasks_[2];
};

// e per axis of one task of realization l with Cff(theta).
std::vector<std::vector<double>> task_errors(const MimoStudySetup& s, const Eigen::VectorXd& theta,
                                             std::int64_t task, std::uint64_t l, bool noise) {
  MimoNoise nc = s.noise;
  if (!noise) nc.model = NoiseModel::kNone;
  MimoLoop loop(*s.model.true_plant, s.model, nc, s.reference, s.seed, s.extended_plant);
  MimoTaskData d;
  loop.run_task(theta, task, l, d);
  return d.e;
}

}  // namespace

std::string mimo_theory_unavailable(Method method) {
  if (method == Method::kLeastSquares)
    return "least squares is biased under noise: no asymptotic covariance about theta0";
  if (method == Method::kMethod2)
    return "m2's second-task noise term is not derived for several axes";
  return "not derived for several axes";
}

std::vector<ThetaRow> run_mimo_study(const MimoStudySetup& setup, const StudySettings& settings,
                                     const ProgressFn& progress) {
  check_settings(settings);
  validate(setup);
  const std::size_t total = settings.realization_end - settings.realization_begin;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const auto threads = static_cast<unsigned>(
      std::min<std::size_t>(settings.threads > 0 ? unsigned(settings.threads) : cores, total));
  // Thread t runs realizations t, t + threads, ...; each realization's rows go to its own
  // slot, so the result does not depend on the thread count. A failure stops the others and
  // is rethrown by get().
  std::vector<std::vector<ThetaRow>> per_realization(total);
  std::atomic<std::size_t> done{0};
  std::atomic<bool> stop{false};
  std::vector<std::future<void>> parts;
  for (unsigned t = 0; t < threads; ++t)
    parts.push_back(std::async(std::launch::async, [&, t] {
      try {
        MimoWorker w(setup, settings);
        for (std::size_t i = t; i < total && !stop; i += threads) {
          w.run(settings.realization_begin + i, per_realization[i]);
          if (progress) progress(done.fetch_add(1) + 1, total);
        }
      } catch (...) {
        stop = true;
        throw;
      }
    }));
  for (auto& p : parts) p.wait();
  for (auto& p : parts) p.get();
  std::vector<ThetaRow> rows;
  for (auto& r : per_realization)
    for (auto& row : r) rows.push_back(std::move(row));
  sort_rows(rows, settings.methods);
  return rows;
}

StudySummary MimoStudySummary::axis_view(std::size_t axis) const {
  StudySummary v = summary;
  v.reference = reference[axis];
  v.worst_cases.clear();
  for (const MimoWorstCase& w : worst_cases) {
    WorstCase c = w.common;
    c.e_wc = w.e_wc[axis];
    c.e_mean = w.e_mean[axis];
    c.e_wc_reference = w.e_wc_reference[axis];
    v.worst_cases.push_back(std::move(c));
  }
  return v;
}

MimoStudySummary summarize_mimo(const MimoStudySetup& setup, const StudySettings& settings,
                                const std::vector<ThetaRow>& rows) {
  validate(setup);
  MimoStudySummary out;
  StudySummary& s = out.summary;
  s.names = setup.names();
  s.theta0 = setup.theta0;
  s.theta_init = setup.theta_init;
  s.Ts = setup.Ts;
  s.samples = setup.samples();
  out.axis_names = setup.model.axis_names;
  out.lambda = setup.noise.lambda;
  double sum = 0.0;
  for (double l : out.lambda) sum += l * l;
  s.lambda = std::sqrt(sum / static_cast<double>(out.lambda.size()));
  s.reference = setup.reference[0];
  out.reference = setup.reference;
  TheorySettings ts;  // the estimator's prefilter, weighting and lags; the noise model
  const EstimatorConfig& est = setup.estimator;
  std::tie(ts.prefilter, ts.weighting, ts.instrument_lags) =
      std::tie(est.prefilter, est.weighting, est.instrument_lags);
  std::tie(ts.noise, ts.h) = std::tie(setup.noise.model, setup.noise.h);
  const std::size_t m = settings.realization_end - settings.realization_begin;
  for (Method method : settings.methods) {
    MethodStats ms;
    ms.tasks_per_update = tasks_per_update(ms.method = method);
    const ByIteration g = group(settings, method, rows, m);
    for (const auto& rs : g) ms.iterations.push_back(iteration_stats(rs, setup.theta0));
    // Table I's analogue at the mean iterates, as the one-axis study: the update behind
    // iteration k started from the mean theta where its task(s) began, its instrument at this
    // iteration's mean, its limit theta0 (P = Cff(theta0)^-1 is in the model set).
    std::vector<const IterationStats*> first_with(ms.iterations.size() + 1, nullptr);
    for (const auto& it : ms.iterations)
      if (!first_with[static_cast<std::size_t>(it.updates)])
        first_with[static_cast<std::size_t>(it.updates)] = &it;
    for (auto& it : ms.iterations) {
      if (it.updates == 0) continue;
      if (it.failures == it.realizations) {
        it.theory_note = "n/a: no realization applied this update (all failed)";
        continue;
      }
      TheoryPoint at;
      at.theta_task = first_with[static_cast<std::size_t>(it.updates - 1)]->mean;
      at.theta_instrument = it.mean;
      at.theta_limit = setup.theta0;
      try {
        const auto p = mimo_asymptotic_covariance(method, setup.model, setup.reference,
                                                  setup.noise.lambda, at, ts);
        if (p)
          it.theory_std = Eigen::VectorXd(p->diagonal().cwiseSqrt());
        else
          it.theory_note = "n/a: " + mimo_theory_unavailable(method);
      } catch (const Error& e) {
        it.theory_note = std::string("n/a: ") + e.what();
      }
    }
    // Fig. 5-6 at the first update: the realization farthest from theta0 (the first of equals).
    const auto first = std::find_if(ms.iterations.begin(), ms.iterations.end(),
                                    [](const IterationStats& it) { return it.updates == 1; });
    if (first != ms.iterations.end()) {
      const IterationStats& at = *first;
      const auto& rs = g[static_cast<std::size_t>(at.iteration)];
      auto distance = [&](const ThetaRow* r) {
        return relative_distance(r->theta, setup.theta0, at.std);
      };
      const ThetaRow* worst = *std::max_element(
          rs.begin(), rs.end(),
          [&](const ThetaRow* a, const ThetaRow* b) { return distance(a) < distance(b); });
      MimoWorstCase wc;
      WorstCase& c = wc.common;
      c.method = method;
      c.iteration = at.iteration;
      c.distance = distance(worst);
      c.realization = worst->realization;
      c.theta_wc = worst->theta;
      c.theta_mean = at.mean;
      c.task = tasks_per_update(method);  // the first task run with theta^1
      wc.e_wc = task_errors(setup, c.theta_wc, c.task, c.realization, true);
      wc.e_mean = task_errors(setup, c.theta_mean, c.task, c.realization, true);
      wc.e_wc_reference = task_errors(setup, c.theta_wc, c.task, c.realization, false);
      out.worst_cases.push_back(std::move(wc));
    }
    s.methods.push_back(std::move(ms));
  }
  return out;
}

}  // namespace ffrig::study
