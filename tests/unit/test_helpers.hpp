// Shared helpers of the unit tests: reference signals and small comparisons.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <vector>

#include "ffrig/closed_loop.hpp"
#include "ffrig/random.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig::test {

/// Task `task` of `realization` of config c's closed loop, run alone with Cff(theta).
inline TaskData paper_task(const RigConfig& c, const Eigen::VectorXd& theta, std::int64_t task,
                           std::uint64_t realization) {
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed, extended_plant(c));
  TaskData d;
  run_task(ctrl, plant, theta, task, realization, d);
  return d;
}

/// Impulse response of length n from a filter function.
inline std::vector<double> impulse(std::size_t n) {
  std::vector<double> x(n, 0.0);
  x[0] = 1.0;
  return x;
}

/// Reproducible white noise for test inputs.
inline std::vector<double> noise(std::size_t n, std::uint64_t seed) {
  GaussianSource g(seed);
  std::vector<double> x(n);
  for (double& v : x) v = g.next();
  return x;
}

/// Direct convolution (independent of the filter code).
inline std::vector<double> convolve(const std::vector<double>& a, const std::vector<double>& b,
                                    std::size_t n) {
  std::vector<double> out(n, 0.0);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i <= k && i < a.size(); ++i)
      if (k - i < b.size()) out[k] += a[i] * b[k - i];
  return out;
}

/// z of a two-sided test at family-wise level 0.01 over `cases` comparisons (Bonferroni):
/// Phi^-1(1 - 0.005 / cases) by bisection on erfc.
inline double bonferroni_z(int cases) {
  double lo = 0.0, hi = 10.0;
  const double tail = 0.005 / cases;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(mid / std::sqrt(2.0)) > tail ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

inline double max_relative_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return ((a - b).cwiseAbs().cwiseQuotient(b.cwiseAbs())).maxCoeff();
}

/// The same n doubles, bit for bit (what "the same sums in the same order" promises).
inline bool same_bits(const double* a, const double* b, std::size_t n) {
  return n == 0 || std::memcmp(a, b, n * sizeof(double)) == 0;
}
inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && same_bits(a.data(), b.data(), a.size());
}

}  // namespace ffrig::test
