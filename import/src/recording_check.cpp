#include "ffrig/import/recording_check.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "ffrig/rig/messages.hpp"

namespace ffrig::import {
namespace {

double rms(const std::vector<double>& v) {
  long double s = 0;
  for (const double x : v) s += static_cast<long double>(x) * x;
  return v.empty() ? 0.0 : static_cast<double>(std::sqrt(s / static_cast<long double>(v.size())));
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (const double x : v) m = std::max(m, std::abs(x));
  return m;
}

std::size_t argmax_abs(const std::vector<double>& v) {
  std::size_t k = 0;
  for (std::size_t i = 1; i < v.size(); ++i)
    if (std::abs(v[i]) > std::abs(v[k])) k = i;
  return k;
}

void check_lengths(const Recording& rec) {
  const Signal* signals[] = {&rec.r, &rec.y, &rec.t, &rec.e, &rec.u};
  const Signal* longest = &rec.r;
  for (const Signal* s : signals)
    if (s->present && s->values.size() > longest->values.size()) longest = s;
  for (const Signal* s : signals) {
    if (!s->present || s->values.size() == longest->values.size()) continue;
    throw ImportError(
        fmt::format("{}: no value ('{}' has {} rows, '{}' has {}): the {}s have different lengths",
                    rec.where(*s, s->values.size()), s->name, s->values.size(), longest->name,
                    longest->values.size(), rec.kind));
  }
}

void scale(std::vector<double>& v, double factor) {
  if (factor != 1.0)
    for (double& x : v) x *= factor;
}

// Ts from the time column, which must step uniformly.
double ts_from_time(const Recording& rec, double tolerance) {
  const std::vector<double>& t = rec.t.values;
  const std::size_t n = t.size();
  if (n < 2) throw ImportError(fmt::format("{}: one row only: no Ts from it", rec.where(rec.t)));
  const double ts = (t[n - 1] - t[0]) / static_cast<double>(n - 1);
  if (!(ts > 0))
    throw ImportError(fmt::format("{}: the time does not increase (first {} s, last {} s)",
                                  rec.where(rec.t), t[0], t[n - 1]));
  for (std::size_t k = 1; k < n; ++k) {
    const double step = t[k] - t[k - 1];
    if (std::abs(step - ts) > tolerance * ts)
      throw ImportError(fmt::format(
          "{}: the time steps by {:.6g} s from the row before ({:.9g} s to {:.9g} s), the "
          "recording's Ts is {:.6g} s: not uniform ({}); --ts-tolerance is {}",
          rec.where(rec.t, k), step, t[k - 1], t[k], ts,
          step <= 0 ? "time goes backwards or repeats" : "a sample missing or repeated?",
          tolerance));
  }
  return ts;
}

// theta: one entry per parameter of the config's basis (the task file carries that basis), and
// for Cff = B/A a stable A(theta): the target cannot have run a B/A that diverges, so such a
// theta is a typing slip (or the numerator and denominator entries swapped).
void check_theta(const ImportSettings& settings, const RigConfig& config,
                 const std::string& config_name) {
  const Basis& basis = config.basis;
  const std::vector<std::string> names = basis.names();
  const std::string per =
      basis.rational() ? fmt::format("numerator ({}) first, then denominator ({})",
                                     fmt::join(basis.numerator_basis().names(), ", "),
                                     fmt::join(Basis(basis.denominator()).names(), ", "))
                       : fmt::format("one value per basis function ({})", fmt::join(names, ", "));
  if (static_cast<std::size_t>(settings.theta.size()) != names.size())
    throw ImportError(fmt::format(
        "--theta has {} entries, the basis of {} has {} ({}): give the theta the recording ran "
        "with, {}",
        settings.theta.size(), config_name, names.size(), fmt::join(names, ", "), per));
  for (Eigen::Index i = 0; i < settings.theta.size(); ++i)
    if (!std::isfinite(settings.theta[i]))
      throw ImportError(fmt::format("--theta entry {} ({}) is not finite", i + 1, names[i]));
  if (!basis.rational()) return;
  const Polynomial a = basis.denominator_polynomial(settings.theta);
  if (schur_cohn_stable(a)) return;
  std::vector<std::string> entries;
  for (std::size_t i = basis.numerator_size(); i < names.size(); ++i)
    entries.push_back(
        fmt::format("{} = {}", names[i], settings.theta[static_cast<Eigen::Index>(i)]));
  throw ImportError(fmt::format(
      "--theta (task {}): A(theta) = 1 + sum phi_j theta_j of the [basis] denominator of {} ({}) "
      "has a root of magnitude {:.6f} (on or outside the unit circle): Cff = B/A diverges with "
      "it, so the recording cannot have run with this theta; give the theta the target ran, {}",
      settings.task, config_name, fmt::join(entries, ", "),
      TransferFunction(Polynomial({1.0}), a).max_pole_magnitude(), per));
}

}  // namespace

double parse_number(const std::string& text, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size())
    throw ImportError(fmt::format("{}: '{}' is not a number", what, text));
  if (!std::isfinite(v)) throw ImportError(fmt::format("{}: '{}' is not finite", what, text));
  return v;
}

