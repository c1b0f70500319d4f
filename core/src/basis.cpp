#include "ffrig/basis.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "ffrig/errors.hpp"

namespace ffrig {

std::string unit_of_order(int k) {
  if (k == 0) return "N/m";
  if (k == 1) return "N s/m";
  if (k == 2) return "kg";
  return k == 3 ? "kg s" : "kg s^" + std::to_string(k - 2);
}

int zeros_at_one(const std::vector<double>& coefficients, double rel_tol) {
  std::vector<double> c = coefficients;
  int k = 0;
  while (c.size() > 1) {
    double scale = 0.0, sum = 0.0;
    for (double x : c) scale += std::abs(x), sum += x;
    if (scale == 0.0 || std::abs(sum) > rel_tol * scale) break;
    // c(x) = (1 - x) d(x): d_i = c_0 + ... + c_i, and the last partial sum is ~0.
    std::vector<double> d;
    double acc = 0.0;
    for (std::size_t i = 0; i + 1 < c.size(); ++i) d.push_back(acc += c[i]);
    c = std::move(d);
    ++k;
  }
  return k;
}

std::string derived_unit(const Polynomial& psi) {
  return unit_of_order(zeros_at_one(psi.coefficients()));
}

BasisFunction difference_basis(const std::string& name, int order, double Ts) {
  if (order < 0) throw ConfigError("basis '" + name + "': difference order must be >= 0");
  if (!(Ts > 0.0)) throw ConfigError("basis '" + name + "': sample time must be > 0");
  Polynomial p({1.0});
  const Polynomial diff({1.0, -1.0});
  for (int i = 0; i < order; ++i) p = p * diff;
  return {name, p * (1.0 / std::pow(Ts, order)), unit_of_order(order)};
}

Basis::Basis(std::vector<BasisFunction> functions) : functions_(std::move(functions)) {
  if (functions_.empty()) throw ConfigError("the basis needs at least one function");
  std::set<std::string> seen;
  for (auto& f : functions_) {
    if (f.name.empty()) throw ConfigError("a basis function has no name");
    if (f.psi.empty()) throw ConfigError("basis function '" + f.name + "' has no coefficients");
    if (!seen.insert(f.name).second)
      throw ConfigError("basis function name '" + f.name + "' is used twice");
    if (f.unit.empty()) f.unit = derived_unit(f.psi);
  }
}

std::vector<std::string> Basis::names() const {
  std::vector<std::string> out;
  for (const auto& f : functions_) out.push_back(f.name);
  return out;
}

std::vector<std::string> Basis::units() const {
  std::vector<std::string> out;
  for (const auto& f : functions_) out.push_back(f.unit);
  return out;
}

std::size_t Basis::max_length() const {
  std::size_t n = 0;
  for (const auto& f : functions_) n = std::max(n, f.psi.size());
  return n;
}

Polynomial Basis::feedforward(const Eigen::VectorXd& theta) const {
  std::vector<double> c;
  feedforward_into(theta, c);
  return Polynomial(std::move(c));
}

void Basis::feedforward_into(const Eigen::VectorXd& theta, std::vector<double>& out) const {
  if (static_cast<std::size_t>(theta.size()) != functions_.size())
    throw ConfigError("theta has " + std::to_string(theta.size()) + " entries but the basis has " +
                      std::to_string(functions_.size()) + " functions");
  out.resize(max_length());
  std::fill(out.begin(), out.end(), 0.0);
  for (std::size_t i = 0; i < functions_.size(); ++i)
    for (std::size_t k = 0; k < functions_[i].psi.size(); ++k)
      out[k] += functions_[i].psi[k] * theta[static_cast<Eigen::Index>(i)];
}

}  // namespace ffrig
