// Instruments that disagree beyond their intervals, over the study's realizations (issue 17,
// item 4): at the last iteration, per pair of instruments (ls left out: biased under noise by
// design), the count of realizations whose two data-based intervals disagree
// (instruments_disagree, residual_diagnostics.hpp, at level alpha). Agreeing instruments give
// at most alpha m such realizations on average (the test is conservative: both estimates see
// the same noise); a count above alpha m + 3 sqrt(alpha (1 - alpha) m) (binomial sampling
// error) is reported.
#pragma once

#include <string>
#include <vector>

#include "ffrig/study/monte_carlo.hpp"

namespace ffrig::study {

struct PairDisagreement {
  Method a = Method::kMethod1, b = Method::kProposed;
  int iteration = 0;
  std::size_t disagreeing = 0, realizations = 0;
  double bound = 0;  ///< the count above which it is reported
  std::string text;  ///< the warning
};

/// Only the pairs above the bound. Rows of failed updates are left out of the count.
std::vector<PairDisagreement> disagreeing_instruments(const StudySettings& settings,
                                                      const std::vector<ThetaRow>& rows,
                                                      const std::vector<std::string>& names,
                                                      double alpha = 0.01);

}  // namespace ffrig::study
