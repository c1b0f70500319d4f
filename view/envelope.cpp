// Per-pixel min/max envelopes (envelope.hpp).
#include "envelope.hpp"

#include <algorithm>
#include <cmath>

namespace ffrig::view {

Envelope::Envelope(std::int64_t task, std::int64_t samples, double Ts)
    : task_(task), samples_(std::max<std::int64_t>(samples, 0)), Ts_(Ts) {
  const auto n = static_cast<std::size_t>(std::min(samples_, kMaxBins));
  e_min_.assign(n, 0.0);
  e_max_.assign(n, 0.0);
  r_min_.assign(n, 0.0);
  r_max_.assign(n, 0.0);
  count_.assign(n, 0);
}

bool Envelope::add(std::int64_t k, double e, double r) {
  if (k < 0 || k >= samples_ || !std::isfinite(e) || !std::isfinite(r)) return false;
  // In doubles: k * bins could overflow int64 for a task that claims ~1e16 samples.
  const auto b = std::min(
      bins() - 1, static_cast<std::size_t>(static_cast<double>(k) * static_cast<double>(bins()) /
                                           static_cast<double>(samples_)));
  if (count_[b]++ == 0) {
    e_min_[b] = e_max_[b] = e;
    r_min_[b] = r_max_[b] = r;
  } else {
    e_min_[b] = std::min(e_min_[b], e);
    e_max_[b] = std::max(e_max_[b], e);
    r_min_[b] = std::min(r_min_[b], r);
    r_max_[b] = std::max(r_max_[b], r);
  }
  max_abs_e_ = std::max(max_abs_e_, std::abs(e));
  ++seen_;
  return true;
}

double Envelope::bin_time(std::size_t b) const {
  // The first k of bin b: ceil(b * samples / bins).
  return std::ceil(static_cast<double>(b) * static_cast<double>(samples_) /
                   static_cast<double>(bins())) *
         Ts_;
}

}  // namespace ffrig::view
