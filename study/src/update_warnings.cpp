#include "ffrig/study/update_warnings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

namespace ffrig::study {

namespace {

// (diagnose_realizations is in monte_carlo.cpp: it runs the study's Worker.)

// "prop: model set: residual not white: Ljung-Box Q = 41.2 ..." -> "model set: residual not
// white: Ljung-Box Q =": the method prefix off, cut before the first number.
std::string kind_of(const std::string& warning, Method method) {
  std::string w = warning;
  const std::string prefix = std::string(method_name(method)) + ": ";
  if (w.rfind(prefix, 0) == 0) w.erase(0, prefix.size());
  std::size_t cut = w.size();
  for (std::size_t i = 0; i < w.size(); ++i)
    if (std::isdigit(static_cast<unsigned char>(w[i]))) {
      cut = i;
      break;
    }
  w.erase(cut);
  while (!w.empty() && (w.back() == ' ' || w.back() == '=' || w.back() == '(')) w.pop_back();
  return w;
}

// The number that ranks a kind's updates, and whether a larger one is worse; NaN if none.
struct Rank {
  double value = std::numeric_limits<double>::quiet_NaN();
  double badness = -std::numeric_limits<double>::infinity();
  const char* name = "";
};

Rank rank_of(const std::string& kind, const ModelSetDiagnostics& d) {
  Rank r;
  if (!d.computed) return r;
  if (kind.find("not white") != std::string::npos) {
    r = {d.whiteness_p, -d.whiteness_p, "p"};
  } else if (kind.find("correlated with r") != std::string::npos) {
    r = {d.xcorr_reference, d.xcorr_reference, "max |s|"};
  } else if (kind.find("correlated with the instrument") != std::string::npos &&
             d.xcorr_instrument.size() > 0) {
    const double s = d.xcorr_instrument.maxCoeff();
    r = {s, s, "max |s|"};
  } else if (kind.find("residual RMS") != std::string::npos && d.expected_rms > 0) {
    const double ratio = d.residual_rms / d.expected_rms;
    r = {ratio, std::abs(std::log(ratio)), "RMS / expected"};
  }
  return r;
}

}  // namespace

std::vector<MethodWarnings> count_warnings(const std::vector<UpdateWarnings>& log,
                                           const std::vector<Method>& methods) {
  std::vector<MethodWarnings> out;
  for (Method m : methods) {
    MethodWarnings mw;
    mw.method = m;
    std::vector<double> badness;  // per kind: of its worst so far
    for (const UpdateWarnings& u : log) {
      if (u.method != m) continue;
      if (std::find(mw.realizations.begin(), mw.realizations.end(), u.realization) ==
          mw.realizations.end())
        mw.realizations.push_back(u.realization);
      ++mw.updates;
      if (!u.warnings.empty()) ++mw.updates_with_warnings;
      for (const std::string& w : u.warnings) {
        const std::string kind = kind_of(w, m);
        auto it = std::find_if(mw.kinds.begin(), mw.kinds.end(),
                               [&](const WarningKind& k) { return k.kind == kind; });
        const Rank r = rank_of(kind, u.diagnostics);
        if (it == mw.kinds.end()) {
          mw.kinds.push_back({kind, 0, w, u.realization, u.task, r.value, r.name});
          badness.push_back(r.badness);
          it = mw.kinds.end() - 1;
        } else if (r.badness > badness[static_cast<std::size_t>(it - mw.kinds.begin())]) {
          badness[static_cast<std::size_t>(it - mw.kinds.begin())] = r.badness;
          it->worst = w;
          it->worst_realization = u.realization;
          it->worst_task = u.task;
          it->worst_value = r.value;
          it->worst_value_name = r.name;
        }
        ++it->updates;
      }
    }
    out.push_back(std::move(mw));
  }
  return out;
}

std::vector<std::string> describe(const std::vector<MethodWarnings>& warnings) {
  std::vector<std::string> lines;
  for (const MethodWarnings& mw : warnings) {
    const std::string who =
        fmt::format("{}: {} update{} of realization{} {} diagnosed", method_name(mw.method),
                    mw.updates, mw.updates == 1 ? "" : "s", mw.realizations.size() == 1 ? "" : "s",
                    fmt::join(mw.realizations, ", "));
    if (mw.kinds.empty()) {
      lines.push_back(who + ": no warnings");
      continue;
    }
    lines.push_back(fmt::format("{}, {} with warnings:", who, mw.updates_with_warnings));
    for (const WarningKind& k : mw.kinds) {
      const std::string worst =
          std::isfinite(k.worst_value)
              ? fmt::format("worst {} = {:.3g}", k.worst_value_name, k.worst_value)
              : std::string("first");
      lines.push_back(fmt::format("  {} in {} of {} ({}, realization {} task {}: {})", k.kind,
                                  k.updates, mw.updates, worst, k.worst_realization, k.worst_task,
                                  k.worst));
    }
  }
  return lines;
}

}  // namespace ffrig::study
