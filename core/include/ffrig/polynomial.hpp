// Polynomials in the backward shift q^-1: p(q^-1) = c[0] + c[1] q^-1 + ... + c[n] q^-n.
#pragma once

#include <complex>
#include <initializer_list>
#include <vector>

namespace ffrig {

class Polynomial {
 public:
  Polynomial() = default;
  Polynomial(std::initializer_list<double> coefficients);
  explicit Polynomial(std::vector<double> coefficients);

  /// Coefficient of q^-i (zero beyond the stored degree).
  double operator[](std::size_t i) const { return i < c_.size() ? c_[i] : 0.0; }
  const std::vector<double>& coefficients() const { return c_; }
  std::size_t size() const { return c_.size(); }
  /// Highest power of q^-1 with a stored coefficient (-1 for the empty polynomial).
  int degree() const { return static_cast<int>(c_.size()) - 1; }
  bool empty() const { return c_.empty(); }

  Polynomial operator+(const Polynomial& other) const;
  Polynomial operator-(const Polynomial& other) const;
  Polynomial operator*(const Polynomial& other) const;  // convolution
  Polynomial operator*(double scale) const;
  bool operator==(const Polynomial& other) const { return c_ == other.c_; }

  /// Value at q^-1 = 1, i.e. the DC gain of the FIR filter p.
  double at_one() const;
  /// Value at a complex point z, where q^-1 = 1/z.
  std::complex<double> at(std::complex<double> z) const;
  /// Roots in z of z^n p(z^-1) (the poles or zeros of a filter with this polynomial).
  /// Zero coefficients at either end give no roots (leading zeros are pure delays).
  std::vector<std::complex<double>> roots_in_z() const;

  /// Drops trailing coefficients that are exactly zero.
  Polynomial trimmed() const;

 private:
  std::vector<double> c_;
};

inline Polynomial operator*(double scale, const Polynomial& p) { return p * scale; }

}  // namespace ffrig
