#include "ffrig/mimo_axis_controller.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "ffrig/errors.hpp"

namespace ffrig {

MimoAxisController::MimoAxisController(const MimoLoopModel& model, std::size_t axis,
                                       std::vector<std::vector<double>> reference)
    : axis_(axis), cff_(model.cff), reference_(std::move(reference)) {
  const std::size_t n = model.axes();
  if (axis >= n) throw ConfigError(fmt::format("axis {} of a {}-axis stage", axis, n));
  if (model.feedback.size() != n * n)
    throw ConfigError(fmt::format("a {}-axis stage needs {} entries of Cfb (it has {})", n, n * n,
                                  model.feedback.size()));
  if (reference_.size() != n)
    throw ConfigError(fmt::format("{} references for {} axes", reference_.size(), n));
  for (std::size_t a = 0; a < n; ++a)
    if (reference_[a].empty() || reference_[a].size() != reference_[0].size())
      throw ConfigError(fmt::format("the reference of axis {} has {} samples, axis 0 {}", a,
                                    reference_[a].size(), reference_[0].size()));
  for (std::size_t b = 0; b < n; ++b) {
    const TransferFunction& c = model.feedback[axis * n + b];
    if (is_zero(c)) continue;
    if (!c.strictly_proper())
      throw ConfigError(
          fmt::format("Cfb entry ({}, {}) must be strictly proper (numerator {} "
                      "must start with 0): u(k) is sent before y(k) is measured",
                      axis, b, describe(c.num())));
    feedback_.push_back({b, Filter(c)});
  }
  std::size_t longest = 1;
  for (std::size_t e = 0; e < cff_.entries().size(); ++e) {
    const CffEntry& entry = cff_.entries()[e];
    if (entry.row != axis) continue;
    const auto m = static_cast<Eigen::Index>(entry.basis.size());
    const TransferFunction rest = entry.basis.cff(Eigen::VectorXd::Zero(m));
    feedforward_.push_back({entry.col, Filter(rest)});
    rational_.push_back(
        {entry.basis.rational() ? DeltaFeedforward(entry.basis) : DeltaFeedforward(),
         std::vector<double>(entry.basis.numerator_length(), 0.0),
         std::vector<double>(entry.basis.denominator_length(), 0.0)});
    entries_.push_back({e, size_});
    size_ += entry.basis.size();
    longest = std::max(longest, entry.basis.max_length());
    entry_theta_.emplace_back(Eigen::VectorXd::Zero(m));
  }
  coefficients_.assign(longest, 0.0);
}

bool MimoAxisController::decentralised() const {
  return std::all_of(feedback_.begin(), feedback_.end(),
                     [this](const Path& p) { return p.col == axis_; });
}

Eigen::VectorXd MimoAxisController::row_theta(const Eigen::VectorXd& stacked) const {
  Eigen::VectorXd row(static_cast<Eigen::Index>(size_));
  row_theta_into(stacked, row);
  return row;
}

void MimoAxisController::row_theta_into(const Eigen::VectorXd& stacked,
                                        Eigen::VectorXd& row) const {
  if (static_cast<std::size_t>(stacked.size()) != cff_.size())
    throw LengthMismatchError(
        fmt::format("theta has {} entries, the structure of Cff {}", stacked.size(), cff_.size()));
  if (static_cast<std::size_t>(row.size()) != size_) row.resize(static_cast<Eigen::Index>(size_));
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const auto m = static_cast<Eigen::Index>(cff_.entries()[entries_[i].index].basis.size());
    row.segment(static_cast<Eigen::Index>(entries_[i].offset_in_row), m) =
        stacked.segment(static_cast<Eigen::Index>(cff_.offset(entries_[i].index)), m);
  }
}

void MimoAxisController::begin_task(const Eigen::VectorXd& theta_a) {
  if (static_cast<std::size_t>(theta_a.size()) != size_)
    throw LengthMismatchError(fmt::format("theta of axis {} has {} entries, its row of Cff {}",
                                          axis_, theta_a.size(), size_));
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const Basis& basis = cff_.entries()[entries_[i].index].basis;
    entry_theta_[i] = theta_a.segment(static_cast<Eigen::Index>(entries_[i].offset_in_row),
                                      static_cast<Eigen::Index>(basis.size()));
    if (basis.rational()) {
      begin_rational(i, basis);
      continue;
    }
    basis.feedforward_into(entry_theta_[i], coefficients_);
    feedforward_[i].filter.set_fir_numerator(coefficients_);
    feedforward_[i].filter.reset();
  }
  for (Path& p : feedback_) p.filter.reset();
  k_ = 0;
}

void MimoAxisController::begin_rational(std::size_t i, const Basis& basis) {
  // FeedbackFeedforwardController::begin_task's steps, on entry i's own filters.
  RationalPath& p = rational_[i];
  basis.rational_into(entry_theta_[i], p.b, p.a);
  if (!schur_cohn_stable(p.a.data(), p.a.size())) {
    const CffEntry& entry = cff_.entries()[entries_[i].index];
    throw UnstableFilterError(
        fmt::format("A(theta) of Cff entry ({}, {}) = B/A at the task's theta", entry.row,
                    entry.col),
        basis.cff(entry_theta_[i]).max_pole_magnitude());
  }
  p.ratio.set_theta(entry_theta_[i]);
}

double MimoAxisController::control() {
  const auto k = static_cast<std::size_t>(k_);
  // u(k) = Cff r(k) + Cfb e (Cfb strictly proper: its output does not need e(k)); the sums run
  // in the entries' order, as MimoLoop always did.
  double u_ff = 0.0, u_fb = 0.0;
  for (std::size_t i = 0; i < feedforward_.size(); ++i) {
    Path& p = feedforward_[i];
    if (cff_.entries()[entries_[i].index].basis.rational()) {
      u_ff += static_cast<double>(rational_[i].ratio.step(reference_[p.col][k]));
    } else {
      u_ff += p.filter.step(reference_[p.col][k]);
    }
  }
  for (Path& p : feedback_) u_fb += p.filter.peek();
  pending_.k = k_;
  pending_.r = reference_[axis_][k];
  pending_.u_ff = u_ff;
  pending_.u_fb = u_fb;
  pending_.u = u_ff + u_fb;
  return pending_.u;
}

void MimoAxisController::close(const double* e, double y) {
  for (Path& p : feedback_) p.filter.step(e[p.col]);
  pending_.y = y;
  pending_.e = e[axis_];
  last_ = pending_;
  ++k_;
}

void MimoAxisController::measure(double y) {
  pending_.y = y;
  pending_.e = pending_.r - y;
  for (Path& p : feedback_) p.filter.step(pending_.e);
  last_ = pending_;
  ++k_;
}

}  // namespace ffrig
