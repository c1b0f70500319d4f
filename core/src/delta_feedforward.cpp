#include "ffrig/delta_feedforward.hpp"

#include <algorithm>

#include "extended_delta.hpp"

namespace ffrig {

DeltaFeedforward::DeltaFeedforward(const Basis& basis) : numerator_size_(basis.numerator_size()) {
  const int n =
      static_cast<int>(std::max(basis.numerator_length(), basis.denominator_length()) - 1);
  for (const internal::DeltaPolynomial& f : internal::delta_functions(basis))
    delta_functions_.push_back(internal::lifted(f, n - f.degree).c);
  for (auto& c : delta_functions_) c.resize(static_cast<std::size_t>(n) + 1, 0.0L);
  delta_b_.assign(static_cast<std::size_t>(n) + 1, 0.0L);
  delta_a_ = delta_b_;
  normalised_b_ = delta_b_;
  normalised_a_ = delta_b_;
  recursion_ = DeltaRecursion(normalised_b_, normalised_a_);
}

void DeltaFeedforward::set_theta(const Eigen::VectorXd& theta) {
  // B and A in delta (A's constant 1 lifted to degree n: (1 + delta)^n), then the
  // coefficients of delta^-j over A's q^0 term (delta_recursion, extended_delta.hpp).
  const std::size_t n = delta_b_.size() - 1, nb = numerator_size_;
  std::fill(delta_b_.begin(), delta_b_.end(), 0.0L);
  long double binomial = 1.0L;  // C(n, j)
  for (std::size_t j = 0; j <= n; ++j) {
    delta_a_[j] = binomial;
    binomial = binomial * static_cast<long double>(n - j) / static_cast<long double>(j + 1);
  }
  for (std::size_t i = 0; i < delta_functions_.size(); ++i) {
    std::vector<long double>& total = i < nb ? delta_b_ : delta_a_;
    const long double t = theta[static_cast<Eigen::Index>(i)];
    for (std::size_t j = 0; j <= n; ++j) total[j] += delta_functions_[i][j] * t;
  }
  const long double lead = delta_a_[n];
  for (std::size_t j = 0; j <= n; ++j) {
    normalised_b_[j] = delta_b_[n - j] / lead;
    normalised_a_[j] = delta_a_[n - j] / lead;
  }
  recursion_.set_coefficients(normalised_b_, normalised_a_);
}

}  // namespace ffrig
