// The final theta's error against theta0 in ffrig-session's transcript, one- and multi-axis.
#pragma once

#include <fmt/format.h>
#include <Eigen/Core>

#include <cmath>
#include <string>
#include <vector>

namespace ffrig {

/// Entry by entry: (theta_i - theta0_i) / theta0_i, or "abs |theta_i - theta0_i|" where
/// theta0_i = 0, as the rig's report words it (scripts/ffrig_rig/report.py). A relative error
/// there is inf or nan, and a zero theta0_i is common: a basis function the stage does not have
/// (a polynomial basis on a two-mass stage, a coupling entry of an uncoupled axis).
inline std::vector<std::string> relative_error_texts(const Eigen::VectorXd& theta,
                                                     const Eigen::VectorXd& theta0) {
  std::vector<std::string> texts;
  for (Eigen::Index i = 0; i < theta.size(); ++i)
    texts.push_back(theta0[i] != 0.0 ? fmt::format("{:.2e}", (theta[i] - theta0[i]) / theta0[i])
                                     : fmt::format("abs {:.2e}", std::abs(theta[i] - theta0[i])));
  return texts;
}

}  // namespace ffrig
