// Instruments that disagree beyond their intervals over the realizations (disagreement.hpp).
#include "ffrig/study/disagreement.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <utility>

#include "ffrig/residual_diagnostics.hpp"

namespace ffrig::study {

std::vector<PairDisagreement> disagreeing_instruments(const StudySettings& settings,
                                                      const std::vector<ThetaRow>& rows,
                                                      const std::vector<std::string>& names,
                                                      double alpha) {
  // The last iteration's row of every (method, realization).
  std::map<std::pair<Method, std::uint64_t>, const ThetaRow*> last;
  for (const ThetaRow& r : rows)
    if (r.iteration == settings.iterations) last[{r.method, r.realization}] = &r;
  std::vector<Method> ivs;
  for (Method m : settings.methods)
    if (m != Method::kLeastSquares) ivs.push_back(m);
  std::vector<PairDisagreement> out;
  for (std::size_t i = 0; i < ivs.size(); ++i)
    for (std::size_t j = i + 1; j < ivs.size(); ++j) {
      PairDisagreement p;
      p.a = ivs[i];
      p.b = ivs[j];
      p.iteration = settings.iterations;
      std::size_t worst_param = 0, worst_count = 0;
      std::vector<std::size_t> per_param(names.size(), 0);
      for (const auto& [key, ra] : last) {
        if (key.first != p.a) continue;
        const auto it = last.find({p.b, key.second});
        if (it == last.end()) continue;
        const ThetaRow* rb = it->second;
        if (ra->failed || rb->failed || !ra->data_std.allFinite() || !rb->data_std.allFinite())
          continue;
        ++p.realizations;
        const Disagreement d =
            instruments_disagree(ra->theta, ra->data_std, rb->theta, rb->data_std, alpha);
        if (d.disagree) {
          ++p.disagreeing;
          const auto k = static_cast<std::size_t>(d.parameter);
          if (k < per_param.size() && ++per_param[k] > worst_count)
            worst_count = per_param[k], worst_param = k;
        }
      }
      const double m = static_cast<double>(p.realizations);
      p.bound = alpha * m + 3.0 * std::sqrt(alpha * (1.0 - alpha) * m);
      if (p.realizations == 0 || !(static_cast<double>(p.disagreeing) > p.bound)) continue;
      p.text = fmt::format(
          "{} and {} disagree beyond their 99% intervals in {} of {} realizations at iteration "
          "{} (mostly theta_{}; agreeing instruments: at most {:.3g}): the plant is likely "
          "outside the model set",
          method_name(p.a), method_name(p.b), p.disagreeing, p.realizations, p.iteration,
          worst_param < names.size() ? names[worst_param] : std::to_string(worst_param), p.bound);
      out.push_back(std::move(p));
    }
  return out;
}

}  // namespace ffrig::study
