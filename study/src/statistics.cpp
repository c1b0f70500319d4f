#include "ffrig/study/statistics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>

#include "ffrig/closed_loop.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/instruments.hpp"
#include "ffrig/rational_theory.hpp"
#include "ffrig/study/disagreement.hpp"
#include "ffrig/theory.hpp"

namespace ffrig::study {

double relative_distance(const Eigen::VectorXd& theta, const Eigen::VectorXd& theta0,
                         const Eigen::VectorXd& scale_at_zero) {
  double d = 0.0;
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    // |theta0_i| is no scale for a parameter whose true value is 0 (a NaN would pick no worst
    // case): there the spread is.
    const double scale = theta0[i] != 0.0 ? std::abs(theta0[i]) : scale_at_zero[i];
    if (scale > 0.0) d = std::max(d, std::abs(theta[i] - theta0[i]) / scale);
  }
  return d;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

ByIteration group(const StudySettings& s, Method method, const std::vector<ThetaRow>& rows,
                  std::size_t realizations) {
  ByIteration g(static_cast<std::size_t>(s.iterations + 1));
  for (const ThetaRow& r : rows)
    if (r.method == method && r.iteration >= 0 && r.iteration <= s.iterations)
      g[static_cast<std::size_t>(r.iteration)].push_back(&r);
  for (std::size_t k = 0; k < g.size(); ++k)
    if (g[k].size() != realizations)
      throw ConfigError(fmt::format("study: method {} has {} rows at iteration {}, expected {}",
                                    method_name(method), g[k].size(), k, realizations));
  return g;
}

IterationStats iteration_stats(const std::vector<const ThetaRow*>& rows,
                               const Eigen::VectorXd& theta0) {
  IterationStats st;
  const Eigen::Index n = theta0.size();
  st.iteration = rows.front()->iteration;
  st.updates = rows.front()->updates;
  st.tasks = rows.front()->tasks;
  st.realizations = rows.size();
  // The applied updates (IterationStats::applied): a failed or refused one left θ at θ^j, a
  // different population from the θ^{j+1} the statistics describe.
  std::vector<std::pair<const Eigen::VectorXd*, const Eigen::VectorXd*>> est;
  st.iterate_mean = Eigen::VectorXd::Zero(n);
  for (const ThetaRow* r : rows) {
    st.iterate_mean += r->theta;
    st.failures += r->failed ? 1 : 0;
    st.refused += r->refused_theta.size() == n ? 1 : 0;
    if (!r->failed) est.emplace_back(&r->theta, &r->data_std);
  }
  st.iterate_mean /= static_cast<double>(rows.size());
  const std::size_t m = est.size();
  st.applied = m;
  st.mean = Eigen::VectorXd::Constant(n, kNaN);
  st.std = Eigen::VectorXd::Constant(n, kNaN);
  st.bias_z = Eigen::VectorXd::Constant(n, kNaN);
  st.coverage = Eigen::VectorXd::Constant(n, kNaN);
  st.data_std_mean = Eigen::VectorXd::Constant(n, kNaN);
  if (m == 0) return st;
  st.mean = Eigen::VectorXd::Zero(n);
  for (const auto& e : est) st.mean += *e.first;
  st.mean /= static_cast<double>(m);
  Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
  for (const auto& e : est) ss += (*e.first - st.mean).cwiseAbs2();
  if (m > 1) st.std = (ss / static_cast<double>(m - 1)).cwiseSqrt();
  if (st.updates == 0) return st;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (st.std[i] > 0.0)
      st.bias_z[i] = (st.mean[i] - theta0[i]) / (st.std[i] / std::sqrt(double(m)));
    std::size_t with_ci = 0, covered = 0;
    double sum_std = 0.0;
    for (const auto& e : est) {
      const double sd = (*e.second)[i];
      if (!std::isfinite(sd)) continue;
      ++with_ci;
      sum_std += sd;
      // The same interval the core reports: theta_next -+ 1.96 std.
      const double lo = (*e.first)[i] - kZ95 * sd, hi = (*e.first)[i] + kZ95 * sd;
      if (lo <= theta0[i] && theta0[i] <= hi) ++covered;
    }
    if (with_ci > 0) {
      st.coverage[i] = static_cast<double>(covered) / static_cast<double>(with_ci);
      st.data_std_mean[i] = sum_std / static_cast<double>(with_ci);
    }
  }
  return st;
}

