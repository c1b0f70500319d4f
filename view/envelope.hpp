// Per-pixel min/max envelopes of one task's servo signals (e and r), as the study's figures
// draw them: a fixed number of bins over the task's N samples, each bin the least and the
// greatest value of the samples that fall in it. The memory is fixed when the task starts
// (bins x 4 doubles), whatever the sample rate; a sample of any k lands in its bin, in any order.
#pragma once

#include <cstdint>
#include <vector>

namespace ffrig::view {

class Envelope {
 public:
  /// [bins] the most bins an envelope has (the page's plot is about this many pixels wide).
  static constexpr std::int64_t kMaxBins = 800;

  Envelope() = default;
  /// A task of `samples` samples of `Ts` [s]: min(samples, kMaxBins) bins, all empty.
  Envelope(std::int64_t task, std::int64_t samples, double Ts);

  /// Sample k (0..samples-1) of the task; outside that range or non-finite: ignored (false).
  bool add(std::int64_t k, double e, double r);

  std::int64_t task() const { return task_; }
  std::int64_t samples() const { return samples_; }
  std::int64_t seen() const { return seen_; }
  std::size_t bins() const { return e_min_.size(); }
  /// [s] the time of bin b's first sample.
  double bin_time(std::size_t b) const;
  bool empty(std::size_t b) const { return count_[b] == 0; }
  double e_min(std::size_t b) const { return e_min_[b]; }
  double e_max(std::size_t b) const { return e_max_[b]; }
  double r_min(std::size_t b) const { return r_min_[b]; }
  double r_max(std::size_t b) const { return r_max_[b]; }
  /// max |e| over the samples seen (0 if none).
  double max_abs_e() const { return max_abs_e_; }

 private:
  std::int64_t task_ = -1, samples_ = 0, seen_ = 0;
  double Ts_ = 0.0, max_abs_e_ = 0.0;
  std::vector<double> e_min_, e_max_, r_min_, r_max_;
  std::vector<std::int32_t> count_;
};

}  // namespace ffrig::view
