#include "ffrig/filter.hpp"

#include <algorithm>

#include "ffrig/errors.hpp"

namespace ffrig {

Filter::Filter(const TransferFunction& g) {
  const int n = std::max(0, g.order());
  b_.assign(n + 1, 0.0);
  a_.assign(n + 1, 0.0);
  for (int i = 0; i <= n; ++i) {
    b_[i] = g.num()[i];
    a_[i] = g.den()[i];
  }
  state_.assign(n, 0.0);
  fir_ = g.den().trimmed().size() <= 1;
}

void Filter::reset() { std::fill(state_.begin(), state_.end(), 0.0); }

void Filter::set_fir_numerator(const std::vector<double>& num) {
  if (!fir_) throw ConfigError("set_fir_numerator: the filter is not FIR");
  if (num.size() > b_.size())
    throw ConfigError("set_fir_numerator: numerator of " + std::to_string(num.size()) +
                      " coefficients does not fit a filter of order " + std::to_string(order()));
  for (std::size_t i = 0; i < b_.size(); ++i) b_[i] = i < num.size() ? num[i] : 0.0;
}

void filter_signal_into(const TransferFunction& g, const std::vector<double>& x,
                        std::vector<double>& out) {
  Filter f(g);
  out.resize(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) out[k] = f.step(x[k]);
}

std::vector<double> filter_signal(const TransferFunction& g, const std::vector<double>& x) {
  std::vector<double> out;
  filter_signal_into(g, x, out);
  return out;
}

}  // namespace ffrig
