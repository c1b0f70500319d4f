#include "ffrig/polynomial.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace ffrig {

Polynomial::Polynomial(std::initializer_list<double> coefficients) : c_(coefficients) {}
Polynomial::Polynomial(std::vector<double> coefficients) : c_(std::move(coefficients)) {}

Polynomial Polynomial::operator+(const Polynomial& other) const {
  std::vector<double> out(std::max(c_.size(), other.c_.size()), 0.0);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = (*this)[i] + other[i];
  return Polynomial(std::move(out));
}

Polynomial Polynomial::operator-(const Polynomial& other) const { return *this + other * -1.0; }

Polynomial Polynomial::operator*(const Polynomial& other) const {
  if (c_.empty() || other.c_.empty()) return Polynomial();
  std::vector<double> out(c_.size() + other.c_.size() - 1, 0.0);
  for (std::size_t i = 0; i < c_.size(); ++i)
    for (std::size_t j = 0; j < other.c_.size(); ++j) out[i + j] += c_[i] * other.c_[j];
  return Polynomial(std::move(out));
}

Polynomial Polynomial::operator*(double scale) const {
  std::vector<double> out(c_);
  for (double& v : out) v *= scale;
  return Polynomial(std::move(out));
}

double Polynomial::at_one() const {
  double sum = 0.0;
  for (double v : c_) sum += v;
  return sum;
}

std::complex<double> Polynomial::at(std::complex<double> z) const {
  // Horner in w = z^-1.
  const std::complex<double> w = 1.0 / z;
  std::complex<double> acc = 0.0;
  for (auto it = c_.rbegin(); it != c_.rend(); ++it) acc = acc * w + *it;
  return acc;
}

Polynomial Polynomial::trimmed() const {
  std::vector<double> out(c_);
  while (!out.empty() && out.back() == 0.0) out.pop_back();
  return Polynomial(std::move(out));
}

std::vector<std::complex<double>> Polynomial::roots_in_z() const {
  const std::vector<double> c = trimmed().c_;
  std::vector<std::complex<double>> roots;
  if (c.size() < 2) return roots;
  // z^n p(z^-1) = c0 z^n + c1 z^(n-1) + ... + cn. Leading zero coefficients are pure
  // delays (they shift the polynomial, they add no root); skip them and take the roots of
  // the rest from its companion matrix.
  std::size_t lead = 0;
  while (lead < c.size() && c[lead] == 0.0) ++lead;
  const std::size_t n = c.size() - 1 - lead;  // degree of the remaining polynomial
  if (n == 0) return roots;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t i = 0; i < n; ++i) companion(0, i) = -c[lead + 1 + i] / c[lead];
  for (std::size_t i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> solver(companion, /*computeEigenvectors=*/false);
  for (Eigen::Index i = 0; i < solver.eigenvalues().size(); ++i)
    roots.push_back(solver.eigenvalues()[i]);
  return roots;
}

}  // namespace ffrig
