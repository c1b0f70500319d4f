#include "ffrig/transfer_function.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "ffrig/errors.hpp"

namespace ffrig {

TransferFunction::TransferFunction() : num_({1.0}), den_({1.0}) {}

TransferFunction::TransferFunction(Polynomial num, Polynomial den) {
  if (den.empty() || den[0] == 0.0)
    throw ConfigError("transfer function denominator must start with a non-zero coefficient, got " +
                      describe(den));
  if (num.empty()) num = Polynomial({0.0});
  // Divide (not multiply by 1/a0): each coefficient is then rounded once, which keeps
  // structural properties such as A(1) = 0 of a double integrator as exact as double allows.
  const double a0 = den[0];
  std::vector<double> n = num.coefficients(), d = den.coefficients();
  for (double& v : n) v /= a0;
  for (double& v : d) v /= a0;
  num_ = Polynomial(std::move(n));
  den_ = Polynomial(std::move(d));
}

TransferFunction TransferFunction::fir(Polynomial num) {
  return TransferFunction(std::move(num), Polynomial({1.0}));
}

int TransferFunction::order() const { return std::max(num_.degree(), den_.degree()); }

TransferFunction TransferFunction::series(const TransferFunction& other) const {
  return TransferFunction(num_ * other.num_, den_ * other.den_);
}

TransferFunction TransferFunction::parallel(const TransferFunction& other) const {
  return TransferFunction(num_ * other.den_ + other.num_ * den_, den_ * other.den_);
}

TransferFunction TransferFunction::feedback(const TransferFunction& loop) const {
  // G / (1 + G K) = nG dK / (dG dK + nG nK)
  return TransferFunction(num_ * loop.den_, den_ * loop.den_ + num_ * loop.num_);
}

TransferFunction TransferFunction::inverse() const {
  if (num_[0] == 0.0)
    throw ConfigError("cannot invert a strictly proper transfer function (numerator " +
                      describe(num_) + " starts with 0): the inverse is not causal");
  return TransferFunction(den_, num_);
}

double TransferFunction::dc_gain() const {
  const double n = num_.at_one();
  const double d = den_.at_one();
  if (d == 0.0)
    return n >= 0.0 ? std::numeric_limits<double>::infinity()
                    : -std::numeric_limits<double>::infinity();
  return n / d;
}

std::complex<double> TransferFunction::at(std::complex<double> z) const {
  return num_.at(z) / den_.at(z);
}

double TransferFunction::max_pole_magnitude() const {
  double m = 0.0;
  for (const auto& p : poles()) m = std::max(m, std::abs(p));
  return m;
}

bool schur_cohn_stable(const Polynomial& den) {
  return schur_cohn_stable(den.coefficients().data(), den.size());
}

bool schur_cohn_stable(const double* p, std::size_t size) {
  while (size > 0 && p[size - 1] == 0.0) --size;  // trailing zeros are no roots
  const int n = static_cast<int>(size) - 1;
  if (n < 0 || !(p[0] != 0.0)) return false;
  // Step down A_m -> A_{m-1}: k_m = a_m / a_0 (monic), a_i <- (a_i - k_m a_{m-i}) / (1 - k_m^2).
  // All roots are inside iff every |k_m| < 1.
  long double a[64], b[64];
  if (n >= 64)
    return TransferFunction(Polynomial({1.0}), Polynomial(std::vector<double>(p, p + size)))
               .max_pole_magnitude() < 1.0;
  for (int i = 0; i <= n; ++i) a[i] = static_cast<long double>(p[i]) / p[0];
  for (int m = n; m >= 1; --m) {
    const long double k = a[m];
    if (!(std::fabs(k) < 1.0L)) return false;
    const long double d = 1.0L - k * k;
    for (int i = 1; i < m; ++i) b[i] = (a[i] - k * a[m - i]) / d;
    for (int i = 1; i < m; ++i) a[i] = b[i];
  }
  return true;
}

std::string describe(const Polynomial& p) {
  return fmt::format("[{:.10g}]", fmt::join(p.coefficients(), ", "));
}

}  // namespace ffrig
