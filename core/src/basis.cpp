#include "ffrig/basis.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "ffrig/errors.hpp"

namespace ffrig {

BasisFunction difference_basis(const std::string& name, int order, double Ts) {
  if (order < 0) throw ConfigError("basis '" + name + "': difference order must be >= 0");
  if (!(Ts > 0.0)) throw ConfigError("basis '" + name + "': sample time must be > 0");
  Polynomial p({1.0});
  const Polynomial diff({1.0, -1.0});
  for (int i = 0; i < order; ++i) p = p * diff;
  return {name, p * (1.0 / std::pow(Ts, order))};
}

BasisFunction denominator_difference(const std::string& name, int order, double Ts) {
  if (order < 1)
    throw ConfigError("denominator '" + name +
                      "': difference order must be >= 1 (A's constant term is the fixed 1)");
  BasisFunction f = difference_basis(name, order, Ts);
  std::vector<double> c = f.psi.coefficients();
  c[0] = 0.0;  // the constant term Ts^-order goes into the normalisation (basis.hpp)
  return {name, Polynomial(std::move(c))};
}

namespace {
void check_functions(const std::vector<BasisFunction>& fns, std::set<std::string>& seen) {
  for (const auto& f : fns) {
    if (f.name.empty()) throw ConfigError("a basis function has no name");
    if (f.psi.empty()) throw ConfigError("basis function '" + f.name + "' has no coefficients");
    if (!seen.insert(f.name).second)
      throw ConfigError("basis function name '" + f.name + "' is used twice");
  }
}
// B(theta) = sum_i psi_i theta_i into b, padded to `length` (no allocation once b has it).
void numerator_into(const std::vector<BasisFunction>& fns, const Eigen::VectorXd& theta,
                    std::size_t length, std::vector<double>& b) {
  b.resize(length);
  std::fill(b.begin(), b.end(), 0.0);
  for (std::size_t i = 0; i < fns.size(); ++i)
    for (std::size_t k = 0; k < fns[i].psi.size(); ++k)
      b[k] += fns[i].psi[k] * theta[static_cast<Eigen::Index>(i)];
}
}  // namespace

Basis::Basis(std::vector<BasisFunction> functions) : functions_(std::move(functions)) {
  if (functions_.empty()) throw ConfigError("the basis needs at least one function");
  std::set<std::string> seen;
  check_functions(functions_, seen);
}

Basis::Basis(std::vector<BasisFunction> numerator, std::vector<BasisFunction> denominator)
    : Basis(std::move(numerator)) {
  std::set<std::string> seen;
  for (const auto& f : functions_) seen.insert(f.name);
  check_functions(denominator, seen);
  for (const auto& f : denominator) {
    if (f.psi[0] != 0.0)
      throw ConfigError("denominator function '" + f.name + "' has the constant term " +
                        std::to_string(f.psi[0]) +
                        ": it must be 0, so that A(theta) = 1 + sum phi_j theta_a,j keeps its "
                        "leading 1 and 1/A runs as an explicit recursion");
    const auto& c = f.psi.coefficients();
    if (std::all_of(c.begin(), c.end(), [](double v) { return v == 0.0; }))
      throw ConfigError("denominator function '" + f.name + "' has no non-zero coefficient");
  }
  denominator_ = std::move(denominator);
}

std::vector<std::string> Basis::names() const {
  std::vector<std::string> out;
  for (const auto& f : functions_) out.push_back(f.name);
  for (const auto& f : denominator_) out.push_back(f.name);
  return out;
}

std::size_t Basis::numerator_length() const {
  std::size_t n = 0;
  for (const auto& f : functions_) n = std::max(n, f.psi.size());
  return n;
}

std::size_t Basis::denominator_length() const {
  std::size_t n = 1;
  for (const auto& f : denominator_) n = std::max(n, f.psi.size());
  return n;
}

std::size_t Basis::max_length() const {
  std::size_t n = numerator_length();
  for (const auto& f : denominator_) n = std::max(n, f.psi.size());
  return n;
}

void Basis::check_size(const Eigen::VectorXd& theta) const {
  if (static_cast<std::size_t>(theta.size()) != size())
    throw ConfigError("theta has " + std::to_string(theta.size()) + " entries but the basis has " +
                      std::to_string(size()) + " functions");
}

Polynomial Basis::feedforward(const Eigen::VectorXd& theta) const {
  std::vector<double> c;
  feedforward_into(theta, c);
  return Polynomial(std::move(c));
}

void Basis::feedforward_into(const Eigen::VectorXd& theta, std::vector<double>& out) const {
  if (rational())
    throw ConfigError("Cff(theta) of a rational basis is B(theta) / A(theta), not one polynomial");
  check_size(theta);
  numerator_into(functions_, theta, max_length(), out);
}

void Basis::rational_into(const Eigen::VectorXd& theta, std::vector<double>& b,
                          std::vector<double>& a) const {
  check_size(theta);
  numerator_into(functions_, theta, numerator_length(), b);
  a.resize(denominator_length());
  std::fill(a.begin(), a.end(), 0.0);
  a[0] = 1.0;
  const std::size_t nb = functions_.size();
  for (std::size_t j = 0; j < denominator_.size(); ++j)
    for (std::size_t k = 1; k < denominator_[j].psi.size(); ++k)
      a[k] += denominator_[j].psi[k] * theta[static_cast<Eigen::Index>(nb + j)];
}

Polynomial Basis::numerator_polynomial(const Eigen::VectorXd& theta) const {
  std::vector<double> b, a;
  rational_into(theta, b, a);
  return Polynomial(std::move(b));
}

Polynomial Basis::denominator_polynomial(const Eigen::VectorXd& theta) const {
  std::vector<double> b, a;
  rational_into(theta, b, a);
  return Polynomial(std::move(a));
}

TransferFunction Basis::cff(const Eigen::VectorXd& theta) const {
  std::vector<double> b, a;
  rational_into(theta, b, a);
  return TransferFunction(Polynomial(std::move(b)), Polynomial(std::move(a)));
}

Eigen::VectorXd Basis::numerator_theta(const Eigen::VectorXd& theta) const {
  check_size(theta);
  return theta.head(static_cast<Eigen::Index>(functions_.size()));
}

Eigen::VectorXd Basis::denominator_theta(const Eigen::VectorXd& theta) const {
  check_size(theta);
  return theta.tail(static_cast<Eigen::Index>(denominator_.size()));
}

}  // namespace ffrig