namespace {

// One task of the closed loop with the core's objects (the rig's loop).
TaskData loop_task(const RigConfig& rig, const LoopModel& model, const std::vector<double>& r,
                   const Eigen::VectorXd& theta, std::int64_t task, std::uint64_t realization,
                   bool noise) {
  NoiseConfig nc = rig.noise;
  if (!noise) nc.model = NoiseModel::kNone;
  FeedbackFeedforwardController controller(rig.feedback, rig.basis, r);
  PlantEmulator plant(*model.true_plant, nc, rig.feedback, rig.seed, extended_plant(rig));
  TaskData data;
  run_task(controller, plant, theta, task, realization, data);
  return data;
}

// e(t) of one task of the closed loop.
std::vector<double> task_error(const RigConfig& rig, const LoopModel& model,
                               const std::vector<double>& r, const Eigen::VectorXd& theta,
                               std::int64_t task, std::uint64_t realization, bool noise) {
  return loop_task(rig, model, r, theta, task, realization, noise).e;
}

// Table I is one covariance at one theta^j; the realizations ran their update from their own
// iterates, so their updates' spread is the mixture over them, sqrt(E sigma(theta^j)^2) (law of
// total variance: each update's conditional mean is theta0, the relation being exact). Table I
// at the mean iterate stands for that mixture where the two agree within the sampling error of
// the MC std they are checked against (relative sd 1 / sqrt(2 (m - 1)), m the applied
// updates); where they do not, the iterates are no population one Table I describes (m1 on
// examples/two_mass with its earlier instrument, Psi r of both parts, after its first update:
// iterates spread ~100 times opt's, the mixture's
// excess kurtosis 60-180, so an MC std has no chi^2 sampling error either). E sigma^2 is
// sampled at kSpreadSample applied realizations spread evenly over the run (their own theta^j
// and, for prop, theta^{j+1}). "" where Table I applies (every realization from one theta^j,
// as at the first update, or a mixture within the sampling error), else why not.
constexpr std::size_t kSpreadSample = 20;
std::string iterates_spread_note(
    const std::vector<const ThetaRow*>& before, const std::vector<const ThetaRow*>& now,
    std::size_t applied, const std::vector<std::string>& names, const Eigen::VectorXd& at_mean,
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&, const Eigen::VectorXd&)>& at) {
  std::vector<std::size_t> picked;
  for (std::size_t l = 0; l < now.size(); ++l)
    if (!now[l]->failed) picked.push_back(l);
  if (picked.size() < 2) return "";
  const std::size_t count = std::min(kSpreadSample, picked.size());
  bool one_iterate = true;
  for (std::size_t s = 0; s < count; ++s)
    one_iterate = one_iterate &&
                  before[picked[s * picked.size() / count]]->theta == before[picked.front()]->theta;
  if (one_iterate) return "";  // every realization from the same theta^j (the first update)
  const Eigen::Index n = at_mean.size();
  Eigen::VectorXd second = Eigen::VectorXd::Zero(n), fourth = Eigen::VectorXd::Zero(n);
  for (std::size_t s = 0; s < count; ++s) {
    const std::size_t l = picked[s * picked.size() / count];
    const Eigen::VectorXd v = at(before[l]->theta, now[l]->theta).cwiseAbs2();
    second += v / static_cast<double>(count);
    fourth += v.cwiseAbs2() / static_cast<double>(count);
  }
  const double sampling = 1.0 / std::sqrt(2.0 * (static_cast<double>(applied) - 1.0));
  double worst = 0.0;
  Eigen::Index w = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double off = std::abs(std::sqrt(second[i]) / at_mean[i] - 1.0);
    if (off > worst || !std::isfinite(off)) {
      worst = off;
      w = i;
    }
  }
  if (worst <= sampling) return "";
  // A Gaussian scale mixture's excess kurtosis, 3 E sigma^4 / (E sigma^2)^2 - 3.
  const double kurtosis = 3.0 * fourth[w] / (second[w] * second[w]) - 3.0;
  return fmt::format(
      "the realizations ran this update from scattered iterates: over {} of them, Table I at "
      "their own theta^j gives a std of theta_{} {:.3g} times that at the mean iterate (the "
      "mixture's excess kurtosis {:.3g}), beyond the {:.3g} sampling error of an MC std from "
      "m = {}: no one Table I describes their spread",
      count, names[static_cast<std::size_t>(w)], std::sqrt(second[w]) / at_mean[w], kurtosis,
      sampling, applied);
}

}  // namespace