Eigen::VectorXd parse_number_list(const std::string& text, const std::string& what) {
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? comma : comma - start);
    values.push_back(parse_number(part, fmt::format("{} entry {}", what, values.size() + 1)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

ImportedTask check_recording(const Recording& input, const ImportSettings& settings,
                             const RigConfig& config, const std::string& config_name) {
  Recording rec = input;
  check_lengths(rec);
  const std::size_t n = rec.r.values.size();
  ImportedTask out;

  check_theta(settings, config, config_name);

  // Ts: the basis and Cfb are discrete-time at the config's Ts; data at another rate would be
  // estimated with the wrong filters.
  double ts = 0;
  if (rec.t.present) {
    ts = ts_from_time(rec, settings.ts_tolerance);
    if (settings.Ts && std::abs(*settings.Ts - ts) > settings.ts_tolerance * ts)
      throw ImportError(
          fmt::format("{}: Ts is {} s, --ts says {} s", rec.where(rec.t), ts, *settings.Ts));
  } else if (settings.Ts) {
    ts = *settings.Ts;
  } else {
    throw ImportError(
        fmt::format("{}: no time {} '{}': give Ts with --ts, or name the time {} with --t-name",
                    rec.file, rec.kind, rec.t.name, rec.kind));
  }
  if (std::abs(ts - config.Ts) > settings.ts_tolerance * config.Ts)
    throw ImportError(fmt::format(
        "{}: Ts is {} s, {} has [rig] Ts = {} s: its basis and feedback controller are "
        "discrete-time at that Ts (resample the recording, or give a config for Ts = {} s)",
        rec.t.present ? rec.where(rec.t) : rec.file + ": --ts", ts, config_name, config.Ts, ts));
  out.Ts = config.Ts;

  // Units: a servo's y follows r, so their scales agree unless the units do not.
  scale(rec.r.values, settings.r_scale);
  scale(rec.y.values, settings.y_scale);
  scale(rec.e.values, settings.e_scale);
  const double rms_r = rms(rec.r.values), rms_y = rms(rec.y.values);
  if (!(rms_r > 0))
    throw ImportError(
        fmt::format("{}: zero at every row: the reference excites nothing", rec.where(rec.r)));
  if (!(rms_y > 0))
    throw ImportError(fmt::format("{}: zero at every row: nothing was measured", rec.where(rec.y)));
  const double ratio = rms_y / rms_r;
  if (settings.scale_check && (ratio > kScaleError || ratio < 1.0 / kScaleError)) {
    const std::size_t k = argmax_abs(rec.y.values);
    const double factor = std::pow(10.0, std::round(std::log10(ratio)));
    throw ImportError(fmt::format(
        "{}: y = {} where r = {}: '{}' is about {:g} times '{}' (rms {:.4g} against {:.4g}): the "
        "units differ (mm against m?); convert with --y-scale {:g} (or --r-scale), or skip this "
        "check with --no-scale-check",
        rec.where(rec.y, k), rec.y.values[k], rec.r.values[k], rec.y.name, factor, rec.r.name,
        rms_y, rms_r, 1.0 / factor));
  }
  if (ratio > kScaleWarning || ratio < 1.0 / kScaleWarning)
    out.warnings.push_back(fmt::format(
        "{} and {}: rms(y) / rms(r) = {:.3g}: a servo's y follows r more closely; check the units "
        "and the column names",
        rec.where(rec.y), rec.r.name, ratio));

  // e, where recorded, must be r - y (the estimators use e; a sign or unit slip shows here).
  std::vector<double> e(n);
  if (rec.e.present) {
    const double tol = settings.e_tolerance * max_abs(rec.r.values);
    for (std::size_t k = 0; k < n; ++k) {
      const double expected = rec.r.values[k] - rec.y.values[k];
      if (std::abs(rec.e.values[k] - expected) > tol) {
        const bool flipped = std::abs(rec.e.values[k] + expected) <= tol;
        // e in other units than r and y (um against m, say): a power of ten at every row.
        std::string hint;
        if (flipped) {
          hint = ": e looks like y - r (the other sign convention): give --e-scale -1";
        } else if (expected != 0 && rec.e.values[k] / expected > 5) {
          const double p = std::pow(10.0, std::round(std::log10(rec.e.values[k] / expected)));
          bool everywhere = true;
          for (std::size_t i = 0; i < n && everywhere; ++i)
            everywhere = std::abs(rec.e.values[i] / p - (rec.r.values[i] - rec.y.values[i])) <= tol;
          if (everywhere)
            hint = fmt::format(
                ": e is {:g} times r - y at every row (other units): give --e-scale {:g}", p,
                1.0 / p);
        }
        throw ImportError(fmt::format(
            "{}: e = {} but r - y = {} (r = {}, y = {}){}; --e-tolerance is {} of max |r|",
            rec.where(rec.e, k), rec.e.values[k], expected, rec.r.values[k], rec.y.values[k], hint,
            settings.e_tolerance));
      }
      e[k] = rec.e.values[k];
    }
  } else {
    for (std::size_t k = 0; k < n; ++k) e[k] = rec.r.values[k] - rec.y.values[k];
  }

  // The config's reference, sampled at Ts for N samples.
  RigConfig at_n = config;
  at_n.samples = n;
  std::vector<double> r_config;
  std::string why_not;
  try {
    r_config = reference_signal(at_n);
  } catch (const Error& err) {
    why_not = err.what();
  }
  std::optional<std::size_t> differs;
  if (why_not.empty()) {
    const double tol = settings.reference_tolerance * max_abs(r_config);
    for (std::size_t k = 0; k < n && !differs; ++k)
      if (std::abs(rec.r.values[k] - r_config[k]) > tol) differs = k;
  }
  out.config_reference = why_not.empty() && !differs;
  if (settings.reference == ReferenceRule::kConfig && !out.config_reference) {
    if (!why_not.empty())
      throw ImportError(fmt::format("{}: the reference of {} cannot be compared: {}",
                                    rec.where(rec.r), config_name, why_not));
    const std::size_t k = *differs;
    throw ImportError(fmt::format(
        "{}: r = {} but the reference of {} has {} there (difference {:.3g}; --reference-"
        "tolerance is {} of its max |r|): not the config's reference, which --reference config "
        "asks for",
        rec.where(rec.r, k), rec.r.values[k], config_name, r_config[k],
        rec.r.values[k] - r_config[k], settings.reference_tolerance));
  }
  out.reference_text = out.config_reference ? rig::reference_text(config.reference)
                                            : fmt::format("recorded: {} ({} '{}'), {} samples",
                                                          rec.file, rec.kind, rec.r.name, n);

  TaskData& d = out.data;
  d.task = settings.task;
  d.theta = settings.theta;
  d.r = std::move(rec.r.values);
  d.y = std::move(rec.y.values);
  d.e = std::move(e);
  d.u = rec.u.present ? std::move(rec.u.values) : std::vector<double>(n, 0.0);
  return out;
}

}  // namespace ffrig::import
