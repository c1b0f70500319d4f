// The alarms' rejection counts over realizations (alarm_calibration.hpp).
#include "ffrig/study/alarm_calibration.hpp"

#include <fmt/format.h>

#include <boost/math/distributions/beta.hpp>
#include <optional>

#include "ffrig/closed_loop.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/residual_diagnostics.hpp"
#include "ffrig/stop_rule.hpp"

namespace ffrig::study {

Interval clopper_pearson(std::size_t k, std::size_t n, double alpha) {
  Interval out;
  if (n == 0) return out;
  const double kk = static_cast<double>(k), nn = static_cast<double>(n);
  if (k > 0)
    out.low = boost::math::quantile(boost::math::beta_distribution<>(kk, nn - kk + 1), alpha / 2);
  if (k < n)
    out.high =
        boost::math::quantile(boost::math::beta_distribution<>(kk + 1, nn - kk), 1 - alpha / 2);
  return out;
}

namespace {

bool model_set_warning(const Update& u) {
  for (const std::string& w : u.warnings)
    if (w.find("model set:") != std::string::npos) return true;
  return false;
}

// One session of `tasks` updates from theta_start, every update applied.
struct Run {
  std::vector<std::optional<Update>> updates;
};

Run run_session(const RigConfig& rig, const LoopModel& model, Method method,
                const Eigen::VectorXd& theta_start, int tasks, std::uint64_t realization,
                FeedbackFeedforwardController& ctrl, PlantEmulator& plant) {
  EstimatorConfig est = rig.estimator;
  est.method = method;
  est.diagnostics.enabled = true;
  Run out;
  Eigen::VectorXd theta = theta_start;
  TaskData d;
  for (int j = 0; j < tasks; ++j) {
    run_task(ctrl, plant, theta, j, realization, d);
    try {
      out.updates.emplace_back(estimate_update(model, est, d));
      theta = out.updates.back()->theta_next;
    } catch (const Error&) {
      out.updates.emplace_back(std::nullopt);  // theta stays
    }
  }
  return out;
}

}  // namespace

AlarmCalibration calibrate_alarms(const RigConfig& rig, std::size_t realizations, int tasks) {
  if (tasks < 2) throw ConfigError("calibrate_alarms: tasks must be >= 2 (first and converged)");
  if (realizations == 0) throw ConfigError("calibrate_alarms: no realizations");
  const LoopModel model = loop_model(rig);
  FeedbackFeedforwardController ctrl(rig.feedback, rig.basis, reference_signal(rig));
  PlantEmulator plant(true_plant(rig), rig.noise, rig.feedback, rig.seed, extended_plant(rig));
  const double alpha = rig.estimator.diagnostics.level;
  const double stop_level = rig.stop.level;
  const std::vector<std::string> names = rig.basis.names();
  const std::size_t nz = names.size() * static_cast<std::size_t>(1 + rig.estimator.instrument_lags);

  AlarmCalibration c;
  c.realizations = realizations;
  c.tasks = tasks;
  enum Row : std::size_t { kModelSet, kWhiteness, kInstrument, kColumns };
  c.rows.push_back({"model set (any of its tests)", alpha, {}, {}});
  c.rows.push_back({"whiteness (Ljung-Box)", alpha / 3, {}, {}});
  c.rows.push_back({"cross-correlation with the instrument (any column)", alpha / 3, {}, {}});
  for (std::size_t k = 0; k < nz; ++k)
    c.rows.push_back(
        {fmt::format("cross-correlation with z_{}{}", names[k % names.size()],
                     k < names.size() ? "" : fmt::format(" (lag {})", k / names.size())),
         alpha / 3 / static_cast<double>(nz),
         {},
         {}});
  const std::size_t kReference = c.rows.size();
  c.rows.push_back({"cross-correlation with r", alpha / 3, {}, {}});
  const std::size_t kDisagree = c.rows.size();
  c.rows.push_back({"instruments disagree (prop vs m1)", alpha, {}, {}});
  const std::size_t kWald = c.rows.size();
  c.rows.push_back({"stop rule: update significant (first: from theta0)", stop_level, {}, {}});
  const std::size_t kWaldInit = c.rows.size();
  c.rows.push_back({"stop rule: update significant from theta_init (power)", stop_level, {}, {}});

  for (std::size_t l = 0; l < realizations; ++l) {
    const Run prop =
        run_session(rig, model, Method::kProposed, rig.theta_init, tasks, l, ctrl, plant);
    const Run m1 = run_session(rig, model, Method::kMethod1, rig.theta_init, tasks, l, ctrl, plant);
    const Run null_start =
        run_session(rig, model, Method::kProposed, rig.theta0, 1, l, ctrl, plant);
    Eigen::MatrixXd theta_cov;  // covariance of theta^j: none for theta_init
    for (int j = 0; j < tasks; ++j) {
      const auto& u = prop.updates[static_cast<std::size_t>(j)];
      if (!u) {
        ++c.failed_updates;
        continue;
      }
      const auto slot = [&](std::size_t row) -> AlarmCount& {
        return j == 0 ? c.rows[row].first : c.rows[row].converged;
      };
      const ModelSetDiagnostics& d = u->diagnostics;
      slot(kModelSet).add(model_set_warning(*u));
      if (d.computed) {
        slot(kWhiteness).add(d.whiteness_p < alpha / 3);
        slot(kInstrument)
            .add(d.xcorr_instrument.size() > 0 && d.xcorr_instrument.maxCoeff() > d.xcorr_bound);
        for (Eigen::Index k = 0; k < d.xcorr_instrument.size() && static_cast<std::size_t>(k) < nz;
             ++k)
          slot(kColumns + static_cast<std::size_t>(k)).add(d.xcorr_instrument[k] > d.xcorr_bound);
        slot(kReference).add(d.xcorr_reference > d.xcorr_reference_bound);
      }
      const WaldTest t =
          wald_test(u->delta, update_difference_covariance(u->covariance, theta_cov), stop_level);
      if (j == 0)
        c.rows[kWaldInit].first.add(t.significant);
      else
        c.rows[kWald].converged.add(t.significant);
      theta_cov = u->covariance;
      const auto& v = m1.updates[static_cast<std::size_t>(j)];
      if (v)
        slot(kDisagree).add(
            instruments_disagree(u->theta_next, u->std, v->theta_next, v->std, alpha).disagree);
    }
    if (const auto& u = null_start.updates.front())
      c.rows[kWald].first.add(wald_test(u->delta, u->covariance, stop_level).significant);
    else
      ++c.failed_updates;
  }
  return c;
}

std::string alarm_table(const std::string& title, const AlarmCalibration& c) {
  const auto cell = [](const AlarmCount& a) {
    if (a.trials == 0) return std::string("-");
    const Interval i = clopper_pearson(a.rejections, a.trials);
    return fmt::format("{} / {} = {:.3f} [{:.3f}, {:.3f}]", a.rejections, a.trials,
                       static_cast<double>(a.rejections) / static_cast<double>(a.trials), i.low,
                       i.high);
  };
  std::string out = fmt::format("### {}\n\n", title);
  out += fmt::format(
      "{} realizations, {} tasks each (first update, then {} converged ones); updates that "
      "failed: {}.\n\n",
      c.realizations, c.tasks, c.tasks - 1, c.failed_updates);
  out += "| alarm | level | first update: rejected / updates = rate [95 % CI] | converged |\n";
  out += "|---|---|---|---|\n";
  for (const AlarmRow& r : c.rows)
    out += fmt::format("| {} | {:.4g} | {} | {} |\n", r.alarm, r.level, cell(r.first),
                       cell(r.converged));
  return out + "\n";
}

}  // namespace ffrig::study