StudySummary summarize(const RigConfig& rig, const StudySettings& settings,
                       const std::vector<ThetaRow>& rows) {
  StudySummary out;
  out.names = rig.basis.names();
  out.theta0 = rig.theta0;
  out.theta_init = rig.theta_init;
  out.Ts = rig.Ts;
  out.samples = rig.samples;
  out.lambda = rig.noise.lambda;
  out.reference = reference_signal(rig);
  const LoopModel model = loop_model(rig);
  const double N = static_cast<double>(rig.samples);
  const std::size_t m = settings.realization_end - settings.realization_begin;

  for (Method method : settings.methods) {
    const ByIteration g = group(settings, method, rows, m);
    MethodStats ms;
    ms.method = method;
    ms.tasks_per_update = tasks_per_update(method);
    for (const auto& rs : g) ms.iterations.push_back(iteration_stats(rs, rig.theta0));

    // Table I at the mean iterates, every update included: the update behind iteration k
    // started from the mean theta of the iteration where its task(s) began and goes to theta0
    // (the exact plant) or, for other plants, to this iteration's mean (its limit theta_*).
    // The residual filter and the noise model (S H from the true plant) are the config's.
    TheorySettings ts;
    ts.prefilter = rig.estimator.prefilter;
    ts.weighting = rig.estimator.weighting;
    ts.instrument_lags = rig.estimator.instrument_lags;
    ts.noise = rig.noise.model;
    ts.h = rig.noise.h;
    // Psi S P r, the same at every iteration: formed once, at the first Table I (where an
    // error of it is that iteration's note, as before).
    std::optional<Eigen::MatrixXd> phi_r;
    std::map<int, const IterationStats*> first_with_updates;
    for (const auto& it : ms.iterations) first_with_updates.emplace(it.updates, &it);
    for (auto& it : ms.iterations) {
      if (it.updates == 0 || !instrument(method).has_theory()) continue;
      const IterationStats& before = *first_with_updates.at(it.updates - 1);
      if (it.applied == 0) {
        it.theory_note = "n/a: no realization applied this update (all failed or rejected)";
        continue;
      }
      // A rational basis: phi_r from the loop's own noise-free task at theta^j (TheoryPoint::
      // noise_free_task), the regressor code the estimator runs on the data.
      const auto table_one = [&](const Eigen::VectorXd& theta_task,
                                 const Eigen::VectorXd& theta_instrument) {
        TheoryPoint at;
        at.theta_task = theta_task;  // the theta the tasks ran with
        at.theta_instrument = theta_instrument;
        at.theta_limit = rig.plant_form == PlantForm::kExact ? rig.theta0 : it.mean;
        TaskData loop;
        if (rig.basis.rational()) {
          loop = loop_task(rig, model, out.reference, theta_task, 0, 0, false);
          at.noise_free_task = &loop;
        } else {
          if (!phi_r)
            phi_r = basis_filtered(model.basis, process_sensitivity(model), out.reference);
          at.phi_r = &*phi_r;
        }
        return asymptotic_covariance(method, model, out.reference, rig.noise.lambda, at, ts);
      };
      try {
        const auto p = table_one(before.iterate_mean, it.mean);
        if (p) it.theory_std = Eigen::VectorXd((p->diagonal() / N).cwiseSqrt());
        // A rational basis has no Table I for some rows (rational_theory.hpp): say why.
        else if (rig.basis.rational())
          it.theory_note = "n/a: " + rational_theory_unavailable(method);
        if (it.theory_std && rig.basis.rational()) {
          const std::string spread = iterates_spread_note(
              g[static_cast<std::size_t>(before.iteration)],
              g[static_cast<std::size_t>(it.iteration)], it.applied, out.names, *it.theory_std,
              [&](const Eigen::VectorXd& task, const Eigen::VectorXd& inst) {
                return Eigen::VectorXd((table_one(task, inst)->diagonal() / N).cwiseSqrt());
              });
          if (!spread.empty()) {
            it.theory_std.reset();
            it.theory_note = "n/a: " + spread;
          }
        }
      } catch (const Error& e) {
        // e.g. an unstable (Cfb + Cff)^-1 at a diverged mean: no theory for that iteration.
        it.theory_std.reset();
        it.theory_note = std::string("n/a: ") + e.what();
      }
    }

    // The stop rule: each realization's first insignificant update and theta^j before it.
    {
      StopStats& sp = ms.stop;
      sp.level = rig.stop.level;
      std::vector<double> stop_tasks;
      std::vector<Eigen::VectorXd> at_stop;
      for (std::size_t l = 0; l < m; ++l) {
        bool stopped = false;
        for (std::size_t k = 1; k < g.size() && !stopped; ++k)
          if (g[k][l]->converged_after >= 0) {
            stopped = true;
            ++sp.histogram[g[k][l]->converged_after];
            stop_tasks.push_back(static_cast<double>(g[k][l]->converged_after));
            at_stop.push_back(g[k - 1][l]->theta);
          }
        if (!stopped) ++sp.never_stopped;
      }
      sp.stopped = stop_tasks.size();
      const Eigen::Index n = rig.theta0.size();
      sp.theta_mean = Eigen::VectorXd::Constant(n, kNaN);
      sp.theta_std = Eigen::VectorXd::Constant(n, kNaN);
      if (!stop_tasks.empty()) {
        double sum = 0.0;
        for (double t : stop_tasks) sum += t;
        sp.stop_task_mean = sum / static_cast<double>(stop_tasks.size());
        std::vector<double> sorted = stop_tasks;
        std::sort(sorted.begin(), sorted.end());
        const std::size_t h = sorted.size() / 2;
        sp.stop_task_median = sorted.size() % 2 ? sorted[h] : 0.5 * (sorted[h - 1] + sorted[h]);
        sp.theta_mean = Eigen::VectorXd::Zero(n);
        for (const auto& t : at_stop) sp.theta_mean += t;
        sp.theta_mean /= static_cast<double>(at_stop.size());
        if (at_stop.size() > 1) {
          Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
          for (const auto& t : at_stop) ss += (t - sp.theta_mean).cwiseAbs2();
          sp.theta_std = (ss / static_cast<double>(at_stop.size() - 1)).cwiseSqrt();
        }
      }
    }

    // Fig. 5-6 at the first update.
    const int k1 = [&] {
      for (const auto& it : ms.iterations)
        if (it.updates == 1) return it.iteration;
      return -1;
    }();
    if (k1 > 0) {
      WorstCase wc;
      wc.method = method;
      wc.iteration = k1;
      const auto& rs = g[static_cast<std::size_t>(k1)];
      for (const ThetaRow* r : rs) {
        const double d = relative_distance(r->theta, rig.theta0,
                                           ms.iterations[static_cast<std::size_t>(k1)].std);
        if (d > wc.distance || r == rs.front()) {
          wc.distance = d;
          wc.realization = r->realization;
          wc.theta_wc = r->theta;
        }
      }
      wc.theta_mean = ms.iterations[static_cast<std::size_t>(k1)].mean;
      wc.task = tasks_per_update(method);  // the first task run with theta^1
      wc.e_wc = task_error(rig, model, out.reference, wc.theta_wc, wc.task, wc.realization, true);
      wc.e_mean =
          task_error(rig, model, out.reference, wc.theta_mean, wc.task, wc.realization, true);
      wc.e_wc_reference =
          task_error(rig, model, out.reference, wc.theta_wc, wc.task, wc.realization, false);
      out.worst_cases.push_back(std::move(wc));
    }
    out.methods.push_back(std::move(ms));
  }
  for (const PairDisagreement& d : disagreeing_instruments(settings, rows, out.names))
    out.disagreements.push_back(d.text);
  return out;
}

}  // namespace ffrig::study
