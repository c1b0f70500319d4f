#include "ffrig/filter.hpp"

#include <algorithm>
#include <cstring>
#include <iterator>
#include <utility>

#include "ffrig/errors.hpp"

namespace ffrig {

template <typename Real>
BasicFilter<Real>::BasicFilter(const TransferFunction& g) {
  const int n = std::max(0, g.order());
  b_.assign(n + 1, 0.0);
  a_.assign(n + 1, 0.0);
  for (int i = 0; i <= n; ++i) {
    b_[i] = g.num()[i];
    a_[i] = g.den()[i];
  }
  state_.assign(n, Real(0));
  fir_ = g.den().trimmed().size() <= 1;
}

template <typename Real>
void BasicFilter<Real>::reset() {
  std::fill(state_.begin(), state_.end(), Real(0));
}

template <typename Real>
void BasicFilter<Real>::set_fir_numerator(const std::vector<double>& num) {
  if (!fir_) throw ConfigError("set_fir_numerator: the filter is not FIR");
  if (num.size() > b_.size())
    throw ConfigError("set_fir_numerator: numerator of " + std::to_string(num.size()) +
                      " coefficients does not fit a filter of order " + std::to_string(order()));
  for (std::size_t i = 0; i < b_.size(); ++i) b_[i] = i < num.size() ? num[i] : 0.0;
}

template <typename Real>
void BasicFilter<Real>::set_coefficients(const std::vector<double>& num,
                                         const std::vector<double>& den) {
  if (den.empty() || den[0] != 1.0)
    throw ConfigError("set_coefficients: the denominator must start with 1");
  if (num.size() > b_.size() || den.size() > a_.size())
    throw ConfigError("set_coefficients: " + std::to_string(num.size()) + " numerator and " +
                      std::to_string(den.size()) +
                      " denominator coefficients do not fit a filter of order " +
                      std::to_string(order()));
  for (std::size_t i = 0; i < b_.size(); ++i) {
    b_[i] = i < num.size() ? num[i] : 0.0;
    a_[i] = i < den.size() ? den[i] : 0.0;
  }
  fir_ = std::all_of(den.begin() + 1, den.end(), [](double v) { return v == 0.0; });
}

template class BasicFilter<double>;
template class BasicFilter<long double>;

namespace {

// BasicFilter::step's kernel for a fixed order: the same operations in the same order (so the
// same bits), with the state in a local array the compiler can address directly instead of
// through a vector. About four times faster than stepping for the order-7 filters of the
// estimators.
template <typename Real, int N>
void filter_fixed(const double* b, const double* a, const double* x, double* y, std::size_t len) {
  Real s[N];
  for (int i = 0; i < N; ++i) s[i] = 0;
  for (std::size_t k = 0; k < len; ++k) {
    const Real xx = x[k];
    const Real yy = b[0] * xx + s[0];
    for (int i = 0; i + 1 < N; ++i) s[i] = b[i + 1] * xx - a[i + 1] * yy + s[i + 1];
    s[N - 1] = b[N] * xx - a[N] * yy;
    y[k] = static_cast<double>(yy);
  }
}

template <typename Real>
using FixedKernel = void (*)(const double*, const double*, const double*, double*, std::size_t);
template <typename Real>
constexpr FixedKernel<Real> kFixedKernels[] = {nullptr,
                                               filter_fixed<Real, 1>,
                                               filter_fixed<Real, 2>,
                                               filter_fixed<Real, 3>,
                                               filter_fixed<Real, 4>,
                                               filter_fixed<Real, 5>,
                                               filter_fixed<Real, 6>,
                                               filter_fixed<Real, 7>,
                                               filter_fixed<Real, 8>,
                                               filter_fixed<Real, 9>,
                                               filter_fixed<Real, 10>,
                                               filter_fixed<Real, 11>,
                                               filter_fixed<Real, 12>};

template <typename Real>
void filter_into(const TransferFunction& g, const std::vector<double>& x,
                 std::vector<double>& out) {
  BasicFilter<Real> f(g);
  out.resize(x.size());
  const int n = f.order();
  if (n >= 1 && n < static_cast<int>(std::size(kFixedKernels<Real>))) {
    kFixedKernels<Real>[n](f.b().data(), f.a().data(), x.data(), out.data(), x.size());
    return;
  }
  for (std::size_t k = 0; k < x.size(); ++k) out[k] = f.step(x[k]);
}

// The delta-operator kernel: direct form II transposed with accumulators for delays.
// b[j], a[j] are the coefficients of delta^-j (a[0] == 1). Each accumulator adds its increment
// (small next to the state for poles near z = 1) as one term: that keeps the accuracy.
template <int N>
void delta_fixed(const double* b, const double* a, const double* x, double* y, std::size_t len) {
  double v[N + 1];
  for (int i = 0; i <= N; ++i) v[i] = 0;  // v[N] stays 0: the last accumulator has no successor
  for (std::size_t k = 0; k < len; ++k) {
    const double in = x[k];
    const double out = b[0] * in + v[0];
    for (int i = 0; i < N; ++i) v[i] += b[i + 1] * in - a[i + 1] * out + v[i + 1];
    y[k] = out;
  }
}

constexpr FixedKernel<double> kDeltaKernels[] = {
    nullptr,         delta_fixed<1>,  delta_fixed<2>, delta_fixed<3>, delta_fixed<4>,
    delta_fixed<5>,  delta_fixed<6>,  delta_fixed<7>, delta_fixed<8>, delta_fixed<9>,
    delta_fixed<10>, delta_fixed<11>, delta_fixed<12>};
constexpr int kMaxDeltaOrder = static_cast<int>(std::size(kDeltaKernels)) - 1;
static_assert(kMaxDeltaOrder == kMaxDeltaKernelOrder, "a kernel for every order up to the bound");

// p(q^-1) of degree <= n as q^n p(q^-1) = sum_j c_j delta^j with q = 1 + delta:
// c_j = sum_k p_k C(n - k, j), in long double.
void to_delta(const Polynomial& p, int n, long double* c) {
  for (int j = 0; j <= n; ++j) c[j] = 0;
  for (int k = 0; k <= n && k < static_cast<int>(p.size()); ++k) {
    long double binom = 1;  // C(n - k, j)
    const int m = n - k;
    for (int j = 0; j <= m; ++j) {
      c[j] += static_cast<long double>(p[k]) * binom;
      binom = binom * (m - j) / (j + 1);
    }
  }
}

}  // namespace

int delta_coefficients(const TransferFunction& g, std::vector<double>& b, std::vector<double>& a) {
  const int n = std::max(0, g.order());
  thread_local std::vector<long double> cb, ca;
  cb.resize(n + 1);
  ca.resize(n + 1);
  b.resize(n + 1);
  a.resize(n + 1);
  to_delta(g.num(), n, cb.data());
  to_delta(g.den(), n, ca.data());
  // Coefficient of delta^-j is c_{n-j}; normalise by the leading one (a_0 of the shift form).
  const long double lead = ca[n];
  for (int j = 0; j <= n; ++j) {
    b[j] = static_cast<double>(cb[n - j] / lead);
    a[j] = static_cast<double>(ca[n - j] / lead);
  }
  a[0] = 1.0;
  return n;
}

int max_delta_kernel_order() { return kMaxDeltaOrder; }

void delta_filter(int order, const double* b, const double* a, const double* x, double* y,
                  std::size_t len) {
  if (order < 1 || order > kMaxDeltaOrder)
    throw ConfigError("delta_filter: order " + std::to_string(order) + " is not in 1.." +
                      std::to_string(kMaxDeltaOrder));
  kDeltaKernels[order](b, a, x, y, len);
}

void filter_signal_delta_into(const TransferFunction& g, const std::vector<double>& x,
                              std::vector<double>& out) {
  std::vector<double> b, a;
  const int n = delta_coefficients(g, b, a);
  out.resize(x.size());
  if (n == 0) {
    for (std::size_t k = 0; k < x.size(); ++k) out[k] = b[0] * x[k];
  } else if (n > kMaxDeltaOrder) {
    filter_into<long double>(g, x, out);  // beyond the table: extended shift form
  } else {
    kDeltaKernels[n](b.data(), a.data(), x.data(), out.data(), x.size());
  }
}

void filter_signal_into(const TransferFunction& g, const std::vector<double>& x,
                        std::vector<double>& out) {
  filter_into<double>(g, x, out);
}

std::vector<double> filter_signal(const TransferFunction& g, const std::vector<double>& x) {
  std::vector<double> out;
  filter_signal_into(g, x, out);
  return out;
}

void filter_signal_extended_into(const TransferFunction& g, const std::vector<double>& x,
                                 std::vector<double>& out) {
  filter_into<long double>(g, x, out);
}

std::vector<double> filter_signal_extended(const TransferFunction& g,
                                           const std::vector<double>& x) {
  std::vector<double> out;
  filter_signal_extended_into(g, x, out);
  return out;
}

}  // namespace ffrig
