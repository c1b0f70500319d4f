#include "ffrig/lab/feedback_report.hpp"

#include <fmt/format.h>

#include <cmath>

namespace ffrig::lab {
namespace {

using nlohmann::json;

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json crossovers(const std::vector<LoopCrossover>& v) {
  json out = json::array();
  for (const LoopCrossover& x : v) out.push_back({x.f, x.margin});
  return out;
}

}  // namespace

FeedbackChecks config_feedback_checks(const RigConfig& config) {
  return feedback_checks(true_plant(config), config.feedback, config.Ts);
}

json feedback_checks_json(const FeedbackChecks& c) {
  json j = {{"loop", "L = P Cfb, S = 1/(1+L), T = L/(1+L)"},
            {"grid",
             {{"nyquist_hz", c.nyquist},
              {"points", c.grid_points},
              {"spacing", "0 and 2000 points per decade from 1e-5 f_N to f_N"}}},
            {"closed_loop_stable", c.closed_loop_stable},
            {"closed_loop_max_pole", c.closed_loop_max_pole},
            {"max_sensitivity", c.max_sensitivity},
            {"max_sensitivity_db", to_db(c.max_sensitivity)},
            {"f_max_sensitivity_hz", c.f_max_sensitivity},
            {"modulus_margin", c.modulus_margin},
            {"max_complementary", c.max_complementary},
            {"max_complementary_db", to_db(c.max_complementary)},
            {"f_max_complementary_hz", c.f_max_complementary},
            {"gain_margin", finite_or_null(c.gain_margin)},
            {"gain_margin_db", finite_or_null(to_db(c.gain_margin))},
            {"f_gain_margin_hz", finite_or_null(c.f_gain_margin)},
            {"phase_margin_deg", finite_or_null(c.phase_margin_deg)},
            {"f_phase_margin_hz", finite_or_null(c.f_phase_margin)},
            {"gain_crossovers_hz_pm_deg", crossovers(c.gain_crossovers)},
            {"phase_crossovers_hz_gm", crossovers(c.phase_crossovers)},
            {"limits",
             {{"max_sensitivity", c.limits.max_sensitivity},
              {"min_gain_margin_db", c.limits.min_gain_margin_db},
              {"min_phase_margin_deg", c.limits.min_phase_margin_deg}}},
            {"warnings", c.warnings},
            {"lines", describe(c)}};
  if (!std::isfinite(c.gain_margin))
    j["gain_margin_note"] = "infinite: arg L never reaches -180 deg up to Nyquist";
  if (!std::isfinite(c.phase_margin_deg))
    j["phase_margin_note"] = "infinite: |L| never crosses 1 up to Nyquist";
  return j;
}

void add_feedback_checks(records::SessionRecord& report, const FeedbackChecks& checks) {
  report.feedback = feedback_checks_json(checks);
  if (!checks.warnings.empty())
    report.outcome += fmt::format("; {} feedback warning{} (see session.json feedback)",
                                  checks.warnings.size(), checks.warnings.size() == 1 ? "" : "s");
}

std::string loop_csv(const RigConfig& config) {
  std::vector<double> f = loop_frequency_grid(config.Ts);
  f.erase(f.begin());  // f = 0: L is infinite at the plant's integrators
  const LoopResponse r = loop_response(true_plant(config), config.feedback, config.Ts, f);
  std::string csv = "f_hz,abs_L,phase_L_deg,re_L,im_L,abs_S,abs_T\n";
  for (std::size_t i = 0; i < f.size(); ++i)
    csv += fmt::format("{:.9g},{:.9g},{:.6f},{:.9g},{:.9g},{:.9g},{:.9g}\n", f[i], std::abs(r.L[i]),
                       std::arg(r.L[i]) * 180.0 / M_PI, r.L[i].real(), r.L[i].imag(),
                       std::abs(r.S[i]), std::abs(r.T[i]));
  return csv;
}

}  // namespace ffrig::lab
